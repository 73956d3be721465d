"""`fleet up` supervises (issue 14): it waits for each child's readiness on the bus and restarts
a child that dies, with backoff, saying so. A small fleet (router and one agent) keeps it fast."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import yaml
from faultkit import arm, report
from fleetproc import ROOT, child_env, free_port, wait_until


def test_fleet_up_restarts_a_dead_child_with_backoff_and_says_so(tmp_path):
    port = free_port()
    (tmp_path / "fleet.yaml").write_text(yaml.safe_dump({
        "namespace": f"test/sup{port}", "router": {"listen": [f"tcp/127.0.0.1:{port}"]},
        "agents": [{k: v for k, v in arm().items() if k != "state_period_s"}]}))
    log = tmp_path / "up.log"
    with log.open("wb") as out:
        up = subprocess.Popen([sys.executable, "-m", "fleet_cli", "up", str(tmp_path / "fleet.yaml"),
                               "--logs", str(tmp_path / "logs")], cwd=ROOT, env=child_env(),
                              stdout=out, stderr=subprocess.STDOUT)
    try:
        assert wait_until(lambda: "is up" in log.read_text() or up.poll() is not None, 60), \
            log.read_text()
        agent_pid = int([ln for ln in log.read_text().splitlines() if "ro_arm1" in ln
                         and " pid " in ln][0].split("pid")[1].split()[0])
        t0 = time.monotonic()
        subprocess.run(["kill", "-9", str(agent_pid)], check=True)
        assert wait_until(lambda: "restarting in 1 s" in log.read_text(), 10), log.read_text()
        detected = time.monotonic() - t0
        assert wait_until(lambda: "restarted ro_arm1" in log.read_text(), 60), log.read_text()
        recovered = time.monotonic() - t0
        up.send_signal(signal.SIGINT)
        assert up.wait(60) == 1, log.read_text()  # a child died meanwhile: said in the code
    finally:
        if up.poll() is None:
            up.kill()
    report("agent process killed under fleet up", detected, recovered, "agent restarted")
