"""Randomized manipulation episodes in a world in this process: the glue between sim_world (the
physics) and robot_agent (the scripted skills, the policy runner), which only the CLI may join.

`EpisodeFactory(site, skill).build(seed)` makes one episode: the site with object masses drawn
around their weights, the target object on a random position of the arm's workspace and jittered
in pose, a fresh world, the arm (and for a hand-off a dog at the goal) added, the arm moved to a
random start, and what the skill needs done first (a place starts holding the object). The same
seed gives the same episode, for the scripted controller and for a policy alike.

Skills: pick, place (onto the workspace), handoff (a place onto a dog's tray), wipe (a spill).
"""

from __future__ import annotations

import json
import random
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from protocol.errors import FleetError
from protocol.sim import SpawnRequest
from protocol.site import RobotKind, Site
from robot_agent.driver import SkillOutcome
from robot_agent.drivers.sim_link import Lockstep, SkillAbort
from robot_agent.drivers.sim_skills import SimSkills
from robot_agent.policies.features import Target
from robot_agent.policies.record import Camera, Tap
from sim_world.layout import furniture_kind
from sim_world.local import LocalLink, jitter_objects, randomized_site
from sim_world.robots import FINGER_OPEN
from sim_world.scene import is_liquid, object_shape
from sim_world.world import ARM_REST, World

SKILLS = ("pick", "place", "handoff", "wipe")
ARM = "ro_arm1"
DOG = "ro_dog1"
ARM_WORKLOAD_G = 2000
START_SPREAD = 0.25  # radians of random arm start around the rest pose, per joint
TASKS = {"pick": "pick up the {obj}", "place": "place the {obj} at {goal}",
         "handoff": "place the {obj} onto the dog's tray", "wipe": "wipe the {obj}"}


class EpisodeError(FleetError, ValueError):
    """A site or skill that cannot make episodes (no workspace with a graspable object...)."""


@dataclass(slots=True)
class Episode:
    seed: int
    world: World
    tap: Tap
    skills: SimSkills
    skill: str  # the driver skill that runs: pick, place or wipe
    arg: str
    target: Target
    task: str

    def call(self, skill: str | None = None, timeout_s: float = 120.0):
        """Run the scripted skill (the skills object's own method)."""
        s = self.skills
        s.cancel, s.deadline = threading.Event(), time.monotonic() + timeout_s
        return _scripted(s, skill or self.skill, self.arg)

    def run_policy(self, policy, timeout_s: float = 120.0):
        """Run the skill with a learned policy instead, on the same terms."""
        s = self.skills
        s.cancel, s.deadline = threading.Event(), time.monotonic() + timeout_s
        s.policies = {self.skill: policy}
        s.camera = self.tap.camera  # an image policy sees what the recording saw
        try:
            return s.run_policy(self.skill, self.arg)
        except SkillAbort as exc:
            return SkillOutcome.failure(exc.code, str(exc))
        finally:
            s.policies = {}


class EpisodeFactory:
    def __init__(self, site: Site, skill: str, workspace: str | None = None,
                 camera: type | None = None, noise: float = 0.0) -> None:
        if skill not in SKILLS:
            raise EpisodeError(f"skill {skill!r}: record one of {', '.join(SKILLS)}")
        self.site, self.skill = site, skill
        self.ws = self._workspace(workspace)
        self.camera_factory = camera  # called with the world: returns a Camera callback
        self.noise = noise  # radians of injected joint noise while recording (record.Tap)

    def _candidates(self, ws) -> list[str]:
        want_liquid = self.skill == "wipe"
        return [o.name for o in self.site.objects if o.position in ws.position_names
                and is_liquid(o.name) == want_liquid
                and (want_liquid or object_shape(o.name).half_width * 2 < 2 * FINGER_OPEN - 0.01)]

    def _workspace(self, name: str | None):
        options = [ws for ws in self.site.workspaces if furniture_kind(ws) != "floor"
                   and (name is None or ws.name == name)]
        for ws in options:
            if self._candidates(ws) and len(ws.positions) >= 2:
                return ws
        what = f"workspace {name}" if name else "no furniture workspace"
        raise EpisodeError(f"site {self.site.name}: {what} has an object to {self.skill} "
                           f"and a second position")

    def build(self, seed: int) -> Episode:
        rng = random.Random(seed)
        ws = self.ws
        obj = rng.choice(self._candidates(ws))
        free = [p for p in ws.position_names
                if p not in {o.position for o in self.site.objects if o.name != obj}]
        start = rng.choice(free)
        goal_pos = rng.choice([p for p in free if p != start] or [start])
        site = self.site.model_copy(update={"objects": [
            o.model_copy(update={"position": start}) if o.name == obj else o
            for o in self.site.objects]})
        world = World(randomized_site(site, rng, top_g=int(ARM_WORKLOAD_G * 0.6)), seed=seed)
        tap = Tap(LocalLink(world), noise=self.noise, seed=seed)
        reply = tap.open(SpawnRequest(robot=ARM, kind=RobotKind.ARM, workload=ARM_WORKLOAD_G,
                                      position=ws.position_names[0]))
        if self.skill == "handoff":
            LocalLink(world).open(SpawnRequest(robot=DOG, kind=RobotKind.DOG, workload=1000,
                                               position=goal_pos))
        jitter_objects(world, [obj], rng)
        tap.link.last = world.observe(ARM)
        skills = _skills(reply, tap)
        if self.camera_factory is not None:
            tap.camera = self.camera_factory(world)
        ep = Episode(seed, world, tap, skills, "place" if self.skill == "handoff" else self.skill,
                     obj, Target(obj, (0.0, 0.0, 0.0)), "")
        self._prepare(ep, rng, goal_pos)
        return ep

    def _prepare(self, ep: Episode, rng: random.Random, goal_pos: str) -> None:
        """Moves that come before the demonstration: pick first for a place, a random start."""
        s = ep.skills
        if ep.skill == "place":
            out = ep.call("pick")
            if not out.ok:
                raise EpisodeError(f"seed {ep.seed}: the pick before the place failed: "
                                   f"{out.message}")
            ep.arg = goal_pos
            ep.target = Target(s.holding, s.probe(goal_pos, s.holding).xyz)
        else:
            o = ep.world.observe(ARM).objects[ep.arg]
            ep.target = Target(ep.arg, (o[0], o[1], o[2] - o[4]))
        start = [q + rng.uniform(-START_SPREAD, START_SPREAD) for q in ARM_REST]
        grip = 0.0 if s.holding else 1.0
        s.cancel, s.deadline = threading.Event(), time.monotonic() + 60
        with s.session() as ls:
            s._joint_move(ls, start, grip)
        ep.task = TASKS[self.skill].format(obj=ep.target.obj, goal=goal_pos)


def _scripted(s: SimSkills, skill: str, arg: str):
    try:
        if skill == "pick":
            return s.pick(arg)
        if skill == "place":
            return s.place(arg)
        return s.object_skill(skill, arg)
    except SkillAbort as exc:
        return SkillOutcome.failure(exc.code, str(exc))


def _skills(reply, tap: Tap) -> SimSkills:
    skills = SimSkills(reply.description, reply.layout, None, reply.description.robot)
    skills.cancel, skills.deadline = threading.Event(), 0.0
    skills.session = lambda: Lockstep(tap, skills.cancel, skills.deadline, skills.desc)
    skills.probe = tap.probe
    return skills


def camera_for(width: int, height: int):
    """A factory of Camera callbacks rendering the world from the front (one 'front' image)."""
    from sim_world.render import Recorder

    def make(world: World) -> Camera:
        rec = Recorder(world, width, height)
        return lambda: {"front": rec.render()}

    return make


@dataclass(slots=True)
class RecordResult:
    kept: int
    failed: list[tuple[int, str]]
    frames: int
    seconds: float


def record_dataset(factory: EpisodeFactory, out, episodes: int, seed: int, fps: int,
                   cameras: tuple[str, ...] = (), size: tuple[int, int] = (96, 128),
                   advance=None, noise: float = 0.0) -> RecordResult:
    """Record `episodes` successful scripted demonstrations (seeds from `seed` on; a failed
    demonstration is skipped and its seed reported) into a new LeRobotDataset at `out`;
    `noise`: radians of joint noise injected into what the arm executes (not what is recorded)."""
    from robot_agent.policies.dataset import DemoWriter
    from robot_agent.policies.record import demonstrate, frame_dicts

    t0 = time.monotonic()
    if cameras:
        factory.camera_factory = camera_for(size[1], size[0])
    if not 0.0 <= noise <= 0.2:
        raise EpisodeError(f"noise {noise} rad: give 0 to 0.2")
    factory.noise = noise
    kept, frames, failed, s = 0, 0, [], seed
    with DemoWriter(out, fps, f"local/{Path(out).name}", cameras, *size) as writer:
        while kept < episodes and len(failed) <= episodes:
            try:
                ep = factory.build(s)
                outcome, got = demonstrate(ep.tap, ep.call)
            except EpisodeError as exc:
                outcome, got = None, []
                failed.append((s, str(exc)))
            if outcome is not None and not outcome.ok:
                failed.append((s, outcome.message))
            elif outcome is not None:
                writer.add_episode(frame_dicts(got, ep.skills.desc.arm, ep.target, ep.task))
                kept, frames = kept + 1, frames + len(got)
                if advance is not None:
                    advance()
            s += 1
    _write_recipe(factory, Path(out), range(seed, s), fps, noise)
    return RecordResult(kept, failed, frames, time.monotonic() - t0)


RECIPE = "fleet_recording.json"  # beside meta/: what made the episodes, for validation runs


def _write_recipe(factory: EpisodeFactory, out: Path, seeds: range, fps: int,
                  noise: float) -> None:
    info = {"site": factory.site.model_dump(mode="json"), "skill": factory.skill,
            "workspace": factory.ws.name, "seeds": [seeds.start, seeds.stop], "fps": fps,
            "noise": noise}
    (out / RECIPE).write_text(json.dumps(info, indent=1))


def factory_from_recording(dataset: Path, site: Site | None = None, skill: str | None = None,
                           workspace: str | None = None) -> tuple[EpisodeFactory, range]:
    """The episode factory a dataset was recorded with (what is given overrides it) and the
    seeds its demonstrations used (a validation must use others)."""
    path = Path(dataset) / RECIPE
    info: dict = {}
    if path.is_file():
        try:
            info = json.loads(path.read_text())
            if site is None:
                site = Site.model_validate(info["site"])
        except (ValueError, KeyError, TypeError) as exc:
            raise EpisodeError(f"{path}: not a recording recipe: {exc}") from None
    if site is None:
        raise EpisodeError(f"{dataset} has no {RECIPE} (recorded before it existed): give the "
                           f"site and skill to validate on")
    seeds = range(*info.get("seeds", [0, 0]))
    return EpisodeFactory(site, skill or info.get("skill", "pick"),
                          workspace or info.get("workspace")), seeds
