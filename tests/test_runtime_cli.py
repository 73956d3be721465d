"""The runtime's CLI: `fleet up` starts and stops a whole fleet; operator commands; user errors."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest
import yaml
from fleetproc import ROOT, Fleet, child_env, free_port, robot, wait_until


def fleet_cli(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fleet_cli", *args], cwd=ROOT, env=child_env(),
                          capture_output=True, text=True, timeout=timeout)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_fleet_up_runs_a_fleet_and_ctrl_c_stops_it(tmp_path):
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    ns = f"test/up{port}"
    (tmp_path / "site.yaml").write_text(yaml.safe_dump({
        "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                       {"name": "ws_table", "positions": ["position#3"]}],
        "objects": [{"name": "obj_cup", "position": "position#3", "weight": 100}]}))
    dog = robot("ro_dog1", "position#1", skills=["moveto(name, position#x)"])  # inline
    arm = robot("ro_arm1", "position#3", skills=["pick(name)", "place(position#x)"])
    (tmp_path / "arm.yaml").write_text(yaml.safe_dump(arm))
    (tmp_path / "fleet.yaml").write_text(yaml.safe_dump({
        "namespace": ns, "router": {"listen": [endpoint]},
        "observer": {"db": "fleet.db"},
        "planner": {"site": "site.yaml", "warm_up": False},  # ready once it can plan: no MiniLM
        "agents": [dog, "arm.yaml"]}))
    logs = tmp_path / "logs"
    with (tmp_path / "up.log").open("wb") as out:
        up = subprocess.Popen([sys.executable, "-m", "fleet_cli", "up", str(tmp_path / "fleet.yaml"),
                               "--logs", str(logs)], cwd=ROOT, env=child_env(), stdout=out,
                              stderr=subprocess.STDOUT)
    try:
        assert wait_until(lambda: "is up" in (tmp_path / "up.log").read_text() or
                          up.poll() is not None, 60), (tmp_path / "up.log").read_text()
        assert up.poll() is None, (tmp_path / "up.log").read_text()
        common = ("--connect", endpoint, "--namespace", ns)
        table = fleet_cli("robots", *common)
        assert "ro_dog1" in table.stdout and "ro_arm1" in table.stdout, table.stdout + table.stderr
        done = fleet_cli("mission", "--goal", "obj_cup@position#2", "--wait", *common)
        assert done.returncode == 0, done.stdout + done.stderr
        pids = [int(line.split("pid")[1].split()[0]) for line in
                (tmp_path / "up.log").read_text().splitlines() if " pid " in line]
        assert len(pids) == 5  # router, observer, planner, two agents
        up.send_signal(signal.SIGINT)
        assert up.wait(60) == 0, (tmp_path / "up.log").read_text()
        assert not any(_pid_alive(p) for p in pids)
        text = (tmp_path / "up.log").read_text()
        assert text.count("down") == 5 and "exit 0" in text
        assert (tmp_path / "fleet.db").exists()  # relative to the fleet file
    finally:
        if up.poll() is None:
            up.kill()


def test_operator_errors_are_one_line_and_exit_2(tmp_path):
    port = free_port()
    nothing = fleet_cli("robots", "--connect", f"tcp/127.0.0.1:{port}", timeout=30)
    assert nothing.returncode == 2 and "ConnectError" in nothing.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"name": "ro_x", "workload": "heavy", "position": "position#1",
                                   "skills": ["pick(name)"]}))
    agent = fleet_cli("agent", "--config", str(bad), timeout=30)
    assert agent.returncode == 2 and "AgentConfigError" in agent.stderr and "workload" in agent.stderr
    up = fleet_cli("up", str(tmp_path / "missing.yaml"))
    assert up.returncode == 2 and "FleetFileError" in up.stderr


@pytest.fixture
def fleet(tmp_path):
    with Fleet(tmp_path) as f:
        yield f


def test_mission_without_a_planner_says_so(fleet):
    fleet.router()
    out = fleet_cli("mission", "do something", "--connect", fleet.endpoint, "--namespace",
                    fleet.namespace)
    assert out.returncode == 2 and "no planner answered" in out.stderr, out.stderr
