"""Hot-adding a robot: seconds from `fleet join` until a fresh registry sees the whole fleet.

Baseline, in the same run: a plain fleet (`fleet up`, loopback tcp), where joining only starts
the robot's agent. Then the secure fleet (`security:` section: mutual TLS and the generated
ACL), where joining also certifies the robot and restarts the router with the robot in its ACL.
Target: the secure fleet is whole again within 5 s. Prints both times and their ratio.

    .venv/bin/python bench/bench_hot_add.py [--program fleet|zenohd] [--joins 3]
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from fleetproc import Fleet, child_env, robot  # noqa: E402

from fleet_bus.secure import ROLES  # noqa: E402
from fleet_cli.tlscerts import make  # noqa: E402

SITE = {"workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]}],
        "objects": []}


def join_times(tmp: Path, secure: bool, program: str, joins: int) -> list[float]:
    tmp.mkdir(parents=True)
    with Fleet(tmp) as fleet:
        (tmp / "site.yaml").write_text(yaml.safe_dump(SITE))
        scheme = "tls" if secure else "tcp"
        spec = {"namespace": fleet.namespace,
                "router": {"listen": [f"{scheme}/127.0.0.1:{fleet.port}"], "program": program},
                "planner": {"site": str(tmp / "site.yaml"), "warm_up": False},
                "agents": [{**robot("ro_dog1", "position#1", kind="dog"),
                            "namespace": fleet.namespace}], "ready_timeout_s": 90}
        if secure:
            make(tmp / "certs", [*ROLES, "ro_dog1"])
            spec["security"] = {"certs": str(tmp / "certs")}
        (tmp / "fleet.yaml").write_text(yaml.safe_dump(spec))
        up = fleet.spawn("up", "up", str(tmp / "fleet.yaml"), "--logs", str(tmp / "logs"))
        assert up.wait_log("is up", 180), up.log()
        times = []
        for i in range(joins):
            path = tmp / f"ro_car{i}.yaml"
            path.write_text(yaml.safe_dump({**robot(f"ro_car{i}", "position#2", kind="car"),
                                            "namespace": fleet.namespace}))
            done = subprocess.run([sys.executable, "-m", "fleet_cli", "join", str(path), "--run",
                                   str(tmp / "logs")], cwd=ROOT, env=child_env(),
                                  capture_output=True, text=True, timeout=120)
            found = re.search(r"fleet whole again after ([\d.]+) s", done.stdout)
            assert done.returncode == 0 and found, done.stdout + done.stderr
            times.append(float(found.group(1)))
        return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--program", default="fleet", choices=("fleet", "zenohd"))
    ap.add_argument("--joins", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        plain = join_times(Path(tmp) / "plain", False, args.program, args.joins)
        secure = join_times(Path(tmp) / "secure", True, args.program, args.joins)
    p, s = sorted(plain)[len(plain) // 2], sorted(secure)[len(secure) // 2]
    print(f"router {args.program}: plain join {p:.2f} s (median of {plain}), secure join "
          f"{s:.2f} s (median of {secure}): ratio {s / p:.2f}; target secure < 5 s: "
          f"{'met' if s < 5 else 'NOT met'}")


if __name__ == "__main__":
    main()
