"""The trained goal-confidence calibrator (symbolic/calibration.py, fleet_lab/evaluation/
calibrate.py): trained by `fleet eval calibrate` from generated and dev tasks into the cache,
read by goal inference where present; missing or damaged, the heuristic confidence stands."""

import json

import pytest

from fleet_lab.evaluation.calibrate import CalibrationError, examples, records, train
from fleet_planner.symbolic import calibration
from fleet_planner.symbolic.embeddings import LexicalEmbedder
from fleet_planner.symbolic.infer import infer
from fleet_planner.world import WorldState

LEX = LexicalEmbedder()


@pytest.fixture(scope="module")
def rows():
    return examples(records([], 40, 3), LEX)


def test_trained_on_generated_tasks_it_is_saved_loaded_and_used_by_inference(rows, tmp_path, monkeypatch):
    cal, report = train(rows, "40 generated")
    assert report.examples == len(rows) >= 20 and 0.0 <= report.brier_calibrated <= 1.0
    monkeypatch.setenv("FLEET_CACHE_DIR", str(tmp_path))
    path = cal.save()
    assert path == tmp_path / "calibration" / "goal-confidence-v1.json"
    loaded = calibration.load()
    assert loaded == cal
    record = records([], 1, 5)[0]
    found = infer(record.task, WorldState.build(record.site, record.robots), LEX)
    assert found.calibrated == pytest.approx(cal.probability(found)) and 0.0 <= found.confidence <= 1.0


def test_missing_or_damaged_the_heuristic_confidence_stands(tmp_path, monkeypatch, caplog):
    monkeypatch.setenv("FLEET_CACHE_DIR", str(tmp_path))
    assert calibration.load() is None
    bad = tmp_path / "other" / "calibration" / "goal-confidence-v1.json"
    bad.parent.mkdir(parents=True)
    bad.write_text(json.dumps({"features": ["bias"], "weights": [1.0]}), encoding="utf-8")
    monkeypatch.setenv("FLEET_CACHE_DIR", str(tmp_path / "other"))
    assert calibration.load() is None and "does not load" in caplog.text
    record = records([], 1, 5)[0]
    found = infer(record.task, WorldState.build(record.site, record.robots), LEX)
    assert found.calibrated is None and found.confidence == found.heuristic_confidence


def test_held_out_files_never_train_and_too_few_examples_are_refused(rows, tmp_path):
    held = tmp_path / "heldout_x.jsonl"
    held.write_text("", encoding="utf-8")
    with pytest.raises(CalibrationError, match="held-out file"):
        records([held], 0, 0)
    with pytest.raises(CalibrationError, match="too few"):
        train(rows[:5], "five")
