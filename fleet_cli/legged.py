"""The learned legged policy made and judged in a world in this process: record the trot gait
controller walking (robot_agent.policies.gait_imitation), fit and export the imitation, and walk
a policy for a fixed time to measure how far it goes and whether it falls. Used by
`fleet train legged` and bench/bench_sim.py; the simulator lives here, where the CLI may import
both sides."""

from __future__ import annotations

import math
import random
import time
from dataclasses import dataclass
from pathlib import Path

from protocol.sim import Command, LegSpec, Observation, SpawnRequest
from protocol.site import Site

# an open floor: nothing to walk into while the commands change
YARD = Site.model_validate({"name": "yard", "workspaces": [
    {"name": "ws_ground", "positions": ["position#1", "position#2", "position#3"]}]})
FELL_COS = 0.6  # the sim driver's fall test: tilted past ~53 degrees, or the trunk low
FELL_LOW = 0.55


@dataclass(slots=True)
class Imitation:
    path: Path
    pairs: int
    loss: float
    seconds: float


def dog_world(site: Site, seed: int, start: str):
    from sim_world.world import World

    world = World(site, seed=seed)
    desc = world.add_robot(SpawnRequest(robot="ro_dog1", kind="dog", workload=1000,
                                        position=start))
    return world, desc.base.legs


def dog_step(world, targets: list[float]) -> Observation:
    world.apply(Command(robot="ro_dog1", tick=world.tick, legs=targets))
    world.step()
    return world.observe("ro_dog1")


def train_imitation(out: Path, *, walks: int = 4, ticks: int = 1500, steps: int = 3000,
                    noise: float = 0.0, site: Site = YARD) -> Imitation:
    """Record `walks` walks of the gait controller, fit the MLP, export it to `out`."""
    from robot_agent.policies.gait_imitation import export, imitation_pairs, train_mlp

    t0 = time.monotonic()
    xs, ys = [], []
    start = site.workspaces[0].position_names[0]
    for seed in range(walks):  # commands change every 1.5 s
        world, legs = dog_world(site, seed, start)
        x, y = imitation_pairs(lambda t, w=world: dog_step(w, t), world.observe("ro_dog1"),
                               legs, world.control_dt, ticks, random.Random(seed), noise=noise)
        xs += x
        ys += y
    net, loss = train_mlp(xs, ys, steps=steps)
    return Imitation(export(net, out), len(xs), loss, time.monotonic() - t0)


def walk(world, legs: LegSpec, policy, command, seconds: float) -> tuple[float, bool]:
    """Distance walked (the base's displacement) in `seconds`, and whether it fell."""
    from robot_agent.policies.locomotion import projected_gravity

    obs = world.observe("ro_dog1")
    x0 = obs.base[:2]
    for _ in range(round(seconds / world.control_dt)):
        obs = dog_step(world, policy.act(command, obs))
        if -projected_gravity(obs)[2] < FELL_COS or obs.base[2] < FELL_LOW * legs.stand_height:
            return math.dist(obs.base[:2], x0), True
    return math.dist(obs.base[:2], x0), False
