"""What a tick's contacts mean: who touches what, who holds what, what rests on what.

`ContactBook` knows which robot part, object or piece of scenery every geom belongs to; `read`
turns one tick's MuJoCo contacts into `Contacts` (only the pairs with a robot or a held object in
them are looked at each tick: cheap), and `support` answers what each object rests on (on
demand: object-state messages). `Measures` accumulates what object skills are judged on: the
tool's sliding over an object (rub) and an object's turning while gripped in place (twist).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

PARTS = ("finger_l", "finger_r", "tray")


@dataclass(slots=True)
class Contacts:
    touching: dict[str, dict[str, set[str]]] = field(
        default_factory=lambda: defaultdict(lambda: defaultdict(set)))
    press: dict[tuple[str, str], float] = field(default_factory=dict)  # newtons this tick
    tools: dict[tuple[str, str], int] = field(default_factory=dict)  # (robot, obj) -> tool body
    bumps: dict[str, set[str]] = field(default_factory=lambda: defaultdict(set))
    held: dict[str, set[str]] = field(default_factory=dict)


class ContactBook:
    def __init__(self, model: mujoco.MjModel, robots: set[str], obj_body: dict[str, int],
                 bases: set[str]) -> None:
        n = model.ngeom
        self.robot_of: list[str | None] = [None] * n
        self.part_of: list[str] = ["body"] * n
        self.obj_of: list[str | None] = [None] * n
        self.scenery_of: list[str | None] = [None] * n
        self.bases = bases
        by_body = {b: o for o, b in obj_body.items()}
        self.obj_body = obj_body
        for g in range(n):
            b = int(model.geom_bodyid[g])
            name = model.body(b).name
            if b in by_body:
                self.obj_of[g] = by_body[b]
            elif "/" in name and name.split("/", 1)[0] in robots:
                robot, local = name.split("/", 1)
                self.robot_of[g] = robot
                gname = model.geom(g).name.split("/", 1)[-1]
                self.part_of[g] = (local if local in PARTS else "tray" if gname == "tray" else
                                   "hand" if local == "hand" else "body")
            elif name.startswith("furniture/"):
                self.scenery_of[g] = name.split("/", 1)[1]
            elif b == 0:
                self.scenery_of[g] = "floor"
        self.is_robot = np.array([r is not None for r in self.robot_of], dtype=bool)
        # a robot on the floor means nothing here (feet, wheels): skipped before the Python loop
        self.is_floor = np.array([s == "floor" for s in self.scenery_of], dtype=bool)
        self.is_obj = np.array([o is not None for o in self.obj_of], dtype=bool)

    def read(self, model: mujoco.MjModel, data: mujoco.MjData,
             gripping: Callable[[str, str], bool]) -> Contacts:
        c = Contacts()
        if data.ncon == 0:
            return c
        geoms = data.contact.geom[:data.ncon]
        g1, g2 = geoms[:, 0], geoms[:, 1]
        robotish = np.nonzero((self.is_robot[g1] | self.is_robot[g2])
                              & ~(self.is_floor[g1] | self.is_floor[g2]))[0]
        force = np.zeros(6)
        for i in robotish:
            a, b = int(g1[i]), int(g2[i])
            for g, other in ((a, b), (b, a)):
                self._robot_pair(c, model, data, int(i), g, other, force)
        c.held = {r: {o for o in parts.get("finger_l", set()) & parts.get("finger_r", set())
                      if gripping(r, o)} for r, parts in c.touching.items()}
        if any(c.held.values()):
            self._held_tools(c, g1, g2)
        return c

    def _robot_pair(self, c: Contacts, model, data, i: int, g: int, other: int,
                    force: np.ndarray) -> None:
        robot = self.robot_of[g]
        if robot is None:
            return
        obj = self.obj_of[other]
        if obj is None:
            hit = self.robot_of[other] or self.scenery_of[other]
            if robot in self.bases and hit is not None and hit not in (robot, "floor"):
                c.bumps[robot].add(hit)  # a base touching furniture or a robot: its bumpers
            return
        part = self.part_of[g]
        c.touching[robot][part].add(obj)
        if part == "tray":
            return
        mujoco.mj_contactForce(model, data, i, force)
        key = (robot, obj)
        c.press[key] = max(c.press.get(key, 0.0), abs(float(force[0])))
        c.tools.setdefault(key, int(model.geom_bodyid[g]))

    def _held_tools(self, c: Contacts, g1: np.ndarray, g2: np.ndarray) -> None:
        """An object a robot holds is its tool: what that object touches, the robot works on."""
        pairs = np.nonzero(self.is_obj[g1] & self.is_obj[g2])[0]
        for i in pairs:
            for a, b in ((int(g1[i]), int(g2[i])), (int(g2[i]), int(g1[i]))):
                oa, ob = self.obj_of[a], self.obj_of[b]
                for robot, objs in c.held.items():
                    if oa in objs and ob not in objs:
                        c.tools[(robot, ob)] = self.obj_body[oa]

    def support(self, data: mujoco.MjData, only: set[str] | None = None) -> dict[str, str]:
        """What each object rests on: a workspace, 'floor', a robot (its tray), another object."""
        out: dict[str, str] = {}
        geoms = data.contact.geom[:data.ncon]
        for a, b in geoms:
            for g, other in ((int(a), int(b)), (int(b), int(a))):
                obj = self.obj_of[g]
                if obj is None or (only is not None and obj not in only):
                    continue
                if self.scenery_of[other] is not None:
                    out[obj] = self.scenery_of[other]
                elif self.robot_of[other] is not None and self.part_of[other] == "tray":
                    out.setdefault(obj, self.robot_of[other])
                elif self.obj_of[other] is not None and \
                        data.xpos[self.obj_body[self.obj_of[other]]][2] < \
                        data.xpos[self.obj_body[obj]][2]:
                    out.setdefault(obj, self.obj_of[other])
        return out


@dataclass(slots=True)
class Measures:
    per_pair: dict[tuple[str, str], list[float]] = field(
        default_factory=lambda: defaultdict(lambda: [0.0, 0.0]))  # (robot, obj) -> rub, twist
    rubbed: dict[str, float] = field(default_factory=lambda: defaultdict(float))
    twisted: dict[str, float] = field(default_factory=lambda: defaultdict(float))
    _yaw: dict[str, float] = field(default_factory=dict)

    def update(self, model, data, c: Contacts, book: ContactBook, dt: float) -> set[str]:
        """Accumulate this tick; returns the objects rubbed now (their look may change)."""
        v, w = np.zeros(6), np.zeros(6)
        rubbed = set()
        for (robot, obj), body in c.tools.items():
            if obj in c.held.get(robot, set()):
                continue
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, v, 0)
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY,
                                     book.obj_body[obj], w, 0)
            slide = math.hypot(v[3] - w[3], v[4] - w[4]) * dt
            self.per_pair[(robot, obj)][0] += slide
            self.rubbed[obj] += slide
            rubbed.add(obj)
        held = {o for objs in c.held.values() for o in objs}
        resting = book.support(data, held) if held else {}
        yaws = {o: yaw_of(data.xquat[book.obj_body[o]]) for o in held}
        for robot, objs in c.held.items():
            for obj in objs:
                if resting.get(obj) in (None, robot) or obj not in self._yaw:
                    continue  # carried through the air (or just gripped): no work on it
                turn = abs(wrap(yaws[obj] - self._yaw[obj]))
                self.per_pair[(robot, obj)][1] += turn
                self.twisted[obj] += turn
        self._yaw = yaws
        return rubbed


def yaw_of(q: np.ndarray) -> float:
    w, x, y, z = (float(v) for v in q)
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi
