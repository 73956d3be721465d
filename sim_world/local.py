"""A world in this process, driven without a bus: demonstration recording, benches, tests.

`LocalLink` speaks the sim driver's link protocol (what robot_agent.drivers.sim_link.SimLink
offers a `Lockstep`: `open`, `last`, `send`, `observe`, `latest`, `probe`, `close`), stepping a
`World` directly: a command with controls steps the physics one control tick, a release puts the
robot on the world's hold. Several links may share one world; the world steps when the one that
commands it does (the others hold their targets), so an episode is reproducible per seed.

`randomized_site` is the recorder's domain randomization: object masses drawn around the
site's weights; `jitter_objects` moves objects around their start (pose randomization).
"""

from __future__ import annotations

import math
import random

import mujoco

from protocol.sim import Command, Observation, ProbeReply, SpawnReply, SpawnRequest
from protocol.site import Site

from .world import World, WorldError


class LocalLink:
    """One robot's line to a World in this process (no zenoh)."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.robot = ""
        self.last: Observation | None = None
        self._next: Observation | None = None

    def open(self, req: SpawnRequest) -> SpawnReply:
        desc = self.world.add_robot(req)
        self.robot = req.robot
        self.last = self.world.observe(req.robot)
        return SpawnReply(description=desc, layout=self.world.layout, first=self.last)

    def close(self) -> None:
        self._next = None

    def send(self, cmd: Command) -> None:
        if not cmd.active:
            self.world.hold(self.robot)
            return
        if any(c is not None for c in (cmd.arm, cmd.base_vel, cmd.tray, cmd.rotors, cmd.legs,
                                       cmd.wheels)):
            self.world.apply(cmd)
            self.world.step()
        self._next = self.world.observe(self.robot)

    def observe(self, after_tick: int, timeout_s: float = 0.0) -> Observation:
        obs = self._next if self._next is not None else self.world.observe(self.robot)
        if obs.tick <= after_tick:  # a step without controls: the world steps all the same
            self.world.step()
            obs = self.world.observe(self.robot)
        self.last = obs
        return obs

    def latest(self) -> Observation | None:
        return self.last

    def probe(self, position: str, ignore: str | None = None) -> ProbeReply:
        return self.world.probe(position, ignore)


def randomized_site(site: Site, rng: random.Random, spread: float = 0.5,
                    top_g: int | None = None) -> Site:
    """The site with each object's mass drawn in [1 - spread, 1 + spread] times its weight
    (at most `top_g` grams: what the recording robot can lift)."""
    objects = []
    for o in site.objects:
        w = max(1, round(o.weight * rng.uniform(1 - spread, 1 + spread)))
        objects.append(o.model_copy(update={"weight": min(w, top_g) if top_g else w}))
    return site.model_copy(update={"objects": objects})


def jitter_objects(world: World, names: list[str], rng: random.Random, xy: float = 0.03,
                   yaw: float = 0.6) -> None:
    """Move objects up to `xy` metres and `yaw` radians from where they start, at rest."""
    d, m = world.data, world.model
    for name in names:
        if name not in world.obj_qadr:
            raise WorldError(f"there is no object {name} in this world")
        adr = world.obj_qadr[name]
        d.qpos[adr] += rng.uniform(-xy, xy)
        d.qpos[adr + 1] += rng.uniform(-xy, xy)
        w, _, _, z = d.qpos[adr + 3:adr + 7]
        a = 2 * math.atan2(z, w) + rng.uniform(-yaw, yaw)
        d.qpos[adr + 3:adr + 7] = [math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)]
        dof = m.jnt_dofadr[m.body_jntadr[world.obj_body[name]]]
        d.qvel[dof:dof + 6] = 0.0
    mujoco.mj_forward(m, d)
