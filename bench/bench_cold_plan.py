"""Cold `fleet plan --record` against `fleet validate` on the same record, in the same run; and
how soon a started planner service is ready to plan.

Each command runs as a fresh process (nothing warm), `--repeat` times; printed: median wall
times and ratios.
- `fleet validate` loads the record and checks its plan with the world model (no sentence model,
  no planner), so plan/validate is what grounding and planning add.
- The same `fleet plan` with the torch MiniLM embedder forced in (the fallback without ONNX
  Runtime) is the baseline of the ONNX path.
- `fleet planner` with its warm-up (MiniLM and the planning engines loaded before it declares
  `NS/planner/ready/...`) against `--no-warm-up`, from process start to the readiness token on
  the bus, over a real router on loopback.
The issue's targets: a cold `fleet plan --record` under 2 s, a planner ready within 3 s.

Processes get a bytecode cache in a temporary folder (PYTHONPYCACHEPREFIX, primed by one
unmeasured run), as an installed package has after its first run; `--no-bytecode` keeps the
caller's PYTHONDONTWRITEBYTECODE, so every process compiles every module it imports. The ONNX
model must already be converted (the first use converts it, ~15 s; that run is not timed).

    .venv/bin/python bench/bench_cold_plan.py [--record fleet_lab/data/human/dev.jsonl:2] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from fleetproc import Fleet, child_env  # noqa: E402

TORCH_EMBEDDER = ("import runpy, sys\n"
                  "import fleet_planner.symbolic.embeddings as e\n"
                  "e._default = e.MiniLMEmbedder()  # the fallback path, forced\n"
                  "sys.argv = ['fleet', *sys.argv[1:]]\n"
                  "runpy.run_module('fleet_cli', run_name='__main__')\n")


def with_bytecode(env: dict[str, str], folder: Path, *, off: bool) -> dict[str, str]:
    if off:
        return {**env, "PYTHONDONTWRITEBYTECODE": "1"}
    env = {k: v for k, v in env.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, "PYTHONPYCACHEPREFIX": str(folder)}


def timed(args: list[str], env: dict[str, str], *, prefix: tuple[str, ...] = ("-m", "fleet_cli")
          ) -> float:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *prefix, *args], cwd=ROOT, capture_output=True,
                          timeout=600, check=False, env=env)
    if done.returncode != 0:
        raise SystemExit(f"{args[0]} failed ({done.returncode}):\n{done.stderr.decode()[-2000:]}")
    return time.perf_counter() - t0


def median_of(repeat: int, run) -> float:
    run()  # primes the bytecode cache and the disk; not counted
    return statistics.median(run() for _ in range(repeat))


def planner_ready_s(tmp: Path, env: dict[str, str], *extra: str) -> float:
    with Fleet(tmp) as fleet:
        fleet.router()
        fleet._probe()  # the harness's session is up before the clock starts
        t0 = time.perf_counter()
        proc = fleet.spawn("planner", "planner", "--site", "office", "--connect", fleet.endpoint,
                           "--namespace", fleet.namespace, *extra, env=env,
                           ready_check=lambda: bool(fleet.ready_now("planner")))
        proc.ready(timeout=120)
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", default="fleet_lab/data/human/dev.jsonl:2")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-bytecode", action="store_true",
                    help="every process compiles what it imports (PYTHONDONTWRITEBYTECODE=1)")
    args = ap.parse_args()
    path, _, index = args.record.rpartition(":")
    line = (ROOT / path).read_text(encoding="utf-8").splitlines()[int(index) - 1]
    with tempfile.TemporaryDirectory() as tmp:
        env = with_bytecode(dict(os.environ), Path(tmp) / "pyc", off=args.no_bytecode)
        one = Path(tmp) / "one.jsonl"
        one.write_text(line + "\n", encoding="utf-8")
        plan_args = ["plan", "--record", args.record, "--json"]
        plan = median_of(args.repeat, lambda: timed(plan_args, env))
        torch = median_of(args.repeat, lambda: timed(plan_args, env,
                                                     prefix=("-c", TORCH_EMBEDDER)))
        validate = median_of(args.repeat, lambda: timed(["validate", str(one)], env))
        penv = with_bytecode(child_env(), Path(tmp) / "pyc", off=args.no_bytecode)
        warm = median_of(args.repeat, lambda: planner_ready_s(Path(tmp), penv))
        bare = median_of(args.repeat, lambda: planner_ready_s(Path(tmp), penv, "--no-warm-up"))
    mode = "no bytecode cache" if args.no_bytecode else "bytecode cached"
    print(f"[{mode}, median of {args.repeat}] cold fleet plan --record {args.record}: {plan:.2f} s; "
          f"fleet validate on the same record: {validate:.2f} s; ratio {plan / validate:.1f}x; "
          f"the same plan with the torch embedder: {torch:.2f} s ({torch / plan:.1f}x the ONNX one)")
    print(f"[{mode}, median of {args.repeat}] planner ready (token on the bus) after {warm:.2f} s "
          f"with warm-up; {bare:.2f} s with --no-warm-up; ratio {warm / bare:.1f}x")


if __name__ == "__main__":
    main()
