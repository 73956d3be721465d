"""Tool-call round trip through the whole stack against a raw zenoh get, in the same run.

Stack: this process dispatches with the planner's ZenohExecutor (registry lookup, liveliness
watch, encode, get, decode, result mapping) -> `fleet router` process -> `fleet agent` process
(kinematic driver, zero-duration skill) -> reply. Baseline: a plain `session.get` of the same
encoded ToolCall on the same key from the same session, decoded with the same codec. The two are
interleaved in rounds so drift hits both. Target (issue 12): ratio of medians <= 1.2.

    .venv/bin/python bench/bench_roundtrip.py [--calls 2000]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from fleetproc import Fleet, robot  # noqa: E402
from rich.progress import track  # noqa: E402

from fleet_planner.dispatch import ZenohExecutor  # noqa: E402
from protocol.codec import decode, encode  # noqa: E402
from protocol.keys import Keys  # noqa: E402
from protocol.messages import SkillResult, ToolCall  # noqa: E402

SKILL = "wipe"  # no state change: every call is the same work for the agent


def raw_call(session, key: str, call: ToolCall) -> SkillResult:
    for rep in session.get(key, payload=encode(call), timeout=10):
        return decode(rep.ok.payload.to_bytes(), SkillResult)
    raise RuntimeError("no reply")


def percentile(xs: list[float], q: float) -> float:
    return sorted(xs)[min(len(xs) - 1, int(q * len(xs)))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--calls", type=int, default=2000, help="calls per path")
    ap.add_argument("--round", type=int, default=50, help="calls per path per round")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp, Fleet(Path(tmp)) as fleet:
        fleet.router()
        fleet.agents(robot("ro_arm1", "position#1", default_s=0.0,
                           skills=["pick(name)", "place(position#x)", f"{SKILL}(name)"]))
        registry = fleet.registry()
        assert registry.wait_for(lambda r: "ro_arm1" in r, 15), "agent did not join"
        session = fleet.sessions[-1]
        executor = ZenohExecutor(session, Keys(fleet.namespace), registry)
        key = Keys(fleet.namespace).robot_skill("ro_arm1", SKILL)
        never = threading.Event()
        stack, raw = [], []
        n = 0
        for _ in track(range(args.calls // args.round), description="round trips"):
            for path in ("stack", "raw"):
                for _ in range(args.round):
                    n += 1
                    call = ToolCall(call_id=f"c{n}", robot="ro_arm1", skill=SKILL, args=["obj_x"])
                    t0 = time.perf_counter()
                    if path == "stack":
                        ok = executor.execute(call, never).ok
                    else:
                        ok = raw_call(session, key, call).ok
                    (stack if path == "stack" else raw).append(time.perf_counter() - t0)
                    assert ok
    med_s, med_r = statistics.median(stack) * 1e3, statistics.median(raw) * 1e3
    ratio = med_s / med_r
    print(f"raw zenoh get : median {med_r:.3f} ms, p90 {percentile(raw, .9) * 1e3:.3f} ms "
          f"({len(raw)} calls)")
    print(f"whole stack   : median {med_s:.3f} ms, p90 {percentile(stack, .9) * 1e3:.3f} ms "
          f"({len(stack)} calls)")
    print(f"ratio stack/raw (medians): {ratio:.2f}x (target <= 1.2x)")


if __name__ == "__main__":
    main()
