"""The dependency graph of a plan, reservations between missions and the belief that follows the
robots' reports: pure functions and threads, no bus."""

import threading

import pytest

from fleet_cli.sitefiles import load_site
from fleet_planner.belief import WorldBelief
from fleet_planner.reservations import ReservationBook, ReservationTimeout, WaitInfo
from fleet_planner.schedule import Schedule, dependency_graph, depth, resources
from fleet_planner.world import WorldState
from protocol.actions import parse_action
from protocol.messages import RobotState
from protocol.site import RobotCard

OFFICE = load_site("office")
DOG = RobotCard(name="ro_dog1", kind="dog", skills=["moveto(name, position#x)"], workload=3000,
                position="position#1")
DOG2 = DOG.model_copy(update={"name": "ro_dog2"})
ARM = RobotCard(name="ro_arm1", kind="arm", skills=["pick(name)", "place(position#x)", "wipe(name)"],
                workload=1000, position="position#3")
HANDOFF = ["ro_dog1.moveto(none, position#5)", "ro_arm1.pick(obj_cup)", "ro_arm1.place(position#5)",
           "ro_dog1.moveto(obj_cup, position#2)"]


def graph(texts, *cards):
    state = WorldState.build(OFFICE, cards or (DOG, ARM))
    return dependency_graph([parse_action(t) for t in texts], state)


def test_handoff_overlaps_the_carriers_approach_with_the_arms_pick():
    nodes = graph(HANDOFF)
    assert [set(n.after) for n in nodes] == [set(), set(), {0, 1}, {0, 1, 2}]
    assert depth(nodes) == 3  # 4 steps, the first two side by side
    assert resources(nodes) == {"ro_dog1", "ro_arm1", "obj_cup"}


def test_steps_of_one_robot_or_one_object_stay_in_order():
    nodes = graph(["ro_arm1.pick(obj_cup)", "ro_arm1.place(position#6)", "ro_arm1.wipe(obj_coffee)"])
    assert [set(n.after) for n in nodes] == [set(), {0}, {0, 1}]


def test_robots_leaving_one_position_together_do_not_wait_but_two_arrivals_do():
    nodes = graph(["ro_dog1.moveto(none, position#2)", "ro_dog2.moveto(none, position#7)",
                   "ro_dog2.moveto(none, position#2)"], DOG, DOG2, ARM)
    assert [set(n.after) for n in nodes] == [set(), set(), {0, 1}]


def test_a_pick_where_a_carrier_stands_waits_for_it_to_leave():
    # the cup rests at position#3 and the dog stands there: picking it must not race the move
    dog_at_cup = DOG.model_copy(update={"position": "position#3"})
    nodes = graph(["ro_dog1.moveto(none, position#1)", "ro_arm1.pick(obj_cup)"], dog_at_cup, ARM)
    assert nodes[1].after == {0}


def test_schedule_releases_steps_as_their_dependencies_succeed():
    sched = Schedule(graph(HANDOFF))
    assert [n.index for n in sched.ready()] == [0, 1]
    for n in sched.ready():
        sched.start(n)
    assert sched.ready() == []
    sched.finish(sched.nodes[1], True)
    assert sched.ready() == []  # the place still waits for the dog
    sched.finish(sched.nodes[0], True)
    assert [n.index for n in sched.ready()] == [2]
    sched.start(sched.nodes[2])
    sched.finish(sched.nodes[2], False)
    assert sched.stuck and not sched.complete and sched.ready() == []


# reservations

def test_a_second_mission_waits_in_order_and_is_told_who_holds_what():
    book = ReservationBook()
    assert book.hold("m1", {"ro_arm1", "obj_cup"})
    told: list[WaitInfo] = []
    got = threading.Event()
    waiter = threading.Thread(target=lambda: book.hold("m2", {"ro_arm1"}, on_wait=told.append)
                              and got.set())
    waiter.start()
    assert not got.wait(0.3)
    assert told and told[0].describe() == "waiting for ro_arm1 (mission m1)"
    assert told[0].holder == "m1" and book.waiting() == [("m2", ["ro_arm1"])]
    book.release("m1")
    assert got.wait(5)
    waiter.join(5)
    assert book.holders() == {"ro_arm1": "m2"}


def test_first_come_first_served_even_when_a_later_request_could_go_first():
    book = ReservationBook()
    book.hold("m1", {"ro_arm1"})
    order: list[str] = []
    t2 = threading.Thread(target=lambda: book.hold("m2", {"ro_arm1", "ro_dog1"})
                          and order.append("m2"))
    t2.start()
    assert _until(lambda: book.waiting())
    t3 = threading.Thread(target=lambda: book.hold("m3", {"ro_dog1"}) and order.append("m3"))
    t3.start()
    assert _until(lambda: len(book.waiting()) == 2)
    assert order == []  # the dog is free, but m2 asked for it first
    book.release("m1")
    t2.join(5)
    assert order == ["m2"]
    book.release("m2")
    t3.join(5)
    assert order == ["m2", "m3"]


def test_two_missions_wanting_each_others_robots_do_not_deadlock():
    book = ReservationBook()
    book.hold("m1", {"ro_arm1"})
    book.hold("m2", {"ro_dog1"})
    done: list[str] = []
    t1 = threading.Thread(target=lambda: book.hold("m1", {"ro_arm1", "ro_dog1"})
                          and done.append("m1"))
    t1.start()
    assert _until(lambda: book.waiting())
    assert book.holder("ro_arm1") is None  # m1 waits empty-handed
    t2 = threading.Thread(target=lambda: book.hold("m2", {"ro_dog1", "ro_arm1"})
                          and done.append("m2"))
    t2.start()  # m2 queues behind m1 and so lets go of the dog: m1 goes first
    t1.join(5)
    assert done == ["m1"] and book.held_by("m1") == {"ro_arm1", "ro_dog1"}
    book.release("m1")
    t2.join(5)
    assert done == ["m1", "m2"] and book.held_by("m2") == {"ro_arm1", "ro_dog1"}


def test_wait_times_out_with_a_reason_and_cancel_ends_it():
    book = ReservationBook()
    book.hold("m1", {"ro_arm1"})
    with pytest.raises(ReservationTimeout, match=r"ro_arm1 \(mission m1\)"):
        book.hold("m2", {"ro_arm1"}, timeout_s=0.2)
    cancel = threading.Event()
    cancel.set()
    assert book.hold("m2", {"ro_arm1"}, cancel=cancel) is False
    assert book.waiting() == [] and book.holders() == {"ro_arm1": "m1"}


def test_keep_survives_a_wait_and_the_rest_is_released_when_no_longer_needed():
    book = ReservationBook()
    book.hold("m1", {"ro_arm1", "obj_cup", "ro_dog1"})
    book.hold("m1", {"ro_arm1", "obj_cup"})
    assert book.held_by("m1") == {"ro_arm1", "obj_cup"}
    book.hold("m2", {"ro_drone1"})
    with pytest.raises(ReservationTimeout):
        book.hold("m1", {"ro_drone1"}, keep={"ro_arm1", "obj_cup"}, timeout_s=0.2)
    assert book.held_by("m1") == {"ro_arm1", "obj_cup"}


# the belief follows the robots

def report(name, position, holding=None, **kw):
    return RobotState(name=name, position=position, holding=holding, **kw)


def test_a_robots_report_wins_over_the_belief():
    reports = {"ro_arm1": report("ro_arm1", "position#3", "obj_cup")}
    belief = WorldBelief(WorldState.build(OFFICE, []), lambda: reports)
    state = belief.snapshot([DOG, ARM])
    assert state.robots["ro_arm1"].holding == "obj_cup"
    assert state.objects["obj_cup"].held_by == "ro_arm1"
    assert not state.check(parse_action("ro_arm1.pick(obj_coffee)"))  # its gripper is full
    reports["ro_arm1"] = report("ro_arm1", "position#3", None)
    state = belief.snapshot([DOG, ARM])
    assert state.objects["obj_cup"].held_by is None
    assert state.objects["obj_cup"].position == "position#3"


def test_reports_during_a_call_or_from_before_its_end_do_not_count():
    reports = {}
    belief = WorldBelief(WorldState.build(OFFICE, []), lambda: reports)
    belief.snapshot([DOG, ARM])
    belief.begin("ro_dog1")
    reports["ro_dog1"] = report("ro_dog1", "position#1", busy=True)
    move = parse_action("ro_dog1.moveto(none, position#2)")
    belief.record(move)
    belief.end("ro_dog1", duration_s=1.0)
    stale = report("ro_dog1", "position#1", stamp=0.0)  # from before the call
    reports["ro_dog1"] = stale
    assert belief.snapshot([DOG, ARM]).robots["ro_dog1"].position == "position#2"
    assert not belief.confirmed(["ro_dog1"])
    reports["ro_dog1"] = report("ro_dog1", "position#2")
    belief.snapshot([DOG, ARM])
    assert belief.confirmed(["ro_dog1", "ro_arm1"])
    end = report("ro_dog1", "position#7", seq=9)
    belief.begin("ro_dog1")
    belief.end("ro_dog1", 0.5, end_state=end)  # the result's own end state counts at once
    assert belief.snapshot([DOG, ARM]).robots["ro_dog1"].position == "position#7"


def _until(predicate, timeout=5.0):
    done = threading.Event()
    for _ in range(int(timeout / 0.02)):
        if predicate():
            return True
        done.wait(0.02)
    return False


def test_the_gantt_figures_count_the_time_robots_work_at_once():
    from fleet_observer.report import Bar, overlap_s

    chart = [Bar("ro_dog1", 0.0, 1.0, "moveto", True), Bar("ro_arm1", 0.5, 1.5, "pick", True),
             Bar("ro_arm1", 1.5, 2.0, "place", True)]
    assert overlap_s(chart) == (2.0, 0.5)
    assert overlap_s([]) == (0.0, 0.0)
