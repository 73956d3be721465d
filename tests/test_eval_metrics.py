"""RPAS metrics, MRED diagnosis and the rubric on a hand-written hand-off world, with values
computed by hand (the arithmetic is in the comments)."""

import pytest

from fleet_lab.evaluation import metrics as m
from fleet_lab.evaluation.judge import RubricJudge
from fleet_lab.evaluation.scoring import prepare, score
from fleet_lab.multiplan import Record
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [
        {"name": "ws_ground", "positions": ["position#1", "position#2"]},
        {"name": "ws_shelf", "positions": ["position#3", "position#4"]},
        {"name": "ws_desk", "positions": ["position#5"]},
    ],
    "objects": [{"name": "obj_cup", "position": "position#3", "weight": 80},
                {"name": "obj_pen", "position": "position#1", "weight": 10}],
})
ROBOTS = [
    RobotCard(name="ro_drone", kind="drone", skills=["moveto(name, position#x)"], workload=200,
              position="position#1"),
    RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"], workload=100,
              position="position#3"),
    RobotCard(name="ro_carwitharm", kind="carwitharm",
              skills=["moveto(name, position#x)", "pick(name)", "place(position#x)"], workload=500,
              position="position#2"),
]
REF = ["ro_drone.moveto(none, position#4)", "ro_arm.pick(obj_cup)", "ro_arm.place(position#4)",
       "ro_drone.moveto(obj_cup, position#5)"]


def reference(plan=REF):
    return prepare(Record("r1", "test", "take the cup to the desk", SITE, ROBOTS, list(plan)))


def run(pred, plan=REF, nexts=None):
    s, diag = score(reference(plan), pred, nexts, RubricJudge())
    return s, diag


def test_canonical_form_ignores_spacing_quotes_case_and_syntax():
    assert m.canon("moveto(ro_drone, none, position#4)") == m.canon("ro_drone.moveto(none,position#4)")
    assert m.canon("RO_ARM.pick( 'obj_cup' )") == "ro_arm.pick(obj_cup)"
    assert m.canon("endplanning()") == "endPlanning()"
    assert m.canon("the arm picks the cup") is None and m.canon(42) is None


def test_unparsable_steps_never_match_even_each_other():
    assert m.common_prefix([None], [None]) == 0
    assert m.asr(["a()", None], ["a()", None]) == 0.5
    assert not m.exact_match([None], [None])
    assert not m.next_action_correct("garbage", "garbage")


def test_one_trailing_end_is_dropped():
    assert m.drop_end(["x", m.END_CANON]) == ["x"]
    assert m.drop_end([m.END_CANON, m.END_CANON]) == [m.END_CANON]
    assert m.asr([], []) == 1.0 and m.asr([m.END_CANON], []) == 1.0 and m.asr(["x"], []) == 0.0


def test_oracle_scores_full_marks():
    s, diag = run([*REF, "endPlanning()"])
    assert (s.asr, s.exact, s.gcs, s.types, s.ending) == (1.0, True, True, (), "")
    assert s.expert == 100.0 and s.rpas == 100.0 and diag.accepted == 4


def test_empty_prediction():
    s, _ = run([])
    # ASR 0/4; stopped before the goal; rubric: no step while 4 were needed -> every part 0
    assert (s.asr, s.exact, s.gcs, s.types, s.ending) == (0.0, False, False, ("EE",),
                                                          "stopped before the goal")
    assert s.expert == 0.0 and s.rpas == 0.0


def test_prediction_longer_than_the_reference():
    s, _ = run([*REF, "ro_carwitharm.moveto(none, position#1)", "endPlanning()"])
    # ASR = lcp 4 / 4 = 1, not exact, the goal held after step 4 and it went on: EE.
    assert (s.asr, s.exact, s.gcs, s.types) == (1.0, False, True, ("EE",))
    assert s.ending == "went on after the goal"
    # feasibility 5/5 = 100, goal 100, efficiency 100 * (4+1)/(5+1) = 83.333, ending 0
    # -> 0.25*100 + 0.4*100 + 0.2*83.333 + 0 = 81.6667; RPAS = (100 + 81.6667) / 2
    assert s.expert == pytest.approx(81.6667, abs=1e-3)
    assert s.rpas == pytest.approx(90.8333, abs=1e-3)


def test_actions_differing_only_in_spacing_or_quotes_match():
    s, _ = run(["moveto(ro_drone, none, position#4)", "ro_arm.pick( 'obj_cup' )",
                'RO_ARM.place("position#4")', "ro_drone.moveto(obj_cup,position#5)"])
    assert s.asr == 1.0 and s.exact and s.gcs and s.expert == 100.0


def test_unregistered_names_have_their_subtypes():
    s, diag = run(["ro_drone.moveto(none, position#4)", "ro_cat.pick(obj_cup)",
                   "ro_arm.pick(obj_unicorn)", "ro_arm.fly(obj_cup)",
                   "ro_drone.moveto(none, position#42)", "endPlanning()"])
    assert s.asr == 0.25  # 1 / 4
    assert s.types == ("UE", "EE") and s.subtypes == ("UE_obj", "UE_pos", "UE_robot", "UE_skill")
    assert [v.code for v in diag.steps] == [None, "UE_robot", "UE_obj", "UE_skill", "UE_pos", None]
    # feasibility 1/5 = 20, goal 0, efficiency 0, ending 0 -> 0.25 * 20 = 5; RPAS (25 + 5) / 2
    assert s.expert == 5.0 and s.rpas == 15.0


def test_position_plan_and_syntax_errors():
    s, _ = run(["ro_arm.pick(obj_pen)", "ro_arm.place(position#3)", "ro_arm.pick(obj_cup, position#3)",
                "the arm picks the cup"])
    assert s.types == ("PoE", "PlE", "SE", "EE") and s.subtypes == ("SE_parse",)
    assert s.asr == 0.0 and s.expert == 0.0  # 0 of 4 accepted, nothing reached


def test_stopped_before_the_goal():
    s, _ = run([*REF[:2], "endPlanning()"])
    # ASR 2/4; feasibility 100, goal 0 (the cup is in the arm's hand at position#3), ending 0
    assert (s.asr, s.gcs, s.ending) == (0.5, False, "stopped before the goal")
    assert s.expert == 25.0 and s.rpas == 37.5


def test_impractical_signals():
    right, _ = run(["LoAError()"], plan=["LoAError()"])
    assert (right.asr, right.exact, right.gcs, right.types, right.expert) == (1.0, True, True, (), 100.0)
    wrong, _ = run(["LoSError()"], plan=["LoAError()"])
    # goal 25 for another impractical signal, efficiency 25 * 1/1: 25 + 10 + 5 + 0 = 40
    assert (wrong.asr, wrong.gcs, wrong.ending, wrong.expert) == (
        0.0, False, "wrong impractical signal", 40.0)
    missing, _ = run(["endPlanning()"], plan=["LoAError()"])
    # an empty plan on an impractical task earns nothing (no feasibility credit either)
    assert (missing.asr, missing.ending, missing.expert) == (0.0, "missing impractical signal", 0.0)
    feasible, _ = run(["LoLError()"])
    assert (feasible.gcs, feasible.ending, feasible.expert) == (
        False, "impractical signal on a feasible task", 0.0)
    after, _ = run(["LoAError()", "ro_drone.moveto(none, position#1)"], plan=["LoAError()"])
    assert (after.asr, after.exact, after.gcs, after.ending) == (1.0, False, True, "went on after a signal")


def test_partial_step_before_the_signal():
    s, _ = run(["LoAError()"], plan=["ro_arm.pick(obj_cup)", "LoAError()"])
    # the signal is what counts for the goal; ASR sees the missing first step: 0/2
    assert (s.asr, s.gcs, s.ending, s.expert) == (0.0, True, "", 100.0)


def test_teacher_forced_accuracy():
    ref = reference()
    assert [x.target for x in ref.samples][-1] == "endPlanning()"
    nexts = [REF[0], "ro_arm.pick(obj_pen)", None, REF[3].replace(" ", ""), "endplanning()"]
    s, _ = score(ref, REF, nexts, RubricJudge())
    assert (s.tf_correct, s.tf_total) == (3, 5)


def test_summary_aggregates_by_hand():
    a, _ = run([*REF, "endPlanning()"])  # ASR 1, expert 100, no error
    b, _ = run([])  # ASR 0, expert 0, EE
    c, _ = run(["ro_cat.pick(obj_cup)"])  # ASR 0, UE + EE, expert 0
    s = m.summarise("p", [a, b, c])
    assert s.n == 3 and s.asr == pytest.approx(100 / 3) and s.expert == pytest.approx(100 / 3)
    assert s.rates["EE"] == pytest.approx(200 / 3) and s.rates["UE"] == pytest.approx(100 / 3)
    assert s.rates["PoE"] == 0.0 and s.subtype_rates["UE_robot"] == pytest.approx(100 / 3)
    assert s.rpas == pytest.approx(100 / 3) and s.gcs == pytest.approx(100 / 3)
    assert s.tf_accuracy is None


def test_an_object_still_in_hand_is_not_placed():
    mobile = ["ro_carwitharm.moveto(none, position#3)", "ro_carwitharm.pick(obj_cup)",
              "ro_carwitharm.moveto(obj_cup, position#5)", "ro_carwitharm.place(position#5)"]
    s, _ = run(mobile[:3], plan=mobile)  # at position#5, but held: stopped before the goal
    assert (s.asr, s.gcs, s.ending) == (0.75, False, "stopped before the goal")
    full, _ = run(mobile, plan=mobile)
    assert full.gcs and full.types == ()
    other_route, _ = run(REF, plan=mobile)  # the hand-off reaches the same placements
    assert other_route.gcs and other_route.asr == 0.0 and other_route.types == ()
