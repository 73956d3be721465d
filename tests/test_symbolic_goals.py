"""Goal sets: from structured goals, checked on world states."""

import pytest

from fleet_planner.symbolic.goals import GoalError, from_specs, resolve_place
from fleet_planner.world import WorldState
from protocol.actions import parse_action
from protocol.messages import GoalSpec
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_desk", "positions": ["position#3", "position#4"]}],
    "objects": [{"name": "obj_doc", "position": "position#3", "weight": 50},
                {"name": "obj_lock", "position": "position#3", "weight": 10},
                {"name": "obj_pen", "position": "position#4", "weight": 10}],
    "users": [{"name": "user#1", "position": "position#2"}],
})
ARM = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)", "unlock(name)"],
                workload=100, position="position#3")


def state():
    return WorldState.build(SITE, [ARM])


def specs(*texts):
    return [GoalSpec.parse(t) for t in texts]


def test_places_resolve_to_positions():
    s = state()
    assert resolve_place(s, "position#2") == {"position#2"}
    assert resolve_place(s, "ws_desk") == {"position#3", "position#4"}
    assert resolve_place(s, "user#1") == {"position#2"}
    assert resolve_place(s, "me", requester="user#1") == {"position#2"}
    for bad in ("position#9", "ws_attic", "user#7", "kitchen", "me"):
        with pytest.raises(GoalError):
            resolve_place(s, bad)


def test_absent_objects_are_missing_not_errors():
    goals = from_specs(specs("obj_vase@position#1", "obj_doc@ws_ground"), state())
    assert goals.missing == ("obj_vase",)
    assert [str(g) for g in goals.places] == ["obj_doc@ws_ground"]


def test_unlock_gates_what_stands_with_the_lock():
    goals = from_specs(specs("obj_doc@ws_ground", "unlock:obj_lock", "obj_pen@ws_ground"), state())
    (unlock,) = goals.skills
    assert unlock.gates == ("obj_doc",)  # obj_pen is elsewhere
    assert [g.skill for g in goals.gates_of("obj_doc")] == ["unlock"] and not goals.gates_of("obj_pen")


def test_a_skill_gates_its_own_object_only_where_it_can_be_done_as_it_stands():
    from fleet_planner.symbolic.feasibility import assess

    goals = from_specs(specs("obj_lock@ws_ground", "unlock:obj_lock"), state())
    assert goals.skills[0].gates == ("obj_lock",)  # the arm unlocks it on the desk, then moves it
    # the only unlocking arm stands on the ground: the lock goes there first, then is unlocked
    far = RobotCard(name="ro_arm2", kind="arm", skills=["pick(name)", "place(position#x)",
                                                         "unlock(name)"],
                    workload=100, position="position#1")
    carrier = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"],
                        workload=100, position="position#3")
    dog = RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=500,
                    position="position#2")
    s = WorldState.build(SITE, [carrier, far, dog])
    goals = from_specs(specs("obj_lock@ws_ground", "unlock:obj_lock"), s)
    assert goals.skills[0].gates == ()
    assert assess(s, goals).ok  # it was LoA: "no robot can bring obj_lock within its reach"


def test_satisfied_needs_placement_not_holding_and_skills():
    s = state()
    goals = from_specs(specs("obj_pen@ws_desk", "unlock:obj_lock"), s)
    assert goals.unmet(s) == ["unlock:obj_lock"]  # the pen already is on the desk
    s = s.apply(parse_action("ro_arm.unlock(obj_lock)"))
    assert goals.satisfied(s)
    s = s.apply(parse_action("ro_arm.pick(obj_pen)"))
    assert goals.unmet(s) == ["obj_pen@ws_desk"]  # held is not placed
    s = s.apply(parse_action("ro_arm.place(position#3)"))
    assert goals.satisfied(s)


def test_last_placement_of_an_object_wins():
    goals = from_specs(specs("obj_doc@ws_ground", "obj_doc@position#4"), state())
    assert [str(g) for g in goals.places] == ["obj_doc@position#4"]
