"""`fleet demo`: the paper's office service scenario, in simulation, end to end.

Coffee was spilled on the desk. The legged dog (a trot gait controller on twelve joints) waits at
the cabinet: the cabinet arm loads the tissues onto its back and it walks them to the desk. Then,
at once, the desk arm lifts the cup and hands it to the user while a wheeled car (differential
drive on its wheel joints) drives from the door to the cabinet, takes the stapler there, too
heavy for the dog's back, and brings it to the desk; last the desk arm wipes the coffee up with
a tissue. Every role runs as its own process, as on a real site: zenoh router, MuJoCo world
(`fleet sim`, recording), observer, planner (symbolic) and the four robot agents with sim
drivers. The operator's requests go in wave by wave (a wave's missions run concurrently); the
demo prints each plan as it runs and the timelines, writes the GIF, frames and Gantt charts
into the run folder, and stops everything.

`--act` first records scripted pick demonstrations on the office desk (a world in this
process), trains a small lerobot ACT policy on them, keeping the checkpoint that picks best
closed loop on desk seeds 500-509 (neither recorded nor the demo's), and gives it to the desk arm
(`policies: {pick: DIR}`): its picks then run the learned policy closed loop, and a pick the
policy misses fails its mission (the demo then says it did not succeed).
"""

from __future__ import annotations

import time
import uuid
from pathlib import Path

import typer

# Waves of (task, goals): a wave's missions are submitted together and run at once.
MISSIONS = (
    (("Bring the tissues from the cabinet to the desk.", ["obj_tissue@ws_desk"]),),
    (("Lift the cup and hand it to me.", ["obj_cup@user#1"]),
     ("Bring the stapler from the cabinet to the desk.", ["obj_stapler@ws_desk"])),
    (("Wipe up the spilled coffee with the tissue.", ["wipe:obj_coffee"]),),
)
# The dog's workload (250 g) takes the tissues (60 g), not the stapler (300 g): the car carries
# that. The dog waits at the cabinet, so the tissues go by the dog (one move fewer than the car).
ROBOTS = (
    {"name": "ro_dog1", "kind": "dog", "workload": 250, "position": "position#8",
     "skills": ["moveto(name, position#x)"]},
    {"name": "ro_car1", "kind": "car", "workload": 3000, "position": "position#2",
     "skills": ["moveto(name, position#x)"]},
    {"name": "ro_arm1", "kind": "arm", "workload": 1000, "position": "position#5",
     "skills": ["pick(name)", "place(position#x)", "wipe(name)"]},
    {"name": "ro_arm2", "kind": "arm", "workload": 1000, "position": "position#7",
     "skills": ["pick(name)", "place(position#x)"]},
)


def register(app: typer.Typer) -> None:
    app.command("demo")(demo)


def demo(
    out: Path = typer.Option(None, "--out", help="run folder (default runs/demo-<time>)"),
    seed: int = typer.Option(0, "--seed", help="seed of the world's start jitter"),
    fps: float = typer.Option(2.0, "--fps", min=0.2, max=30.0,
                              help="frames kept per simulated second for the GIF"),
    timeout_s: float = typer.Option(300.0, "--timeout-s", min=10, max=3600,
                                    help="give up on a mission after this long"),
    act: bool = typer.Option(False, "--act", help="the desk arm picks with an ACT policy "
                             "recorded and trained first (needs the [policy] extra)"),
    act_episodes: int = typer.Option(300, "--act-episodes", min=2, max=1000),
    act_steps: int = typer.Option(2000, "--act-steps", min=1, max=100_000),
) -> None:
    """Run the office scenario in simulation: plan, act, record, report, stop."""
    from ..output import console

    t0 = time.monotonic()
    run = out or Path("runs") / f"demo-{time.strftime('%Y%m%d-%H%M%S')}"
    run.mkdir(parents=True, exist_ok=True)
    console.print(f"[bold]fleet demo[/]: the office scenario, run folder {run}", highlight=False)
    policies = _train_pick(run.resolve(), act_episodes, act_steps) if act else {}
    outcomes = _run_fleet(run.resolve(), seed, fps, timeout_s, policies)
    _report(run.resolve(), outcomes)
    ok = all(state == "succeeded" for _, state, _ in outcomes)
    console.print(f"demo {'succeeded' if ok else 'did not succeed'} in "
                  f"{time.monotonic() - t0:.1f} s wall", highlight=False)
    raise typer.Exit(0 if ok else 1)


ACT_VALIDATION_SEEDS = range(500, 510)  # desk episodes the policy is chosen on
ACT_VALIDATIONS = 6  # closed-loop validations over the training run; the best one is kept


def _train_pick(run: Path, episodes: int, steps: int) -> dict[str, dict[str, str]]:
    """Record and train the desk arm's ACT pick policy; {robot: {skill: folder}}."""
    from sim_world.render import ensure_gl_backend

    ensure_gl_backend()
    from rich.progress import Progress

    from robot_agent.policies.act_train import ActTrainConfig, train_act
    from sim_world.scene import CONTROL_DT

    from ..episodes import EpisodeFactory, record_dataset
    from ..output import console
    from ..policy_eval import validator
    from ..sitefiles import load_site

    t0 = time.monotonic()
    factory = EpisodeFactory(load_site("office"), "pick", "ws_desk")
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("recording pick demonstrations", total=episodes)
        rec = record_dataset(factory, run / "act_demos", episodes, 1000, round(1 / CONTROL_DT),
                             advance=lambda: bar.advance(task))
    cfg = ActTrainConfig(dataset=run / "act_demos", out=run / "act_pick", steps=steps,
                         batch_size=32, dim_model=128, n_heads=4, dim_feedforward=512,
                         n_encoder_layers=2, device="auto",
                         validate_every=-(-steps // ACT_VALIDATIONS))
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("training ACT", total=steps)
        checks = bar.add_task("validating", total=len(ACT_VALIDATION_SEEDS), visible=False)

        def validate(folder: Path) -> float:  # seeds neither recorded nor the demo's own
            bar.reset(checks, visible=True)
            rate = check(folder)
            bar.update(checks, visible=False)
            return rate

        check = validator(factory, ACT_VALIDATION_SEEDS, range(1000, 1000 + 2 * episodes + 1),
                          lambda: bar.advance(checks))
        result = train_act(cfg, lambda step, _total, _loss: bar.update(task, completed=step),
                           validate)
    held_out = (f"; held-out L1 {result.eval_loss_before:.3f} -> {result.eval_loss_after:.3f}"
                if result.eval_loss_after is not None else "")
    curve = ", ".join(f"{s}: {100 * r:.0f}%" for s, r in result.validation)
    console.print(f"ACT validation success by step ({curve}): kept step {result.selected_step}",
                  highlight=False)
    console.print(f"ACT pick policy: {rec.kept} demonstrations ({rec.frames} frames) recorded in "
                  f"{rec.seconds:.0f} s, {result.steps} steps trained on {result.device} in "
                  f"{result.seconds:.0f} s{held_out}; {time.monotonic() - t0:.0f} s in all -> "
                  f"{cfg.out}", highlight=False)
    return {"ro_arm1": {"pick": str(cfg.out)}}


def _run_fleet(run: Path, seed: int, fps: float, timeout_s: float,
               policies: dict[str, dict[str, str]] | None = None) -> list[tuple[str, str, list]]:
    import socket

    import yaml

    from ..supervisor import FleetSpec, RouterSpec, Supervisor

    with socket.socket() as s:  # a free port: the demo never meets another fleet
        s.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{s.getsockname()[1]}"
    ns = f"fleet/demo-{uuid.uuid4().hex[:8]}"
    common = ["--namespace", ns, "--connect", endpoint]
    files = []
    for robot in ROBOTS:
        path = run / f"{robot['name']}.yaml"
        path.write_text(yaml.safe_dump({**robot, "namespace": ns, "state_period_s": 0.5,
                                        "driver": {"type": "sim", **_policies(robot, policies)}}))
        files.append(str(path))
    spec = FleetSpec(namespace=ns, router=RouterSpec(listen=[endpoint]), ready_timeout_s=120)
    sup = Supervisor(spec, run, run)
    try:
        sup.start("router", "router", ["router", "--listen", endpoint])
        sup.start("sim", "world", ["sim", "--site", "office", "--fast", "--seed", str(seed),
                                   "--record", str(run), "--fps", str(fps), *common])
        sup.start("observer", "observer", ["observer", "--db", str(run / "fleet.db"), *common])
        sup.start("planner", "planner", ["planner", "--site", "office", "--backend", "symbolic",
                                         *common])
        sup.start("agent", "agents", ["agent", *sum((["--config", f] for f in files), []),
                                      *common])
        return _missions(endpoint, ns, timeout_s)
    finally:
        sup.stop_all()  # reverse order: agents, planner, observer, then the world writes its GIF


def _policies(robot: dict, policies: dict | None) -> dict:
    chosen = (policies or {}).get(robot["name"])
    return {"policies": chosen} if chosen else {}


def _missions(endpoint: str, ns: str, timeout_s: float) -> list[tuple[str, str, list]]:
    from fleet_bus.client import FleetClient
    from fleet_bus.registry import FleetRegistry
    from fleet_bus.zenoh_config import open_session, settings_from
    from protocol.keys import Keys

    from ..output import console

    keys = Keys(ns)
    settings = settings_from({"connect": [endpoint], "connect_timeout_s": 10.0}, env={})
    outcomes = []
    with open_session(settings) as session:
        registry = FleetRegistry(session, keys).start()
        try:
            names = {r["name"] for r in ROBOTS}
            if not registry.wait_for(lambda r: names <= set(r), 30):
                raise RuntimeError(f"the robots did not join: {sorted(registry.robots())}")
            client = FleetClient(session, keys, timeout_s=10.0)
            for wave in MISSIONS:
                console.rule(" | ".join(task for task, _ in wave))
                outcomes += _wave(client, wave, timeout_s)
        finally:
            registry.close()
    return outcomes


def _wave(client, wave, timeout_s: float) -> list[tuple[str, str, list]]:
    """Submit a wave's missions together and follow their events until all have ended."""
    from protocol import messages as M

    from ..output import console

    with client.events() as feed:
        ids = []
        for task, goals in wave:
            request = M.MissionRequest(task=task, goals=[M.GoalSpec.parse(g) for g in goals],
                                       requester="user#1")
            ids.append(client.submit(request).mission_id)
            console.print(f"mission {ids[-1]}: {task}  goals {', '.join(goals)}",
                          highlight=False)
        running = set(ids)
        deadline = time.monotonic() + timeout_s
        while running and time.monotonic() < deadline:
            event = feed.get(0.5)
            if event is None or event.mission_id not in running:
                continue
            _show(event.event, event.mission_id if len(ids) > 1 else None)
            if isinstance(event.event, M.Ended):
                running.discard(event.mission_id)
    outcomes = []
    for mission_id in ids:
        status = client.status(mission_id)
        console.print(f"{mission_id} {status.state.value}; plan executed: "
                      f"{', '.join(status.executed) or '(none)'}", highlight=False)
        outcomes.append((mission_id, status.state.value, list(status.executed)))
    return outcomes


def _show(body, mission_id: str | None = None) -> None:
    from rich.markup import escape

    from fleet_observer.report import describe

    from ..output import console

    who = f"[{mission_id[:8]}] " if mission_id else ""
    console.print(f"  {escape(who + describe(body))}", highlight=False)


def _report(run: Path, outcomes: list[tuple[str, str, list]]) -> None:
    from ..operator import print_report
    from ..output import console

    for i, (mission_id, _state, _plan) in enumerate(outcomes, 1):
        console.rule(f"timeline {i}: {mission_id}")
        print_report(run / "fleet.db", mission_id, run / f"mission{i}-gantt.png")
    frames = sorted(run.glob("frame_*.png"))
    console.print(f"frames: {', '.join(str(f) for f in frames)}", highlight=False)
