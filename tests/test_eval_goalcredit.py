"""Goal-condition success on annotated goals, broken references left out, no credit for nothing."""

from fleet_lab.evaluation.judge import RubricJudge
from fleet_lab.evaluation.metrics import summarise
from fleet_lab.evaluation.scoring import prepare, score
from fleet_lab.multiplan import record_from_dict

ENV = {"Workspace": [{"name": "ws_table", "position_on_it": ["position#1", "position#2"]},
                     {"name": "ws_shelf", "position_on_it": ["position#3", "position#4"]}],
       "Robot": [{"name": "ro_carwitharm", "position": "position#1", "workload": 5000,
                  "skill": ["moveto(name, position#x)", "pick(name)", "place(position#x)"]}],
       "Object": [{"name": "obj_cup", "position": "position#1", "weight": 200}],
       "User": []}
REF = ["ro_carwitharm.pick(obj_cup)", "ro_carwitharm.moveto(obj_cup, position#3)",
       "ro_carwitharm.place(position#3)"]


def _record(plan, goals=None):
    row = {"Mission": {"Scenario": "s", "Task": "the cup goes on the shelf"}, "Environment": ENV,
           "Planning": plan, "id": "r1"}
    if goals is not None:
        row["Goals"] = goals
    return record_from_dict(row)


def _score(record, plan):
    return score(prepare(record), plan, None, RubricJudge())[0]


def test_annotated_goal_takes_any_position_of_the_workspace():
    other = ["ro_carwitharm.pick(obj_cup)", "ro_carwitharm.moveto(obj_cup, position#4)",
             "ro_carwitharm.place(position#4)", "endPlanning()"]
    assert _score(_record(REF, ["obj_cup@ws_shelf"]), other).gcs is True
    assert _score(_record(REF), other).gcs is False  # the reference's exact placements
    assert _score(_record(REF, ["obj_cup@ws_shelf"]), ["endPlanning()"]).gcs is False


def test_broken_reference_is_flagged_and_left_out():
    broken = _record(["ro_carwitharm.place(position#3)"])  # places what it never picked
    nothing = _score(broken, ["endPlanning()"])
    assert nothing.gcs is None
    good = _score(_record(REF), [*REF, "endPlanning()"])
    summary = summarise("p", [nothing, good])
    assert (summary.gcs, summary.flagged) == (100.0, 1)
