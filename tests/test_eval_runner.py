"""The evaluation runner with known-answer backends: free-running, teacher-forced, retries,
incremental writing and resume, predictions files, the backend/judge registry."""

import json

import pytest
from eval_backends import Flaky, Oracle, Wrong

from fleet_lab.datagen.generate import Config, generate
from fleet_lab.evaluation.judge import RubricJudge
from fleet_lab.evaluation.judges import create_judge
from fleet_lab.evaluation.predictions import PredictionsError, read_predictions
from fleet_lab.evaluation.runner import EvalError, Options, Planner, RunDir, evaluate_planner
from fleet_lab.evaluation.scoring import prepare
from fleet_lab.multiplan import load
from fleet_planner.backends import SpecError, create_backend, parse_spec


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    path = tmp_path_factory.mktemp("eval") / "data.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in generate(Config(tasks=24, seed=11))))
    return path


@pytest.fixture(scope="module")
def refs(data):
    return [prepare(r) for r in load(data).records]


def run(tmp_path, data, refs, planner, options=Options(), spec="x"):
    run_dir = RunDir.open(tmp_path / "run", data, "rubric")
    run_dir.register(planner, spec, options)
    return run_dir, evaluate_planner(run_dir, refs, planner, RubricJudge(), options)


def test_oracle_free_and_teacher_forced_scores_full_marks(tmp_path, data, refs):
    _, s = run(tmp_path, data, refs, Planner("oracle", backend=Oracle(str(data))),
               Options(teacher_forced=True))
    assert (s.n, s.asr, s.expert, s.rpas, s.gcs, s.exact) == (24, 100.0, 100.0, 100.0, 100.0, 100.0)
    assert all(v == 0.0 for v in s.rates.values())
    assert s.tf_accuracy == 100.0 and s.tf_samples == sum(len(r.samples) for r in refs)


def test_wrong_backend_is_diagnosed(tmp_path, data, refs):
    run_dir, s = run(tmp_path, data, refs, Planner("wrong", backend=Wrong()))
    assert s.asr == 0.0 and s.rates["UE"] == 100.0 and s.subtype_rates["UE_robot"] == 100.0
    assert s.rates["EE"] == 100.0 and s.gcs == 0.0
    line = json.loads((run_dir.path / "samples" / "wrong.jsonl").read_text().splitlines()[0])
    assert line["plan"] == ["ro_ghost.pick(obj_nothing)"] and line["end"] == "failed"


def test_retries_feed_rejections_back(tmp_path, data, refs):
    raw_dir, raw = run(tmp_path / "a", data, refs, Planner("flaky", backend=Flaky(str(data))))
    assert raw.rates["UE"] == 100.0 and raw.asr == 0.0
    fed_dir, fed = run(tmp_path / "b", data, refs, Planner("flaky", backend=Flaky(str(data))),
                       Options(retries=1))
    assert fed.asr == 100.0 and fed.rates["UE"] == 0.0
    lines = [json.loads(x) for x in (fed_dir.path / "samples" / "flaky.jsonl").read_text().splitlines()]
    assert all(x["rejected"] == 1 for x in lines)


def test_interrupted_run_keeps_its_samples_and_resumes(tmp_path, data, refs):
    crashing = Planner("p", backend=Oracle(str(data), crash_at=6))
    with pytest.raises(EvalError, match="keeps 5 scored sample"):
        run(tmp_path, data, refs, crashing)
    samples = tmp_path / "run" / "samples" / "p.jsonl"
    assert len(samples.read_text().splitlines()) == 5
    with samples.open("a") as fh:
        fh.write('{"id": "torn')  # a write cut short by a kill
    fresh = Oracle(str(data))
    _, s = run(tmp_path, data, refs, Planner("p", backend=fresh))
    assert s.n == 24 and s.asr == 100.0 and fresh.missions == 19
    assert len(samples.read_text().splitlines()) == 24


def test_run_folder_refuses_other_data_or_settings(tmp_path, data, refs):
    run(tmp_path, data, refs, Planner("p", predictions=read_predictions(data)))
    other = tmp_path / "other.jsonl"
    other.write_text(data.read_text().splitlines()[0] + "\n")
    with pytest.raises(EvalError, match="another data file"):
        RunDir.open(tmp_path / "run", other, "rubric")
    with pytest.raises(EvalError, match="judge"):
        RunDir.open(tmp_path / "run", data, "llm:x")
    run_dir = RunDir.open(tmp_path / "run", data, "rubric")
    with pytest.raises(EvalError, match="other settings"):
        run_dir.register(Planner("p", predictions={}), "y", Options())


def test_predictions_file_and_missing_records(tmp_path, data, refs):
    lines = data.read_text().splitlines()[:10]
    preds = tmp_path / "p.jsonl"
    preds.write_text("".join(json.dumps({"id": json.loads(x)["id"], "plan": json.loads(x)["Planning"]})
                             + "\n" for x in lines))
    _, s = run(tmp_path, data, refs, Planner("p", predictions=read_predictions(preds)))
    assert s.n == 24 and s.gcs == pytest.approx(100 * 10 / 24)  # missing ones are empty plans


@pytest.mark.parametrize("line, words", [
    ("not json", "line 1: not JSON"),
    ('{"plan": []}', "'id' is missing"),
    ('{"id": "a", "plan": "ro_x.pick(obj_y)"}', "must be a list"),
    ('{"id": "a", "plan": [1]}', "step 1 must be a string"),
    ('{"id": "a"}', "no 'plan'"),
    ('{"id": "a", "plan": []}\n{"id": "a", "plan": []}', "line 2: id 'a' appears twice"),
])
def test_bad_predictions_are_named(tmp_path, line, words):
    path = tmp_path / "p.jsonl"
    path.write_text(line + "\n")
    with pytest.raises(PredictionsError, match=words):
        read_predictions(path)


def test_specs_and_registry():
    spec = parse_spec("openai,model=qwen,temperature=0.5,strict=false,label=qwen-small")
    assert spec.name == "openai" and spec.label == "qwen-small"
    assert spec.options == {"model": "qwen", "temperature": 0.5, "strict": False}
    assert create_judge("rubric").label == "rubric"
    label, backend = create_backend("eval_backends:Wrong", allow_import=True)
    assert label == "eval_backends:Wrong" and backend.name == "wrong"
    for bad, words in [("nosuch", "unknown backend"), ("openai,model", "not key=value"),
                       ("eval_backends:Missing", "has no Missing"), ("eval_backends:Wrong,x=1", "x")]:
        with pytest.raises(SpecError, match=words):
            create_backend(bad, allow_import=True)


def test_on_error_fail_scores_the_record_as_failed_and_goes_on(tmp_path, data, refs):
    planner = Planner("p", backend=Oracle(str(data), crash_at=20))
    run_dir, s = run(tmp_path, data, refs, planner, Options(on_error="fail"))
    assert s.n == 24 and planner.errors == 5 and s.gcs == pytest.approx(100 * 19 / 24)
    ends = [json.loads(x)["end"] for x in (run_dir.path / "samples" / "p.jsonl").read_text().splitlines()]
    assert ends[19:] == ["error: RuntimeError: the oracle's server went away"] * 5


def test_a_run_on_fewer_records_counts_only_those(tmp_path, data, refs):
    oracle = Oracle(str(data))
    _, small = run(tmp_path, data, refs, Planner("p", backend=oracle))
    assert small.n == 24
    _, fewer = run(tmp_path, data, refs[:10], Planner("p", backend=oracle))
    assert fewer.n == 10 and oracle.missions == 24  # nothing replayed, nothing extra counted
