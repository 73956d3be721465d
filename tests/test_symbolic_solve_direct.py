"""Fast Downward run directly (solve.py) on problems compiled through upmodel.py, whose global
environment builds UP's engine factory only on first use: the same plans as before, both
engines, no plan, a timeout that ends the solver's processes, and the environment holding what
UP's own Environment holds (so a UP upgrade that adds a field fails here, not in a mission)."""

import inspect
import os
import re
import subprocess

import pytest

from fleet_planner.symbolic import solve
from fleet_planner.symbolic.compile import compile_problem
from fleet_planner.symbolic.goals import from_specs
from fleet_planner.world import WorldState
from protocol import messages as M
from protocol.site import RobotCard, Site

pytestmark = pytest.mark.skipif(not solve.available(), reason="up-fast-downward is not installed")

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_table", "positions": ["position#3", "position#4"]}],
    "objects": [{"name": "obj_cup", "position": "position#4", "weight": 50}],
    "users": [{"name": "user#1", "position": "position#2"}],
})
ARM = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"],
                workload=100, position="position#4")
DRONE = RobotCard(name="ro_drone", kind="drone", skills=["moveto(name, position#x)"],
                  workload=200, position="position#1")


def compiled(goal: str, cards=(ARM, DRONE)):
    state = WorldState.build(SITE, cards)
    return compile_problem(state, from_specs([M.GoalSpec.parse(goal)], state))


def plan(solution: solve.Solution) -> list[str]:
    return [f"{s.schema}({', '.join(f'{k}={v}' for k, v in s.args.items())})" for s in solution.steps]


def test_the_optimal_engine_plans_the_hand_off_in_its_fewest_moves():
    solution = solve.solve(compiled("obj_cup@position#2"))
    assert [s for s in plan(solution) if not s.startswith("activate")] == [
        "move_carrier(r=ro_drone, a=position#1, b=position#3, n=n1, m=n0, k=n0, j=n1)",
        "pick_fixed(r=ro_arm, o=obj_cup, p=position#4)",
        "place_fixed_on(r=ro_arm, o=obj_cup, p=position#3, c=ro_drone)",
        "move_carrier(r=ro_drone, a=position#3, b=position#2, n=n1, m=n0, k=n0, j=n1)", "finish()"]
    assert solution.status == "SOLVED_OPTIMALLY" and solution.engine == solve.OPTIMAL


def test_the_satisficing_engine_also_ends_with_the_cup_carried_to_the_user():
    solution = solve.solve(compiled("obj_cup@position#2"), engine=solve.SATISFICING)
    assert plan(solution)[-2:] == [
        "move_carrier(r=ro_drone, a=position#3, b=position#2, n=n1, m=n0, k=n0, j=n1)", "finish()"]
    assert solution.status == "SOLVED_SATISFICING"


def test_no_carrier_means_no_plan():
    solution = solve.solve(compiled("obj_cup@position#2", cards=(ARM,)))
    assert solution.steps is None and solution.status.startswith("UNSOLVABLE")


def test_a_timeout_on_both_engines_is_a_planner_error_and_leaves_no_solver_running():
    problem = compiled("obj_cup@position#2")
    with pytest.raises(solve.PlannerError, match="no plan within"):
        solve.solve(problem, timeout_s=0.001)
    left = subprocess.run(["pgrep", "-f", f"fleet-fd-{os.getpid()}-"], capture_output=True, text=True,
                          check=False)
    assert left.stdout.strip() == "", left.stdout


def test_the_lazy_environment_holds_what_ups_environment_holds():
    # UP's constructor read as text: building a real Environment would import the engines (~1 s)
    from unified_planning.environment import Environment

    from fleet_planner.symbolic import upmodel

    fields = set(re.findall(r"self\.(_\w+)\s*(?::[^=\n]+)?=", inspect.getsource(Environment.__init__)))
    lazy = upmodel.LazyFactoryEnvironment()
    assert set(vars(lazy)) == fields and lazy._factory is None  # built on first use only
    assert isinstance(upmodel.get_environment(), Environment)
