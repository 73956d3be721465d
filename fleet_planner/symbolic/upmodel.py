"""The few unified-planning model constructors the compiler uses, without importing
`unified_planning.engines`, which pulls ConfigSpace and scipy.stats (~1 s of every cold
`fleet plan`): `unified_planning.shortcuts` imports it, and so does the global Environment's
constructor, only to build its engine factory. So this module installs, as the global
environment (where none exists yet), one whose factory is built on first use; the planner
never uses it (Fast Downward runs directly, see solve.py). Same objects as the shortcuts.
tests/test_symbolic_solve_direct.py checks that it holds what UP's own Environment holds."""

from __future__ import annotations

import threading

import unified_planning.environment as _env
import unified_planning.model.type_manager
import unified_planning.model.walkers
from unified_planning.model import (  # noqa: F401  (re-exported for compile.py)
    Fluent,
    InstantaneousAction,
    MinimizeActionCosts,
    Object,
    Problem,
)


class LazyFactoryEnvironment(_env.Environment):
    """UP's Environment with its engine factory built on first use (the body of
    Environment.__init__ otherwise)."""

    def __init__(self) -> None:  # Environment.__init__ minus `import unified_planning.engines`
        model, walkers = unified_planning.model, unified_planning.model.walkers
        self._type_manager = model.type_manager.TypeManager()
        self._factory = None
        self._tc = walkers.TypeChecker(self)
        self._expression_manager = model.ExpressionManager(self)
        self._free_vars_oracle = model.FreeVarsOracle()
        self._simplifier = walkers.Simplifier(self)
        self._substituter = walkers.Substituter(self)
        self._free_vars_extractor = walkers.FreeVarsExtractor()
        self._names_extractor = walkers.NamesExtractor()
        self._credits_stream = None  # engines print their credits here; ours run silently
        self._error_used_name = True

    @property
    def factory(self):
        if self._factory is None:
            import unified_planning.engines

            self._factory = unified_planning.engines.Factory(self)
        return self._factory


_lock = threading.Lock()


def get_environment():
    with _lock:
        if _env.GLOBAL_ENVIRONMENT is None:
            _env.GLOBAL_ENVIRONMENT = LazyFactoryEnvironment()
        return _env.GLOBAL_ENVIRONMENT


get_environment()  # before any Problem asks UP for the global one


def BoolType():  # noqa: N802  (the shortcut's name)
    return get_environment().type_manager.BoolType()


def IntType(lower_bound: int | None = None, upper_bound: int | None = None):  # noqa: N802
    return get_environment().type_manager.IntType(lower_bound, upper_bound)


def UserType(name: str, father=None):  # noqa: N802
    return get_environment().type_manager.UserType(name, father)


def Int(value: int):  # noqa: N802
    return get_environment().expression_manager.Int(value)


def Not(expression):  # noqa: N802
    return get_environment().expression_manager.Not(expression)


def And(*args):  # noqa: N802
    return get_environment().expression_manager.And(*args)


def Or(*args):  # noqa: N802
    return get_environment().expression_manager.Or(*args)


def Equals(left, right):  # noqa: N802
    return get_environment().expression_manager.Equals(left, right)
