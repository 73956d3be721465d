"""The observer's SQLite store and the report built from it (real SQLite files in tmp dirs)."""

from __future__ import annotations

import random

import pytest
from small_world import ARM, DOG, SITE
from small_world import PLAN as FULL_PLAN

from fleet_lab.evaluation.mission import mission_rpas
from fleet_observer.report import bars, gantt_png, timeline
from fleet_observer.store import Store, StoreError
from protocol import messages as M
from protocol.results import executed_plan

PLAN = FULL_PLAN[:-1]  # the actions; the store adds the closing signal


def mission_events(mid: str = "m1", fail_step: int | None = None) -> list[M.MissionEvent]:
    bodies: list = []
    t = 1000.0
    for step, text in enumerate(PLAN):
        robot, rest = text.split(".", 1)
        skill, args = rest.rstrip(")").split("(")
        call = M.ToolCall(call_id=f"{mid}-{step}", robot=robot, skill=skill,
                          args=[a.strip() for a in args.split(",")])
        ok = step != fail_step
        bodies += [M.Planned(step=step, action=text), M.Dispatched(step=step, call=call),
                   M.Result(step=step, result=M.SkillResult(
                       call_id=call.call_id, ok=ok, code=None if ok else "robot_lost",
                       duration_s=0.5))]
    bodies += [M.Signalled(step=len(PLAN), signal="endPlanning"),
               M.Ended(state="succeeded", reason="endPlanning", steps=len(PLAN))]
    out = []
    for seq, body in enumerate(bodies):
        t += 0.25
        out.append(M.MissionEvent(mission_id=mid, seq=seq, stamp=t, event=body))
    return out


def test_events_in_any_order_and_twice_give_the_same_record(tmp_path):
    events = mission_events()
    shuffled = events + events[:5]
    random.Random(7).shuffle(shuffled)
    with Store(tmp_path / "a.db") as store, store.batch():
        added = [store.add_event(e) for e in shuffled]
    assert sum(added) == len(events)
    with Store.reader(tmp_path / "a.db") as store:
        assert [e.seq for e in store.events("m1")] == list(range(len(events)))
        steps = store.steps("m1")
        assert [s.action for s in steps] == PLAN and all(s.ok for s in steps)
        assert steps[1].robot == "ro_arm" and steps[1].args == ["obj_cup"]
        assert steps[0].finished_at > steps[0].dispatched_at > steps[0].planned_at
        mission = store.mission("m1")
        assert (mission.state, mission.events) == ("succeeded", len(events))
        assert store.unfinished() == []


def test_a_status_reply_fills_what_was_missed(tmp_path):
    events = mission_events()
    with Store(tmp_path / "b.db") as store:
        with store.batch():
            for e in events[:4]:
                store.add_event(e)
        assert store.unfinished() == ["m1"]
        status = M.MissionStatus(mission_id="m1", task="bring the cup", state="succeeded",
                                 reason="endPlanning", executed=PLAN, created=999.0,
                                 events=events, reference_plan=PLAN + ["endPlanning()"])
        with store.batch():
            assert store.add_status(status) == len(events) - 4
            assert store.add_status(status) == 0
        mission = store.mission("m1")
        assert mission.task == "bring the cup" and mission.reference_plan[-1] == "endPlanning()"
        assert store.seqs("m1") == list(range(len(events)))
        # a late, stale status does not undo the end
        with store.batch():
            store.add_status(M.MissionStatus(mission_id="m1", state="running"))
        mission = store.mission("m1")
        assert mission.state == "succeeded" and mission.task == "bring the cup"
        assert mission.reference_plan is not None


def test_robots_and_environment(tmp_path):
    with Store(tmp_path / "c.db") as store, store.batch():
        store.robot_joined(DOG, 1.0)
        store.robot_state(M.RobotState(name="ro_dog", position="position#2", busy=True))
        store.robot_left("ro_dog", 2.0)
        store.set_env("m1", None, [DOG, ARM], 3.0, True)
        store.fill_site(SITE)
    with Store.reader(tmp_path / "c.db") as store:
        [row] = store.robots()
        assert (row["alive"], row["position"], row["busy"], row["left_at"]) == (0, "position#2", 0, 2.0)
        site, robots, exact = store.env("m1")
        assert site == SITE and [r.name for r in robots] == ["ro_dog", "ro_arm"] and exact
    with pytest.raises(StoreError, match="no such database"):
        Store.reader(tmp_path / "missing.db")


def test_report_timeline_gantt_and_rpas(tmp_path):
    events = mission_events(fail_step=None)
    with Store(tmp_path / "d.db") as store, store.batch():
        for e in events:
            store.add_event(e)
        store.add_status(M.MissionStatus(mission_id="m1", task="bring the cup", state="succeeded",
                                         reference_plan=PLAN + ["endPlanning()"]))
        store.set_env("m1", SITE, [DOG, ARM], 1.0, True)
    with Store.reader(tmp_path / "d.db") as store:
        mission, steps = store.mission("m1"), store.steps("m1")
        evs, env = store.events("m1"), store.env("m1")
    lines = timeline(evs)
    assert lines[0].t == 0 and "dispatched ro_dog.moveto(none, position#3)" in lines[1].text
    assert "ended succeeded" in lines[-1].text
    chart = bars(steps)
    assert [b.robot for b in chart] == ["ro_dog", "ro_arm", "ro_arm", "ro_dog"]
    assert all(b.end > b.start for b in chart)
    png = gantt_png(mission, steps, tmp_path / "g.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plan = executed_plan(e.event for e in evs)
    assert plan == PLAN + ["endPlanning()"]
    figures = mission_rpas(mission.id, mission.task, mission.reference_plan, env, plan)
    assert figures.asr == 100.0 and figures.goal_reached
    assert figures.rpas == pytest.approx((figures.asr + figures.expert) / 2)
    assert "no reference plan" in mission_rpas(mission.id, mission.task, None, env, plan)
