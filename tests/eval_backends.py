"""Backends for the evaluation tests (importable as eval_backends:NAME by `fleet eval --backend`).

Oracle replays the reference plan of the record whose task and site it is planning (it is given
the data file, as a test fixture; the runner never shows a backend the reference). Wrong always
proposes an unregistered robot; Flaky is wrong once per mission, then right. None of these
stands in for a real planner: they exercise the runner with known answers.
"""

from __future__ import annotations

import os

from fleet_lab.multiplan import load
from fleet_planner.loop import Proposal


def _key(task, site, robots):
    return task, site.model_dump_json(), tuple(sorted(r.name for r in robots))


class Oracle:
    name = "oracle"

    def __init__(self, data: str, crash_at: int | None = None) -> None:
        self.plans = {}
        for r in load(data).records:
            plan = list(r.plan)
            if not plan or plan[-1] not in ("LoAError()", "LoSError()", "LoLError()", "LoOError()"):
                plan.append("endPlanning()")
            self.plans[_key(r.task, r.site, r.robots)] = plan
        env_crash = os.environ.get("FLEET_TEST_CRASH_AT")
        self.crash_at = crash_at if crash_at is not None else (int(env_crash) if env_crash else None)
        self.missions = 0
        self.calls = 0

    def start(self, mission, env):
        self.missions += 1
        if self.crash_at is not None and self.missions >= self.crash_at:
            raise RuntimeError("the oracle's server went away")
        self.plan = self.plans[_key(mission.task, env.site, env.robots)]

    def propose(self, ctx):
        self.calls += 1
        step = len(ctx.memory)
        return Proposal(self.plan[step] if step < len(self.plan) else "endPlanning()")


class Flaky(Oracle):
    name = "flaky"

    def propose(self, ctx):
        if not ctx.rejected and not ctx.memory:
            return Proposal("ro_ghost.moveto(none, position#1)")
        return super().propose(ctx)


class Wrong:
    name = "wrong"

    def start(self, mission, env):
        pass

    def propose(self, ctx):
        return Proposal("ro_ghost.pick(obj_nothing)")
