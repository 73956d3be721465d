"""`fleet sim --site SITE`: the world process that owns one site's physics (sim_world)."""

from __future__ import annotations

import logging
import os
from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    app.command("sim")(sim)


def sim(
    site: str = typer.Option(..., "--site", help="site file (YAML/JSON) or example site name"),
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
) -> None:
    """Step a MuJoCo world of SITE and serve it on NS/sim/...; robots join while it runs."""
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
    _serve(world, options, connect, zenoh_config)


def _serve(world, options, connect: list[str] | None, zenoh_config: Path | None) -> None:
    from fleet_bus.zenoh_config import open_session, settings_from
    from sim_world.server import WorldServer

    from ..signals import StopSignal

    settings = settings_from({"connect": connect or None,
                              "config_file": str(zenoh_config) if zenoh_config else None})
    stop = StopSignal().install()
    with open_session(settings) as session, \
            WorldServer(session, world, options, stop.event) as server:
        stop.arm()
        server.run()
