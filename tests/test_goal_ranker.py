"""The learned goal ranker (symbolic/ranker.py, fleet_lab/evaluation/ranker.py): candidates from
the inference's runner-ups, a softmax model trained by `fleet eval train-ranker` into the cache,
used by goal inference where present; missing or damaged, the rules' choice stands."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from test_goal_inference import LEX, STATE

from fleet_lab.evaluation import ranker as T
from fleet_lab.evaluation.calibrate import records
from fleet_planner.symbolic import ranker as R
from fleet_planner.symbolic.goals import place_holds
from fleet_planner.symbolic.infer import infer

TASK = "put the cup on seat 1"


@pytest.fixture(autouse=True)
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FLEET_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("FLEET_GOAL_RANKER", "1")
    monkeypatch.setattr(R, "_loaded", {})


def test_candidates_start_with_the_rules_choice_and_replace_one_goal_by_a_runner_up():
    found = infer(TASK, STATE, LEX, "user#1")
    cands = R.candidates(found, STATE, "user#1")
    keys = [sorted(c.key) for c in cands]
    assert keys[0] == ["obj_cup_1@ws_seat_1"] and ["obj_cup_2@ws_seat_1"] in keys
    assert ["obj_cup_1@user#1"] in keys and len({tuple(k) for k in keys}) == len(keys)
    assert all(not place_holds(STATE, g) for c in cands for g in c.goals)  # nothing already done
    x = R.features(TASK, cands, found, STATE, LEX, "user#1")
    assert x.shape == (len(cands), len(R.FEATURES)) and x[0, 0] == 1.0 and not x[1:, 0].any()


def test_fit_learns_the_feature_that_marks_the_right_candidate():
    rng = np.random.default_rng(0)
    groups = []
    for _ in range(40):
        x = rng.normal(size=(4, len(R.FEATURES)))
        right = int(rng.integers(4))
        x[:, 2] = 0.0
        x[right, 2] = 1.0  # cosine_gain decides
        groups.append((x, right))
    model = R.fit(groups)
    assert all(int(np.argmax(model.scores(x))) == right for x, right in groups)


def test_an_opted_in_cached_ranker_is_used_by_inference_and_says_so(tmp_path, monkeypatch):
    weights = [0.0] * len(R.FEATURES)
    weights[R.FEATURES.index("object_swap")] = 5.0  # prefers the other cup, to see it applied
    model = R.Ranker(tuple(weights), "test")
    assert model.save() == tmp_path / "ranker" / "goal-ranker-v1.json" and R.load() == model
    ranked = infer(TASK, STATE, LEX, "user#1")
    assert ranked.goals.describe() == ["obj_cup_2@ws_seat_1"]
    assert ranked.choices[0] == ["obj_cup_2@ws_seat_1"] and "learned ranker chose" in ranked.notes[-1]
    assert infer(TASK, STATE, LEX, "user#1", rank=False).goals.describe() == ["obj_cup_1@ws_seat_1"]
    monkeypatch.delenv("FLEET_GOAL_RANKER")  # off by default: cached but not opted in
    assert infer(TASK, STATE, LEX, "user#1").goals.describe() == ["obj_cup_1@ws_seat_1"]


def test_missing_or_damaged_the_rules_choice_stands(tmp_path, caplog):
    assert R.load() is None
    bad = R.cache_path()
    bad.parent.mkdir(parents=True)
    bad.write_text(json.dumps({"features": ["cosine"], "weights": [1.0]}), encoding="utf-8")
    R._loaded.clear()
    assert R.load() is None and "does not load" in caplog.text
    assert infer(TASK, STATE, LEX, "user#1").goals.describe() == ["obj_cup_1@ws_seat_1"]


def test_trained_on_generated_tasks_it_cross_validates_and_reports():
    tasks = T.tasks(records([], 24, 3), LEX)
    assert len(tasks) == 24 and all(len(t.ok) == len(t.x) == len(t.impractical) for t in tasks)
    cv = T.cross_validate(tasks[:16], tasks[16:], folds=2)
    assert cv.tasks == 16 and 0.0 <= cv.ranked_right <= cv.oracle <= 1.0
    fitted = T.summary(T.picks(T.fit(tasks), tasks))
    assert fitted.ranked_right >= fitted.rule_right - 0.1 and "rules ->" in fitted.line()


def test_train_ranker_refuses_a_held_out_file(tmp_path):
    held = tmp_path / "heldout_x.jsonl"
    held.write_text("", encoding="utf-8")
    out = subprocess.run([sys.executable, "-m", "fleet_cli", "eval", "train-ranker", str(held)],
                         capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert out.returncode == 2 and "held-out file" in out.stderr
