"""Simulation benchmark: skill success rates over seeds, real-time factors, the demo's wall time.

1. Success rates: for each seed a fresh `fleet sim --fast --seed S` world process (router and
   sim drivers over loopback zenoh, as in production) runs the same calls: pick, place, a
   hand-off onto a dog's tray and delivery, a drone flight with cargo, wipe, unscrew, press; and
   the calls that must fail: an overweight pick (too_heavy), a pick on another workspace
   (unreachable), an overloaded drone (too_heavy). A row's rate counts the expected outcome.
2. Real-time factor of a 4-robot site (arm, dog, drone, car with arm) on one core: the physics
   alone, in this process pinned to one CPU, against the same site without robots (the ratio);
   then the whole lockstep loop, a world process pinned to one CPU with the four controllers
   running concurrently in this process over zenoh (ratio to the physics alone).
3. `--demo`: the wall time of `fleet demo`, against its two-minute budget.

    .venv/bin/python bench/bench_sim.py [--seeds 8] [--demo]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import yaml  # noqa: E402
from fleetproc import Fleet, child_env  # noqa: E402
from rich.progress import track  # noqa: E402
from sim_site import ARM, join_world  # noqa: E402
from sim_site import MOVE as SIM_MOVE  # noqa: E402
from sim_site import SKILL_SITE as SITE  # noqa: E402

import sim_world  # noqa: E402,F401  (picks the GL backend before MuJoCo loads)
from protocol.codec import decode  # noqa: E402
from protocol.keys import Keys  # noqa: E402
from protocol.messages import SkillErrorCode as E  # noqa: E402
from protocol.sim import Command, ObjectStates, SpawnRequest  # noqa: E402
from protocol.site import Site  # noqa: E402
from robot_agent.drivers.sim import SimDriver  # noqa: E402
from sim_world.world import World  # noqa: E402

MOVE = [SIM_MOVE]
ONE_CPU = {0}


def _run(d: SimDriver, skill: str, *args: str):
    t = time.monotonic()
    out = d.execute(skill, list(args), threading.Event(), 120.0)
    return out, time.monotonic() - t


def _objects(fleet: Fleet, ns: str) -> ObjectStates:
    reply = list(fleet.session().get(Keys(ns).sim("objects"), timeout=10))[0]
    return decode(reply.ok.payload.to_bytes(), ObjectStates)


def one_seed(fleet: Fleet, site_file: Path, seed: int, tally, walls) -> None:
    ns = f"{fleet.namespace}-s{seed}"
    proc = fleet.spawn(f"sim-{seed}", "sim", "--site", str(site_file), "--fast", "--seed",
                       str(seed), "-e", fleet.endpoint, "-n", ns)
    assert proc.wait_log("sim world ready", 30), proc.log()
    drivers = []

    def join(name, kind, pos, workload, skills):
        d = join_world(fleet, ns, name, kind, pos, workload, skills)
        drivers.append(d)
        return d

    def check(row: str, out, wall: float, expect: E | None = None) -> bool:
        good = out.ok if expect is None else (not out.ok and out.code is expect)
        tally[row].append(good)
        walls[row].append((wall, out.measured.get("sim_s", 0.0)))
        return out.ok

    try:
        arm = join("ro_arm1", "arm", "position#15", 2000, ARM)
        desk = join("ro_arm2", "arm", "position#23", 1000, ARM)
        dog = join("ro_dog1", "dog", "position#1", 1000, MOVE)
        drone = join("ro_drone1", "drone", "position#3", 300, MOVE)
        heavy = join("ro_drone2", "drone", "position#4", 300, MOVE)
        if check("pick (reachable)", *_run(arm, "pick", "obj_cube")):
            check("place (table)", *_run(arm, "place", "position#14"))
        check("pick overweight -> too_heavy", *_run(arm, "pick", "obj_heavy"), E.TOO_HEAVY)
        check("pick other workspace -> unreachable", *_run(arm, "pick", "obj_crate"),
              E.UNREACHABLE)
        moved = check("moveto (dog to the table)", *_run(dog, "moveto", "none", "position#15"))
        if moved and check("pick for hand-off", *_run(arm, "pick", "obj_box")) and \
                check("place onto the dog's tray", *_run(arm, "place", "position#15")):
            out, wall = _run(dog, "moveto", "obj_box", "position#6")
            box = next(o for o in _objects(fleet, ns).objects if o.name == "obj_box")
            if out.ok and box.support != "ro_dog1":
                out.ok, out.code = False, E.GRASP_FAILED
            check("hand-off delivered (object at destination)", out, wall)
        check("drone flight with cargo", *_run(drone, "moveto", "obj_letter", "position#31"))
        check("overloaded drone -> too_heavy", *_run(heavy, "moveto", "obj_brick", "position#5"),
              E.TOO_HEAVY)
        check("wipe", *_run(desk, "wipe", "obj_spill"))
        check("unscrew", *_run(desk, "unscrew", "obj_jar"))
        check("press", *_run(desk, "press", "obj_button"))
    finally:
        for d in drivers:
            d.close()
        proc.stop()


def success_rates(seeds: int) -> list[str]:
    tally: dict[str, list[bool]] = defaultdict(list)
    walls: dict[str, list[tuple[float, float]]] = defaultdict(list)
    with tempfile.TemporaryDirectory() as tmp, Fleet(Path(tmp)) as fleet:
        site_file = Path(tmp) / "bench.yaml"
        site_file.write_text(yaml.safe_dump(SITE))
        fleet.router()
        for seed in track(range(seeds), description="seeds"):
            one_seed(fleet, site_file, seed, tally, walls)
    lines = []
    print(f"\nsuccess over {seeds} seeds (expected outcome; mean wall s / simulated s per call)")
    for row, goods in tally.items():
        w = sum(x for x, _ in walls[row]) / len(walls[row])
        s = sum(y for _, y in walls[row]) / len(walls[row])
        line = f"{row}: {sum(goods)}/{len(goods)}"
        print(f"  {line:<56} wall {w:5.2f}  sim {s:5.2f}")
        lines.append(line)
    return lines


def four_robot_world(robots: bool) -> World:
    world = World(Site.model_validate(SITE), seed=0)
    if robots:
        for name, kind, pos in (("ro_arm1", "arm", "position#15"), ("ro_dog1", "dog", "position#1"),
                                ("ro_drone1", "drone", "position#3"),
                                ("ro_carwitharm1", "carwitharm", "position#2")):
            world.add_robot(SpawnRequest(robot=name, kind=kind, workload=1000, position=pos))
    return world


def physics_rtf(robots: bool, sim_s: float) -> tuple[float, float]:
    """Simulated over wall seconds stepping the world, robots moving (open loop), and simulated
    over CPU seconds of this process (what one core gives when others share it)."""
    world = four_robot_world(robots)
    hover = [world.robots["ro_drone1"].desc.drone.mass * 9.81 / 4] * 4 if robots else None
    if robots:
        from robot_agent.policies.gait import TrotGait

        gait = TrotGait(world.robots["ro_dog1"].desc.base.legs, world.control_dt)
    ticks = round(sim_s / world.control_dt)
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(ticks):
        if robots:
            wave = 0.3 if (k // 100) % 2 == 0 else -0.3
            legs = gait.act((0.25, 0.0, wave), world.observe("ro_dog1"))
            world.apply(Command(robot="ro_dog1", tick=k, legs=legs))
            world.apply(Command(robot="ro_carwitharm1", tick=k, wheels=[wave * 10, wave * 8]))
            world.apply(Command(robot="ro_drone1", tick=k, rotors=hover))
            world.apply(Command(robot="ro_arm1", tick=k,
                                arm=[wave, 1.6, -1.6, -1.57, 0.0, 0.02, 0.02]))
        world.step()
    sim = ticks * world.control_dt
    return sim / (time.perf_counter() - t0), sim / (time.process_time() - c0)


def moveto_rates(seeds: int, kinds=("dog", "car", "carwitharm", "forklift"),
                 locomotion: str | None = None) -> list[str]:
    """moveto between random positions (ground and table) in a world in this process: success,
    simulated time to goal, path tracking error (largest distance from the planned route),
    falls. `locomotion`: a learned legged policy file the dog walks with."""
    import random

    from robot_agent.drivers.sim_link import Lockstep, SkillAbort
    from robot_agent.drivers.sim_skills import SimSkills
    from sim_world.local import LocalLink

    site = Site.model_validate(SITE)
    goals = [p for ws in site.workspaces if ws.name in ("ws_ground", "ws_table")
             for p in ws.position_names]
    rows = []
    for kind in kinds:
        ok, times, errors, causes = 0, [], [], defaultdict(int)
        for seed in track(range(seeds), description=f"moveto {kind}"):
            rng = random.Random(seed)
            start, goal = rng.sample(goals, 2)
            world = World(site, seed=seed)
            link = LocalLink(world)
            reply = link.open(SpawnRequest(robot="ro_x", kind=kind, workload=1000, position=start))
            sk = SimSkills(reply.description, reply.layout, None, start, locomotion)
            sk.session = lambda sk=sk, link=link: Lockstep(link, threading.Event(),
                                                           time.monotonic() + 300, sk.desc)
            sk.probe = link.probe
            from protocol.sim import stand_point
            gx, gy, _ = stand_point(reply.description, reply.layout.position(goal))
            path = [tuple(reply.first.base[:2]), *sk.plan_route(reply.first, (gx, gy))]
            track_err = [0.0]
            real_send = link.send

            def send(cmd, real_send=real_send, link=link, path=path, track_err=track_err):
                real_send(cmd)
                p = link.world.observe("ro_x").base[:2]
                track_err[0] = max(track_err[0], _to_polyline(p, path))
            link.send = send
            try:
                out = sk.moveto("none", goal)
                ok += 1
                times.append(out.measured["sim_s"])
                errors.append(track_err[0])
            except SkillAbort as exc:
                causes[exc.code.value] += 1
        rate = ok / seeds
        label = f"{kind} (learned policy)" if locomotion else kind
        rows.append(f"{label} {100 * rate:.0f}% (time to goal {statistics.mean(times or [0]):.1f} "
                    f"s sim, path error mean {statistics.mean(errors or [0]):.2f} m / max "
                    f"{max(errors or [0]):.2f} m, falls {causes.get('fell', 0)}, other failures "
                    f"{dict((k, v) for k, v in causes.items() if k != 'fell')})")
    return rows


def _to_polyline(p, path) -> float:
    best = math.inf
    for a, b in zip(path, path[1:], strict=False):
        ax, ay = a
        dx, dy = b[0] - ax, b[1] - ay
        n = dx * dx + dy * dy or 1e-9
        t = max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / n))
        best = min(best, math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy))
    return best


def legged_policies(trials: int, ticks: int, steps: int, work: Path) -> str:
    """The learned legged policy (MLP imitating the trot gait on an open floor, clocked layout,
    ONNX) against the gait controller on the same trials on the bench site: distance walked in
    5 s, falls."""
    from fleet_cli.legged import dog_world, train_imitation, walk
    from robot_agent.policies.gait import TrotGait
    from robot_agent.policies.locomotion import LearnedLegs

    made = train_imitation(work / "dog.onnx", walks=4, ticks=ticks, steps=steps)
    site = Site.model_validate(SITE)
    commands = [(0.3, 0.0, 0.0), (0.2, 0.0, 0.3), (0.35, 0.0, -0.3), (0.15, 0.0, 0.0)]
    starts = ["position#1", "position#2", "position#4"]
    results = {"gait": [], "learned": []}
    for k in track(range(trials), description="legged policies"):
        cmd, start = commands[k % len(commands)], starts[k % len(starts)]
        for name in results:
            world, legs = dog_world(site, 100 + k, start)
            policy = TrotGait(legs, world.control_dt) if name == "gait" else \
                LearnedLegs(made.path, legs, world.control_dt)
            results[name].append(walk(world, legs, policy, cmd, 5.0))
    row = []
    for name, runs in results.items():
        dist = [d for d, _ in runs]
        row.append(f"{name} {statistics.mean(dist):.2f} m mean (min {min(dist):.2f}), falls "
                   f"{sum(f for _, f in runs)}/{len(runs)}")
    # a perfect follower's displacement: the chord of the commanded arc
    ideal = statistics.mean(_chord(*commands[k % len(commands)], 5.0) for k in range(trials))
    learned, gait = (statistics.mean(d for d, _ in results[n]) for n in ("learned", "gait"))
    moveto = moveto_rates(trials, ("dog",), str(made.path))[0]
    return (f"over {trials} walks of 5 s (4 commands, 3 starts; the commands' own arcs "
            f"{ideal:.2f} m): {'; '.join(row)}; distance ratio learned/gait "
            f"**{learned / gait:.2f}**; imitation {made.pairs} pairs, {steps} "
            f"steps, loss {made.loss:.5f}, {made.seconds:.0f} s to record and train (ONNX); "
            f"moveto over {trials} seeds: {moveto}")


def _chord(vx: float, _vy: float, wz: float, seconds: float) -> float:
    if abs(wz) < 1e-9:
        return vx * seconds
    return abs(2 * vx / wz * math.sin(wz * seconds / 2))


def lockstep_rtf(seconds: float) -> float:
    """The world process on one CPU, four controllers busy at once over zenoh."""
    with tempfile.TemporaryDirectory() as tmp, Fleet(Path(tmp)) as fleet:
        site_file = Path(tmp) / "bench.yaml"
        site_file.write_text(yaml.safe_dump(SITE))
        fleet.router()
        log = Path(tmp) / "sim.log"
        with log.open("wb") as fh:
            world = subprocess.Popen(
                [sys.executable, "-m", "fleet_cli", "sim", "--site", str(site_file), "--fast",
                 "-e", fleet.endpoint, "-n", fleet.namespace], cwd=ROOT, env=child_env(),
                stdout=fh, stderr=subprocess.STDOUT, preexec_fn=lambda: os.sched_setaffinity(
                    0, ONE_CPU))
        try:
            deadline = time.monotonic() + 30
            while "sim world ready" not in log.read_text() and time.monotonic() < deadline:
                time.sleep(0.1)
            return _four_busy(fleet, seconds)
        finally:
            world.terminate()
            world.wait(10)


def _four_busy(fleet: Fleet, seconds: float) -> float:
    plans = [
        ("ro_arm1", "arm", "position#15", ARM, [("pick", "obj_cube"), ("place", "position#14"),
                                                 ("pick", "obj_cube"), ("place", "position#13")]),
        ("ro_dog1", "dog", "position#1", MOVE, [("moveto", "none", "position#6"),
                                                 ("moveto", "none", "position#1")]),
        ("ro_drone1", "drone", "position#3", MOVE, [("moveto", "obj_letter", "position#8"),
                                                     ("moveto", "obj_letter", "position#3")]),
        ("ro_carwitharm1", "carwitharm", "position#2", MOVE + ARM[:2],
         [("moveto", "none", "position#7"), ("moveto", "none", "position#2")]),
    ]
    drivers = {}
    for name, kind, pos, skills, _ in plans:
        d = join_world(fleet, fleet.namespace, name, kind, pos, 1000, skills)
        drivers[name] = d
    stop = time.monotonic() + seconds

    def loop(name: str, steps) -> None:
        k = 0
        while time.monotonic() < stop:
            skill, *args = steps[k % len(steps)]
            drivers[name].execute(skill, args, threading.Event(), 120.0)
            k += 1

    t_sim0 = _objects(fleet, fleet.namespace).t
    t0 = time.monotonic()
    workers = [threading.Thread(target=loop, args=(p[0], p[4])) for p in plans]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    wall = time.monotonic() - t0
    sim = _objects(fleet, fleet.namespace).t - t_sim0
    for d in drivers.values():
        d.close()
    return sim / wall


def demo_wall() -> float:
    t0 = time.monotonic()
    subprocess.run([sys.executable, "-m", "fleet_cli", "demo"], cwd=ROOT, env=child_env(),
                   check=True)
    return time.monotonic() - t0


def rtf_figures(args) -> list[str]:
    figures = []
    os.sched_setaffinity(0, ONE_CPU)
    (empty, empty_cpu), (four, four_cpu) = (physics_rtf(False, args.sim_s),
                                            physics_rtf(True, args.sim_s))
    os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))
    load = os.getloadavg()[0]
    text = (f"real-time factor **{four:.1f}** wall, **{four_cpu:.1f}** per CPU second (site "
            f"without robots {empty:.1f} / {empty_cpu:.1f}; ratio {four / empty:.2f} / "
            f"{four_cpu / empty_cpu:.2f}; load avg {load:.1f})")
    print(f"\nphysics on one core: 4-robot site {text}")
    figures.append(f"`bench/bench_sim.py`: physics of a 4-robot site (legged dog walking, "
                   f"carwitharm on wheels, drone, arm) on one core: {text}")
    lock = lockstep_rtf(args.busy_s)
    print(f"lockstep over zenoh, world on one core, 4 controllers busy: RTF {lock:.1f} "
          f"(ratio to physics alone {lock / four:.3f})")
    figures.append(f"`bench/bench_sim.py`: lockstep loop (world process on one core, 4 sim "
                   f"drivers busy at once over zenoh): real-time factor **{lock:.1f}** "
                   f"(ratio to the physics alone {lock / four:.3f})")
    return figures


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--sim-s", type=float, default=30.0, help="simulated seconds per RTF run")
    ap.add_argument("--busy-s", type=float, default=12.0, help="wall seconds of lockstep load")
    ap.add_argument("--demo", action="store_true", help="also time `fleet demo`")
    ap.add_argument("--moveto", type=int, default=0, help="moveto seeds per ground kind")
    ap.add_argument("--legged", type=int, default=0,
                    help="walks comparing the learned legged policy with the gait controller")
    ap.add_argument("--legged-ticks", type=int, default=1500, help="imitation ticks per walk")
    ap.add_argument("--legged-steps", type=int, default=3000, help="imitation training steps")
    ap.add_argument("--no-rtf", action="store_true", help="skip the real-time factors")
    ap.add_argument("--no-append", action="store_true", help="do not append to RESULTS.md")
    args = ap.parse_args()
    figures = []
    if args.seeds > 0:
        rates = success_rates(args.seeds)
        figures.append(f"`bench/bench_sim.py --seeds {args.seeds}`: success over {args.seeds} "
                       f"seeds: " + "; ".join(rates))
    if args.moveto > 0:
        rows = moveto_rates(args.moveto)
        print("\nmoveto over", args.moveto, "seeds:", "; ".join(rows))
        figures.append(f"`bench/bench_sim.py --moveto {args.moveto}`: moveto success per kind "
                       f"(random start/goal, world in process): " + "; ".join(rows))
    if args.legged > 0:
        with tempfile.TemporaryDirectory() as tmp:
            row = legged_policies(args.legged, args.legged_ticks, args.legged_steps, Path(tmp))
        print("\nlearned legged policy vs gait controller:", row)
        figures.append(f"`bench/bench_sim.py --legged {args.legged}`: learned legged policy vs "
                       f"the trot gait controller {row}")
    if not args.no_rtf:
        figures += rtf_figures(args)
    if args.demo:
        wall = demo_wall()
        print(f"fleet demo: {wall:.1f} s wall (budget 120 s: ratio {wall / 120:.2f})")
        figures.append(f"`fleet demo`: wall time **{wall:.1f} s** (budget 120 s; ratio "
                       f"{wall / 120:.2f})")
    if not args.no_append:
        with (ROOT / "bench" / "RESULTS.md").open("a", encoding="utf-8") as fh:
            for fig in figures:
                fh.write(f"- {date.today().isoformat()} {fig}\n")


if __name__ == "__main__":
    main()
