"""`fleet data generate | sft` and `fleet eval | eval show` as a user runs them (subprocesses)."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).parent


def fleet(*args, env=None, cwd=None):
    full = {**os.environ, "PYTHONPATH": str(TESTS), **(env or {})}
    return subprocess.run([sys.executable, "-m", "fleet_cli", *map(str, args)], capture_output=True,
                          text=True, timeout=120, env=full, cwd=cwd)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "gen.jsonl"
    out = fleet("data", "generate", "--tasks", 12, "--seed", 2, "--out", path)
    assert out.returncode == 0, out.stderr
    assert "wrote 12 records" in out.stdout
    return path


def test_generated_file_validates_clean(data):
    out = fleet("validate", data)
    assert out.returncode == 0, out.stdout
    assert "12 / 12" in out.stdout


def test_eval_several_planners_one_table_and_show(tmp_path, data):
    run = tmp_path / "run"
    out = fleet("eval", data, "--backend", f"eval_backends:Oracle,data={data},label=oracle",
                "--backend", "eval_backends:Wrong,label=wrong", "-p", f"self={data}",
                "--teacher-forced", "--out", run)
    assert out.returncode == 0, out.stderr
    assert "expert (rubric)" in out.stdout and "not an LLM judge" in out.stdout
    rows = {r["planner"]: r for r in csv.DictReader((run / "table.csv").read_text().splitlines())}
    assert set(rows) == {"oracle", "wrong", "self"}
    assert rows["oracle"]["RPAS"] == "100.00" and rows["oracle"]["TF"] == "100.00"
    assert rows["wrong"]["UE"] == "100.00" and rows["wrong"]["judge"] == "rubric"
    table = json.loads((run / "table.json").read_text())
    assert table["judge"] == "rubric" and [r["planner"] for r in table["rows"]] == ["self", "oracle", "wrong"]
    assert (run / "chart.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rid = json.loads(data.read_text().splitlines()[0])["id"]
    shown = fleet("eval", "show", run, rid)
    assert shown.returncode == 0, shown.stderr
    assert "oracle" in shown.stdout and "wrong" in shown.stdout and "UE_robot" in shown.stdout
    assert "rubric" in shown.stdout


def test_interrupted_eval_resumes(tmp_path, data):
    run = tmp_path / "run"
    args = ("eval", data, "--backend", f"eval_backends:Oracle,data={data},label=o", "--out", run)
    crashed = fleet(*args, env={"FLEET_TEST_CRASH_AT": "5"})
    assert crashed.returncode == 2 and "run the same command again to resume" in crashed.stderr
    assert len((run / "samples" / "o.jsonl").read_text().splitlines()) == 4
    resumed = fleet(*args)
    assert resumed.returncode == 0, resumed.stderr
    assert len((run / "samples" / "o.jsonl").read_text().splitlines()) == 12


def test_bad_eval_input_is_one_line_exit_2(tmp_path, data):
    cases = [
        (("eval", tmp_path / "missing.jsonl", "-p", data), "no such file"),
        (("eval", data), "name at least one"),
        (("eval", data, "--backend", "nosuch"), "unknown backend"),
        (("eval", data, "-p", tmp_path / "none.jsonl"), "no such file"),
        (("eval", "show", tmp_path, "x"), "not an evaluation run"),
        (("data", "generate", "--tasks", 5, "--scenarios", 500, "--out", tmp_path / "x.jsonl"), "scenarios"),
    ]
    here = tmp_path / "cwd"
    here.mkdir()
    for args, words in cases:
        out = fleet(*args, cwd=here)
        assert out.returncode == 2, (args, out.stdout, out.stderr)
        assert words in out.stderr and out.stderr.strip().count("\n") == 0, out.stderr
    assert not (here / "runs").exists()  # bad input leaves no run folder behind


def test_sft_file_is_read_by_the_trainer(tmp_path, data):
    out_path = tmp_path / "sft.jsonl"
    out = fleet("data", "sft", data, out_path)
    assert out.returncode == 0, out.stderr
    from fleet_lab.training import load_sft

    examples = load_sft(out_path)
    lines = [json.loads(x) for x in out_path.read_text().splitlines()]
    assert len(examples) == len(lines) > 12
    assert all(len(x["messages"][-1]["tool_calls"]) == 1 for x in lines)
