"""`fleet sim --site SITE`: the world process that owns one site's physics (sim_world);
`fleet sim record`: demonstrations from the scripted controllers as a LeRobotDataset."""

from __future__ import annotations

import contextlib
import logging
import os
from pathlib import Path

import typer

sim_app = typer.Typer(name="sim", invoke_without_command=True,
                      help="The MuJoCo world process; `fleet sim record` records demonstrations.")


def register(app: typer.Typer) -> None:
    app.add_typer(sim_app, name="sim")


@sim_app.callback()
def sim(
    ctx: typer.Context,
    site: str = typer.Option(None, "--site", help="site file (YAML/JSON) or example site name"),
    rtf: float = typer.Option(1.0, "--rtf", min=0.0, max=1000.0,
                              help="real-time factor to step at; 0 = as fast as possible"),
    fast: bool = typer.Option(False, "--fast", help="same as --rtf 0 (tests, benchmarks, demo)"),
    seed: int = typer.Option(0, "--seed", help="seed of the objects' start jitter"),
    record: Path = typer.Option(None, "--record", help="folder for PNG frames and mission.gif"),
    fps: float = typer.Option(5.0, "--fps", min=0.1, max=60.0,
                              help="frames kept per simulated second when recording"),
    frame: Path = typer.Option(None, "--frame", help="render the site to this PNG and exit"),
    cmd_timeout_s: float = typer.Option(10.0, "--cmd-timeout-s", min=0.05, max=600.0,
                                        help="wall seconds a controller may take per tick"),
    connect: list[str] = typer.Option(None, "--connect", "-e", help="zenoh endpoint (repeatable)"),
    namespace: str = typer.Option(None, "--namespace", "-n", help="fleet namespace "
                                  "(env FLEET_NAMESPACE, default fleet/default)"),
    zenoh_config: Path = typer.Option(None, "--zenoh-config", help="zenoh JSON5 config file"),
    mavlink: list[str] = typer.Option(
        None, "--mavlink", help="serve a simulated drone as a MAVLink vehicle (ArduCopter), e.g. "
        "ro_drone1=tcp:127.0.0.1:5760,udpout:127.0.0.1:14550,at=position#3 (repeatable)"),
) -> None:
    """Step a MuJoCo world of SITE and serve it on NS/sim/...; robots join while it runs."""
    if ctx.invoked_subcommand is not None:
        return
    if site is None:
        raise typer.BadParameter("give the site to simulate", param_hint="--site")
    from sim_world.render import ensure_gl_backend

    ensure_gl_backend()
    from protocol.keys import DEFAULT_NAMESPACE, validate_namespace
    from sim_world.server import ServerOptions
    from sim_world.world import World

    from ..output import console
    from ..sitefiles import load_site

    level = (os.environ.get("FLEET_LOG") or "INFO").upper()
    logging.basicConfig(level=getattr(logging, level, logging.INFO),
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    world = World(load_site(site), seed=seed)
    if frame is not None:
        from sim_world.render import Recorder

        rec = Recorder(world, 960, 600)
        console.print(f"wrote {rec.write_png(frame)}")
        rec.close()
        return
    ns = validate_namespace(namespace or os.environ.get("FLEET_NAMESPACE") or DEFAULT_NAMESPACE)
    options = ServerOptions(namespace=ns, rtf=0.0 if fast else rtf, record=record, fps=fps,
                            cmd_timeout_s=cmd_timeout_s)
    _serve(world, options, connect, zenoh_config, mavlink or [])


def _serve(world, options, connect: list[str] | None, zenoh_config: Path | None,
           mavlink: list[str] = ()) -> None:
    from fleet_bus.zenoh_config import open_session, settings_from
    from sim_world.server import WorldServer

    from ..signals import StopSignal

    settings = settings_from({"connect": connect or None,
                              "config_file": str(zenoh_config) if zenoh_config else None})
    stop = StopSignal().install()
    vehicle_specs = _vehicle_specs(mavlink)
    with open_session(settings) as session, \
            WorldServer(session, world, options, stop.event) as server, \
            _vehicles(vehicle_specs, settings, options.namespace, world):
        stop.arm()
        server.run()


def _vehicle_specs(values):
    if not values:
        return []
    from sim_world.mavlink_vehicle import parse_vehicle_specs

    return parse_vehicle_specs(list(values))


@contextlib.contextmanager
def _vehicles(specs, settings, namespace: str, world):
    """MAVLink vehicles, each a world client over its own session (sim_world.mavlink_vehicle)."""
    if not specs:
        yield []
        return
    from fleet_bus.zenoh_config import build_config
    from protocol.keys import Keys
    from robot_agent.drivers.sim_control import DroneController
    from robot_agent.drivers.sim_link import Lockstep, SimLink
    from sim_world.mavlink_vehicle import start_vehicles

    # a peer world that only listens is reached on its listen endpoints
    vehicle_settings = settings.with_overrides(
        connect=settings.endpoints or settings.listen_endpoints, listen=())
    vehicles = start_vehicles(specs, lambda: SimLink(Keys(namespace), build_config(
        vehicle_settings, attempt_s=5.0)), Lockstep,
                              DroneController, world.site.position_names()[0])
    try:
        yield vehicles
    finally:
        for v in vehicles:
            v.close()


@sim_app.command("record")
def record(
    site: str = typer.Option(..., "--site", help="site file (YAML/JSON) or example site name"),
    skill: str = typer.Option(..., "--skill", help="pick, place, handoff or wipe"),
    episodes: int = typer.Option(..., "--episodes", min=1, max=100_000,
                                 help="successful demonstrations to keep"),
    out: Path = typer.Option(..., "--out", help="new folder for the LeRobotDataset"),
    seed: int = typer.Option(0, "--seed", help="first episode's seed (episode k uses seed+k)"),
    workspace: str = typer.Option(None, "--workspace", help="the arm's workspace (default: the "
                                  "first furniture workspace with a suitable object)"),
    cameras: bool = typer.Option(False, "--cameras", help="also record a camera's frames"),
    height: int = typer.Option(96, "--height", min=16, max=720, help="camera image height"),
    width: int = typer.Option(128, "--width", min=16, max=1280, help="camera image width"),
    noise: float = typer.Option(0.0, "--noise", min=0.0, max=0.2,
                                help="radians of joint noise injected into what the arm executes "
                                     "(the clean command is recorded): states a policy drifts to"),
) -> None:
    """Record scripted demonstrations with randomized object poses and masses and arm starts,
    in a world in this process, as a LeRobotDataset (lerobot's format) at the control rate."""
    from rich.progress import Progress

    from sim_world.render import ensure_gl_backend

    ensure_gl_backend()
    from sim_world.scene import CONTROL_DT

    from ..episodes import EpisodeFactory, record_dataset
    from ..output import console
    from ..sitefiles import load_site

    factory = EpisodeFactory(load_site(site), skill, workspace)
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task(f"recording {skill}", total=episodes)
        result = record_dataset(factory, out, episodes, seed, round(1 / CONTROL_DT),
                                ("front",) if cameras else (), (height, width),
                                advance=lambda: bar.advance(task), noise=noise)
    for s, why in result.failed:
        console.print(f"seed {s}: demonstration failed, skipped: {why}")
    console.print(f"{result.kept} episodes, {result.frames} frames at "
                  f"{round(1 / CONTROL_DT)} Hz in {result.seconds:.1f} s -> {out}")
    if result.kept < episodes:
        raise typer.Exit(1)
