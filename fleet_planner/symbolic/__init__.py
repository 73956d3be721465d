"""The symbolic planner, the offline default backend: grounding -> feasibility -> Fast Downward.

Modules: goals (goal sets and their check on a WorldState), grounding (task text -> goals),
embeddings (the packaged MiniLM, offline), feasibility (LoA/LoS/LoL/LoO with reasons), compile
(the unified-planning problem), solve (Fast Downward through unified-planning), backend (the
loop.Backend). Heavy imports (unified-planning, torch) happen only when planning or grounding.
"""

from importlib import import_module

_EXPORTS = {
    "SymbolicBackend": "backend", "GoalSet": "goals", "PlaceGoal": "goals", "SkillGoal": "goals",
    "GoalError": "goals", "from_specs": "goals", "ground": "grounding", "Grounding": "grounding",
    "assess": "feasibility", "Feasibility": "feasibility",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
