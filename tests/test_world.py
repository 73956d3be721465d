"""World model semantics on small hand-written sites: each kind of violation, both plan styles."""

import pytest

from fleet_planner.world import Code, InvalidAction, WorldState, run_plan
from protocol.actions import parse_action
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [
        {"name": "ws_ground", "positions": ["position#1", "position#2"]},
        {"name": "ws_shelf", "positions": ["position#3", "position#4"]},
        {"name": "ws_desk", "positions": ["position#5"]},
    ],
    "objects": [
        {"name": "obj_cup", "position": "position#3", "weight": 80},
        {"name": "obj_anvil", "position": "position#4", "weight": 9000},
        {"name": "obj_pen", "position": "position#1", "weight": 10},
        {"name": "obj_spill", "position": "position#5", "weight": 0},
    ],
    "users": [{"name": "user#1", "position": "position#5"}],
})
DRONE = RobotCard(name="ro_drone", kind="drone", skills=["moveto(name, position#x)"],
                  workload=200, position="position#1")
ARM = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)", "wipe(name)"],
                workload=100, position="position#3")
CAR = RobotCard(name="ro_carwitharm", kind="carwitharm",
                skills=["moveto(name, position#x)", "pick(name)", "place(position#x)"],
                workload=500, position="position#2")


def world(*cards, strict=False):
    return WorldState.build(SITE, cards or (DRONE, ARM, CAR), strict=strict)


def run(state, *texts):
    return run_plan(state, [parse_action(t) for t in texts])


def test_handoff_plan_passes_and_moves_the_object():
    verdicts, end = run(world(), "ro_drone.moveto(none, position#4)", "ro_arm.pick(obj_cup)",
                        "ro_arm.place(position#4)", "ro_drone.moveto(obj_cup, position#5)")
    assert all(verdicts), [v.message for v in verdicts]
    assert end.where("obj_cup") == "position#5"
    assert end.robots["ro_drone"].position == "position#5"


def test_mobile_manipulator_plan_passes():
    verdicts, end = run(world(), "ro_carwitharm.moveto(none, position#3)",
                        "ro_carwitharm.pick(obj_cup)", "ro_carwitharm.moveto(obj_cup, position#5)",
                        "ro_carwitharm.place(position#5)")
    assert all(verdicts), [v.message for v in verdicts]
    assert end.placements()["obj_cup"] == "position#5"
    assert end.robots["ro_carwitharm"].holding is None


def test_held_object_follows_the_robot():
    _, end = run(world(), "ro_carwitharm.moveto(none, position#1)", "ro_carwitharm.pick(obj_pen)",
                 "ro_carwitharm.moveto(obj_pen, position#2)")
    assert end.where("obj_pen") == "position#2"


@pytest.mark.parametrize("steps, code, words", [
    (["ro_ghost.moveto(none, position#1)"], Code.UE_ROBOT, "ro_ghost"),
    (["ro_drone.pick(obj_cup)"], Code.UE_SKILL, "pick"),
    (["ro_arm.pick(obj_unicorn)"], Code.UE_OBJ, "obj_unicorn"),
    (["ro_drone.moveto(none, position#42)"], Code.UE_POS, "position#42"),
    (["ro_arm.pick(obj_pen)"], Code.POE, "cannot reach"),
    (["ro_arm.pick(obj_cup)", "ro_arm.place(position#5)"], Code.POE, "ws_desk"),
    (["ro_carwitharm.pick(obj_cup)"], Code.POE, "not at"),
    (["ro_arm.pick(obj_anvil)"], Code.PLE, "9000 g"),
    (["ro_arm.place(position#3)"], Code.PLE, "holds nothing"),
    (["ro_drone.moveto(obj_cup, position#5)"], Code.PLE, "does not carry"),
    (["ro_arm.pick(obj_cup)", "ro_arm.pick(obj_cup)"], Code.PLE, "already holds"),
    (["ro_drone.moveto(position#4)"], Code.SE, "takes 2"),
    (["ro_arm.pick(obj_cup, position#3)"], Code.SE, "takes 1"),
    (["ro_arm.place(obj_cup)"], Code.SE, "must be a position"),
    (["ro_drone.moveto(position#1, position#2)"], Code.SE, "must be an object"),
    (["ro_arm.wipe(obj_pen)"], Code.POE, "cannot reach"),
])
def test_each_violation_has_its_code_and_a_readable_reason(steps, code, words):
    verdicts, _ = run(world(), *steps)
    last = verdicts[-1]
    assert not last and last.code == code
    assert words in last.message


def test_overweight_for_carrier():
    heavy = Site.model_validate({**SITE.model_dump(), "objects": [
        {"name": "obj_crate", "position": "position#3", "weight": 90}]})
    small = RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=50,
                      position="position#3")
    verdicts, _ = run_plan(WorldState.build(heavy, [small, ARM]), [
        parse_action("ro_arm.pick(obj_crate)"), parse_action("ro_arm.place(position#3)"),
        parse_action("ro_dog.moveto(obj_crate, position#1)")])
    assert verdicts[:2] == [verdicts[0]] * 2 and verdicts[0]
    assert verdicts[2].code == Code.PLE and "workload" in verdicts[2].message


def test_strict_mode_keeps_ground_robots_on_the_ground():
    dog = RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=500,
                    position="position#1")
    lenient, _ = run(world(dog, ARM), "ro_dog.moveto(none, position#3)")
    strict, _ = run(world(dog, ARM, strict=True), "ro_dog.moveto(none, position#3)")
    assert lenient[0] and strict[0].code == Code.POE


def test_strict_mode_requires_loading_a_carrier():
    lenient, _ = run(world(), "ro_drone.moveto(obj_pen, position#2)")
    strict, _ = run(world(strict=True), "ro_drone.moveto(obj_pen, position#2)")
    assert lenient[0] and strict[0].code == Code.PLE


def test_object_skill_is_recorded():
    _, end = run(world(), "ro_arm.wipe(obj_cup)")
    assert "wipe" in end.objects["obj_cup"].done


def test_signals_are_always_valid_and_change_nothing():
    state = world()
    verdict, after = state.step(parse_action("LoLError()"))
    assert verdict and after is state


def test_apply_refuses_invalid_and_states_are_immutable():
    state = world()
    with pytest.raises(InvalidAction, match="UE_robot"):
        state.apply(parse_action("ro_x.pick(obj_cup)"))
    after = state.apply(parse_action("ro_arm.pick(obj_cup)"))
    assert state.robots["ro_arm"].holding is None and after.robots["ro_arm"].holding == "obj_cup"
