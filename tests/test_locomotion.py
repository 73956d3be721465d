"""Legged and wheeled locomotion in real MuJoCo physics (worlds in this process): the dog walks
under its trot gait controller, a wheeled base drives to a stand point, a dog carries what an
arm put on its back, and a learned legged policy (TorchScript, the legged_gym observation
layout with a gait clock) walks through the same interface, trained here by imitation of the
gait controller."""

from __future__ import annotations

import importlib.util
import math
import random
import threading
import time
import warnings

import pytest

pytest.importorskip("mujoco")

import sim_world  # noqa: E402,F401  (the GL backend before MuJoCo loads)
from protocol.sim import Command, SpawnRequest  # noqa: E402
from protocol.site import Site  # noqa: E402
from robot_agent.drivers.sim_link import Lockstep, SkillAbort  # noqa: E402
from robot_agent.drivers.sim_skills import SimSkills  # noqa: E402
from robot_agent.policies.gait import PERIOD_S, TrotGait  # noqa: E402
from robot_agent.policies.locomotion import (  # noqa: E402
    CLOCK_OBS_SIZE,
    CLOCK_PERIOD_S,
    OBS_SIZE,
    LearnedLegs,
    projected_gravity,
)
from sim_world.local import LocalLink  # noqa: E402
from sim_world.world import World  # noqa: E402

SITE = Site.model_validate({
    "name": "loco",
    "workspaces": [
        {"name": "ws_ground", "positions": [f"position#{i}" for i in range(1, 7)]},
        {"name": "ws_table", "furniture": "table",
         "positions": [f"position#{i}" for i in range(10, 14)]},
    ],
    "objects": [{"name": "obj_box", "position": "position#10", "weight": 300}],
})


def _robot(world: World, name: str, kind: str, position: str, workload: int = 1000):
    link = LocalLink(world)
    reply = link.open(SpawnRequest(robot=name, kind=kind, workload=workload, position=position))
    skills = SimSkills(reply.description, reply.layout, None, position)
    skills.session = lambda: Lockstep(link, threading.Event(), time.monotonic() + 120,
                                      skills.desc)
    skills.probe = link.probe
    return skills


def _walk(world: World, robot: str, policy, command, seconds: float) -> tuple[float, float]:
    """Forward distance along the start heading and the worst tilt (degrees)."""
    obs = world.observe(robot)
    x0, y0 = obs.base[:2]
    w, _, _, z = obs.base[3:7]
    yaw = 2 * math.atan2(z, w)
    worst = 0.0
    for _ in range(round(seconds / world.control_dt)):
        world.apply(Command(robot=robot, tick=world.tick, legs=policy.act(command, obs)))
        world.step()
        obs = world.observe(robot)
        worst = max(worst, math.degrees(math.acos(min(1.0, -projected_gravity(obs)[2]))))
    dx, dy = obs.base[0] - x0, obs.base[1] - y0
    return dx * math.cos(yaw) + dy * math.sin(yaw), worst


def test_the_legged_dog_walks_a_metre_forward_without_falling():
    world = World(SITE, seed=1)
    dog = _robot(world, "ro_dog1", "dog", "position#1")
    legs = dog.desc.base.legs
    assert dog.desc.base.drive == "legs" and len(legs.joints) == 12
    ahead, tilt = _walk(world, "ro_dog1", TrotGait(legs, world.control_dt), (0.3, 0.0, 0.0), 5.0)
    assert ahead > 1.0, f"walked {ahead:.2f} m"
    assert tilt < 25, f"tilted {tilt:.0f} degrees"
    assert world.observe("ro_dog1").base[2] > 0.8 * legs.stand_height


@pytest.mark.parametrize("kind", ["car", "carwitharm", "forklift"])
def test_a_wheeled_base_drives_to_a_stand_point(kind):
    world = World(SITE, seed=2)
    base = _robot(world, f"ro_{kind}1", kind, "position#1", workload=5000)
    assert base.desc.base.drive == "wheels"
    out = base.moveto("none", "position#5")
    assert out.ok, out.message
    assert out.measured["error_m"] < 0.05
    assert base.position == "position#5"


def test_a_wheeled_base_drives_round_an_object_lying_in_its_way():
    site = SITE.model_copy(update={"objects": [
        *SITE.objects, SITE.objects[0].model_validate(
            {"name": "obj_brick", "position": "position#3", "weight": 2000})]})
    world = World(site, seed=2)
    car = _robot(world, "ro_car1", "car", "position#2", workload=5000)
    brick = world.observe("ro_car1").objects["obj_brick"][:2]
    out = car.moveto("none", "position#4")  # the straight line runs over the brick
    assert out.ok, out.message
    moved = world.observe("ro_car1").objects["obj_brick"][:2]
    assert math.dist(brick, moved) < 0.01  # not pushed aside: driven round


def test_a_dog_carries_a_load_an_arm_placed_on_its_back():
    world = World(SITE, seed=3)
    arm = _robot(world, "ro_arm1", "arm", "position#11", workload=2000)
    dog = _robot(world, "ro_dog1", "dog", "position#12", workload=1000)
    assert arm.pick("obj_box").ok
    placed = arm.place("position#12")
    assert placed.ok and "ro_dog1's tray" in placed.message, placed.message
    out = dog.moveto("obj_box", "position#4")
    assert out.ok, out.message
    box = next(o for o in world.object_states().objects if o.name == "obj_box")
    assert box.support == "ro_dog1"
    assert math.dist(box.xyz[:2], world.observe("ro_dog1").base[:2]) < 0.15


def test_an_overloaded_dog_reports_why():
    world = World(SITE, seed=4)
    arm = _robot(world, "ro_arm1", "arm", "position#11", workload=5000)
    dog = _robot(world, "ro_dog1", "dog", "position#12", workload=50)
    assert arm.pick("obj_box").ok
    arm.place("position#12")
    with pytest.raises(SkillAbort) as err:
        dog.moveto("obj_box", "position#4")
    assert err.value.code.value in ("too_heavy", "fell", "grasp_failed"), str(err.value)


@pytest.mark.slow
def test_a_learned_legged_policy_with_a_gait_clock_walks_through_the_torchscript_interface(
        tmp_path):
    pytest.importorskip("torch")
    from robot_agent.policies.gait_imitation import export, imitation_pairs, train_mlp

    world = World(SITE, seed=5)
    legs = _robot(world, "ro_dog1", "dog", "position#1").desc.base.legs

    def step(targets):
        world.apply(Command(robot="ro_dog1", tick=world.tick, legs=targets))
        world.step()
        return world.observe("ro_dog1")

    # imitation data: the gait controller walking, observed in the clocked layout
    xs, ys = imitation_pairs(step, world.observe("ro_dog1"), legs, world.control_dt, 400,
                             random.Random(0))
    assert len(xs[0]) == CLOCK_OBS_SIZE == OBS_SIZE + 2 and len(ys[0]) == 12
    net, loss = train_mlp(xs, ys, steps=600)
    learned = LearnedLegs(export(net, tmp_path / "dog.pt"), legs, world.control_dt)
    assert learned.clocked
    fresh = World(SITE, seed=6)
    _robot(fresh, "ro_dog1", "dog", "position#1")
    ahead, tilt = _walk(fresh, "ro_dog1", learned, (0.3, 0.0, 0.0), 2.5)
    print(f"imitation loss {loss:.5f}; learned policy: {ahead:.2f} m in 2.5 s, worst tilt "
          f"{tilt:.0f} degrees")
    assert ahead > 0.4 and tilt < 25, (ahead, tilt)  # it walks (the gait: ~0.7 m)
    if importlib.util.find_spec("onnxruntime") and importlib.util.find_spec("onnx"):
        onnx = LearnedLegs(export(net, tmp_path / "dog.onnx"), legs, world.control_dt)
        learned.reset()
        obs = fresh.observe("ro_dog1")
        for a, b in zip(learned.act((0.3, 0.0, 0.0), obs), onnx.act((0.3, 0.0, 0.0), obs),
                        strict=True):
            assert a == pytest.approx(b, abs=1e-4)  # the same policy from either file


def test_a_policy_file_with_the_wrong_input_size_is_refused(tmp_path):
    torch = pytest.importorskip("torch")
    from robot_agent.policies.lerobot_env import PolicyError

    path = tmp_path / "odd.pt"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.jit.trace(torch.nn.Linear(30, 12), torch.zeros(1, 30)).save(str(path))
    legs = _robot(World(SITE), "ro_dog1", "dog", "position#1").desc.base.legs
    with pytest.raises(PolicyError, match="takes 30 inputs"):
        LearnedLegs(path, legs)
    assert PERIOD_S == CLOCK_PERIOD_S  # the clock a learned policy keeps is the gait's


def test_fleet_train_legged_refuses_a_policy_file_it_cannot_write(tmp_path):
    import subprocess
    import sys

    from fleetproc import ROOT, child_env

    out = subprocess.run([sys.executable, "-m", "fleet_cli", "train", "legged", "--out",
                          str(tmp_path / "dog.txt")], cwd=ROOT, env={**child_env(), "COLUMNS": "400"},
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "name it .pt (TorchScript) or .onnx" in out.stderr
    assert not list(tmp_path.iterdir())  # nothing written
