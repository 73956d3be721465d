"""`fleet plan` as a user runs it: records, site + robots files, structured goals, bad input."""

import json
import subprocess
import sys
from pathlib import Path

import yaml

QUIRKS = Path(__file__).parent / "data" / "quirks.jsonl"
SITE = {"name": "flat", "workspaces": [
    {"name": "ws_ground", "positions": ["position#1", "position#2"]},
    {"name": "ws_table", "positions": ["position#3", "position#4"]}],
    "objects": [{"name": "obj_cup", "position": "position#4", "weight": 50}],
    "users": [{"name": "user#1", "position": "position#2"}]}
ROBOTS = [{"name": "ro_arm", "skills": ["pick(name)", "place(position#x)"], "workload": 100,
           "position": "position#4"},
          {"name": "ro_dog", "skills": ["moveto(name, position#x)"], "workload": 500,
           "position": "position#1"}]


def fleet(*args):
    return subprocess.run([sys.executable, "-m", "fleet_cli", "plan", *args], capture_output=True,
                          text=True, timeout=240)


def files(tmp_path, robots=ROBOTS, name="robots.json"):
    site = tmp_path / "site.yaml"
    site.write_text(yaml.safe_dump(SITE))
    cards = tmp_path / name
    cards.write_text(json.dumps(robots))
    return str(site), str(cards)


def test_site_and_robots_with_structured_goals_as_json(tmp_path):
    site, robots = files(tmp_path)
    out = fleet("--site", site, "--robots", robots, "--goal", "obj_cup@user#1", "--json")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["outcome"] == "succeeded" and result["final"]["obj_cup"] == "position#2"
    assert {s["verdict"] for s in result["steps"]} == {"ok"}
    assert result["plan"][-1] == "endPlanning()" and result["planner"][0]["engine"] == "fast-downward-opt"


def test_record_with_grounding_prints_grounding_and_steps():
    out = fleet("--record", f"{QUIRKS}:1")
    assert out.returncode == 0, out.stderr
    assert "Grounding" in out.stdout and "obj_remote_control" in out.stdout
    assert "ro_arm.pick(obj_remote_control)  ok" in out.stdout
    assert "same outcome as the reference plan: True" in out.stdout


def test_impractical_goal_exits_zero_with_the_signal(tmp_path):
    site, robots = files(tmp_path)
    out = fleet("--site", site, "--robots", robots, "--goal", "obj_vase@position#1")
    assert out.returncode == 0, out.stderr
    assert "LoOError()" in out.stdout and "obj_vase" in out.stdout


def one_line_error(out, *needles):
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert out.stderr.strip().count("\n") == 0, out.stderr
    for needle in needles:
        assert needle in out.stderr, out.stderr


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    site, robots = files(tmp_path)
    one_line_error(fleet("--site", site, "--robots", robots, "--task", "  "), "task is empty")
    one_line_error(fleet("--site", str(tmp_path / "nope.yaml"), "--robots", robots, "--task", "x"),
                   "no such site file")
    bad = [{**ROBOTS[0], "workload": "heavy"}]
    _, bad_robots = files(tmp_path, bad, "bad.json")
    one_line_error(fleet("--site", site, "--robots", bad_robots, "--task", "x"), "ro_arm", "workload")
    one_line_error(fleet("--site", site, "--robots", robots, "--goal", "cup to table"), "--goal")
    one_line_error(fleet("--site", site, "--robots", robots, "--goal", "obj_cup@ws_attic"), "ws_attic")
    one_line_error(fleet("--site", site, "--robots", robots, "--task", "x", "--requester", "user#9"),
                   "user#9")
    one_line_error(fleet("--record", f"{QUIRKS}:99"), "no record 99")
    one_line_error(fleet("--task", "x"), "--record")


def test_example_site_and_an_agent_config_as_the_robots_file():
    agent_config = Path(__file__).parent.parent / "deploy" / "robots" / "ro_arm1.yaml"
    out = fleet("--site", "office", "--robots", str(agent_config), "--goal", "wipe:obj_coffee",
                "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["plan"] == ["ro_arm1.wipe(obj_coffee)", "endPlanning()"]
