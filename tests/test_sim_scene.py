"""Scenes from sites, in process: every example site builds, robots of every kind join a running
world without disturbing it, a seed reproduces a run, a frame renders offscreen."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sim_world  # noqa: F401  (first: it picks the GL backend before MuJoCo loads)
from fleet_cli.sitefiles import SiteFileError, example_sites, load_site
from protocol.sim import Command, SpawnRequest
from protocol.site import Site
from sim_world.layout import LayoutError, build_layout, furniture_kind
from sim_world.world import World, WorldError

KINDS = [("ro_arm", "arm", "position#3"), ("ro_dog", "dog", "position#1"),
         ("ro_car", "car", "position#2"), ("ro_human", "human", "position#5"),
         ("ro_forklift", "forklift", "position#6"), ("ro_carwitharm", "carwitharm", "position#4"),
         ("ro_drone", "drone", "position#7")]


def spawn(world: World, name: str, kind: str, position: str, workload: int = 1000):
    return world.add_robot(SpawnRequest(robot=name, kind=kind, workload=workload,
                                        position=position))


@pytest.mark.parametrize("name", sorted(example_sites()))
def test_every_example_site_builds_with_objects_at_their_positions(name):
    site = load_site(name)
    world = World(site, seed=1)
    layout = world.layout
    assert {p.name for p in layout.positions} == set(site.position_names())
    tops = {f.workspace: f.size[2] for f in layout.furniture}
    for obj in site.objects:
        pos = layout.position(obj.position)
        xyz = world.data.xpos[world.obj_body[obj.name]]
        assert math.dist(xyz[:2], pos.xyz[:2]) < 0.02, obj.name  # settled where the site says
        assert xyz[2] > pos.xyz[2] and xyz[2] < pos.xyz[2] + 0.2, obj.name
        assert world.model.body_mass[world.obj_body[obj.name]] == pytest.approx(
            max(obj.weight, 1) / 1000)
        if pos.surface == "top":
            assert pos.xyz[2] == pytest.approx(tops[pos.workspace])
            support = world.book.support(world.data).get(obj.name)
            assert support in (pos.workspace, *site_objects(site))


def site_objects(site: Site) -> list[str]:
    return [o.name for o in site.objects]


def test_furniture_kinds_come_from_hints_and_names():
    site = Site.model_validate({"workspaces": [
        {"name": "ws_ground", "positions": ["position#1"]},
        {"name": "ws_kitchen", "positions": ["position#2"]},
        {"name": "ws_x", "furniture": "bin", "positions": ["position#3"]}]})
    kinds = {ws.name: furniture_kind(ws) for ws in site.workspaces}
    assert kinds == {"ws_ground": "floor", "ws_kitchen": "counter", "ws_x": "bin"}


def test_coordinates_given_for_only_some_positions_are_refused():
    site = Site.model_validate({"workspaces": [{"name": "ws_table", "positions": [
        {"name": "position#1", "xyz": [0, 0, 0.7]}, "position#2"]}]})
    with pytest.raises(LayoutError, match="all of its positions"):
        build_layout(site)


def test_site_file_errors_name_the_file_and_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("workspaces: []\n")
    with pytest.raises(SiteFileError, match="bad.yaml: workspaces"):
        load_site(bad)
    with pytest.raises(SiteFileError, match="examples"):
        load_site("no_such_site")


def test_robots_of_every_kind_join_a_running_world_without_disturbing_it():
    world = World(load_site("warehouse"), seed=2)
    spawn(world, "ro_dog0", "dog", "position#2")  # position#2 holds obj_tape: loaded on its tray
    for _ in range(20):
        world.step()
    moving = world.obj_qadr["obj_tape"]
    before_q = world.data.qpos.copy()
    before_v = world.data.qvel.copy()
    t, tick = world.time, world.tick
    for name, kind, position in KINDS:
        desc = spawn(world, name, kind, position)
        assert desc.robot == name and desc.kind == kind
        obs = world.observe(name)
        assert len(obs.base) == 7
        assert world.time == t and world.tick == tick  # joining does not step the world
    assert np.array_equal(world.data.qpos[:len(before_q)], before_q)  # the world is untouched
    assert np.array_equal(world.data.qvel[:len(before_v)], before_v)
    assert world.book.support(world.data)["obj_tape"] == "ro_dog0"
    assert world.observe("ro_dog0").touching["tray"] == ["obj_tape"]
    assert world.data.qpos[moving + 2] > 0.3  # on the tray, not on the floor
    assert spawn(world, "ro_dog0", "dog", "position#9").robot == "ro_dog0"  # idempotent
    with pytest.raises(WorldError, match="position#99"):
        spawn(world, "ro_cat", "dog", "position#99")
    for _ in range(25):
        world.step()
    for name, kind, _ in KINDS:  # nothing flew apart: every robot is where it appeared
        if kind != "drone":
            assert world.observe(name).base[2] < 1.5


def _drive(world: World, robot: str, ticks: int) -> None:
    for _ in range(ticks):
        world.apply(Command(robot=robot, tick=world.tick, wheels=[4.0, 4.0]))
        world.step()


def test_a_seed_reproduces_a_run_and_another_seed_does_not():
    def final(seed: int) -> np.ndarray:
        world = World(load_site("office"), seed=seed)
        spawn(world, "ro_car", "car", "position#2")
        _drive(world, "ro_car", 60)
        return world.data.qpos.copy()

    a, b, c = final(5), final(5), final(6)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_commands_are_checked_against_the_robot():
    world = World(load_site("office"), seed=0)
    spawn(world, "ro_arm", "arm", "position#3")
    with pytest.raises(WorldError, match="no base"):
        world.apply(Command(robot="ro_arm", tick=0, base_vel=[1.0, 0.0, 0.0]))
    with pytest.raises(WorldError, match="no legs"):
        world.apply(Command(robot="ro_arm", tick=0, legs=[0.0] * 12))
    with pytest.raises(WorldError, match="arm takes 7"):
        world.apply(Command(robot="ro_arm", tick=0, arm=[0.0]))
    with pytest.raises(WorldError, match="not in this world"):
        world.apply(Command(robot="ro_ghost", tick=0))


def test_a_frame_renders_offscreen(tmp_path):
    from sim_world.render import Recorder, RenderError

    world = World(load_site("office"), seed=0)
    spawn(world, "ro_arm", "arm", "position#3")
    try:
        rec = Recorder(world, 160, 100)
        path = rec.write_png(tmp_path / "office.png")
    except RenderError as exc:  # no GL on this machine: say so rather than pass silently
        pytest.skip(str(exc))
    import imageio.v3 as iio

    img = iio.imread(path)
    assert img.shape == (100, 160, 3) and img.std() > 10  # a scene, not a blank frame
    spawn(world, "ro_dog", "dog", "position#1")  # hot-add: the renderer rebuilds
    assert rec.render().shape == (100, 160, 3)
    rec.capture()
    assert rec.write_gif(tmp_path / "m.gif") is not None
    rec.close()
