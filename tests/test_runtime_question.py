"""A mission asks its question over the real runtime (router, planner, agent processes): the
planner is unsure which cup "bring me a cup" means, publishes a question event, and
`fleet answer MISSION 2` re-targets it. Lexical similarity only (no model load)."""

from __future__ import annotations

import yaml
from fleetproc import Fleet, robot
from test_runtime_mission import _next, fleet_cli, run_status

from fleet_bus.client import FleetClient
from protocol import messages as M
from protocol.keys import Keys

SITE = {"name": "cups", "workspaces": [
    {"name": "ws_ground", "positions": ["position#1", "position#2"]},
    {"name": "ws_shelf", "positions": ["position#3", "position#4"]}],
    "objects": [{"name": "obj_cup_1", "position": "position#3", "weight": 100},
                {"name": "obj_cup_2", "position": "position#4", "weight": 100}],
    "users": [{"name": "user#1", "position": "position#1"}]}


def test_an_unsure_mission_asks_and_the_answer_re_targets_it(tmp_path):
    with Fleet(tmp_path) as fleet:
        site = tmp_path / "site.yaml"
        site.write_text(yaml.safe_dump(SITE))
        procs = [fleet.router(wait=False),
                 planner := fleet.planner(site, "--backend", "symbolic,embedder=lexical", wait=False),
                 fleet.agents(robot("ro_carwitharm1", "position#2", kind="carwitharm",
                                    skills=["moveto(name, position#x)", "pick(name)",
                                            "place(position#x)"], durations={"moveto": 3.0}),
                              wait=False)]
        fleet.ready(*procs)
        fleet.joined(planner, "ro_carwitharm1")
        client = FleetClient(fleet.session(), Keys(fleet.namespace))
        with client.events() as feed:
            accepted = client.submit(M.MissionRequest(task="bring me a cup"))
            asked = _next(feed, accepted.mission_id, "question", 60).event
        assert len(asked.choices) >= 2 and asked.chosen == 1
        bad = client.answer(accepted.mission_id, 9)
        assert not bad.ok and "no choice 9" in bad.message
        out = fleet_cli(fleet, "answer", accepted.mission_id, "2", "--connect", fleet.endpoint,
                        "--namespace", fleet.namespace)
        assert out.returncode == 0 and "goals set to" in out.stdout, out.stdout + out.stderr
        status = run_status(client, accepted.mission_id, 90)
        assert status.state == M.MissionState.SUCCEEDED, status
        wanted = asked.choices[1].split("@")[0]
        assert any(wanted in step for step in status.executed), status.executed
