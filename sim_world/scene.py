"""The MJCF of a site: floor, furniture per workspace, position sites, objects as free bodies.

Object shapes are guessed from their names (cups are cylinders, spills are thin discs, the rest
boxes) and their mass is the site's weight. A seed jitters where each object starts by a few
millimetres and degrees, so runs over several seeds sample a little of the real world's spread.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from protocol.sim import Layout, LayoutFurniture
from protocol.site import Site

TIMESTEP = 0.004
CONTROL_DT = 0.02
JITTER_XY = 0.004
JITTER_YAW = math.radians(8)

SCENERY = 'contype="1" conaffinity="10" group="0"'
# margin = gap: contacts within 3 mm are reported (steady touch checks) but exert no force
OBJECT = 'contype="2" conaffinity="15" group="2" margin="0.003" gap="0.003"'
NO_COLLIDE = 'contype="0" conaffinity="0"'
LIQUID_WORDS = ("coffee", "spill", "stain", "water", "puddle", "juice", "milk", "tea", "dirt")


@dataclass(frozen=True, slots=True)
class Shape:
    kind: str  # box | cylinder
    size: tuple[float, ...]  # MJCF half-sizes (box: x y z; cylinder: radius, half-height)
    rgba: str

    @property
    def half_height(self) -> float:
        return self.size[2] if self.kind == "box" else self.size[1]

    @property
    def half_width(self) -> float:
        """Half the width across which fingers close."""
        return self.size[1] if self.kind == "box" else self.size[0]


_SHAPES: tuple[tuple[tuple[str, ...], Shape], ...] = (
    (LIQUID_WORDS, Shape("cylinder", (0.06, 0.003), "0.35 0.2 0.08 1")),
    (("cup", "mug", "glass", "can", "jar"), Shape("cylinder", (0.03, 0.045), "0.85 0.9 1 1")),
    (("bottle",), Shape("cylinder", (0.028, 0.08), "0.3 0.7 0.4 1")),
    (("tissue", "napkin", "towel", "cloth", "sheet", "paper"),
     Shape("box", (0.05, 0.03, 0.025), "0.97 0.97 0.97 1")),
    (("book", "laptop", "tablet", "folder"), Shape("box", (0.07, 0.035, 0.02), "0.2 0.3 0.7 1")),
    (("apple", "orange", "ball", "fruit", "egg"), Shape("cylinder", (0.03, 0.03),
                                                        "0.85 0.2 0.15 1")),
)
_PALETTE = ("0.8 0.3 0.3 1", "0.3 0.6 0.8 1", "0.9 0.7 0.2 1", "0.5 0.4 0.8 1",
            "0.3 0.7 0.5 1", "0.8 0.5 0.3 1")
_DEFAULT = Shape("box", (0.025, 0.025, 0.025), _PALETTE[0])


def object_shape(name: str) -> Shape:
    stem = name.removeprefix("obj_")
    for words, shape in _SHAPES:
        if any(w in stem for w in words):
            return shape
    colour = _PALETTE[sum(map(ord, stem)) % len(_PALETTE)]
    return Shape("box", _DEFAULT.size, colour)


def is_liquid(name: str) -> bool:
    return any(w in name for w in LIQUID_WORDS)


_WOOD = {"table": "0.6 0.45 0.3 1", "desk": "0.55 0.4 0.28 1", "counter": "0.85 0.85 0.82 1",
         "shelf": "0.5 0.38 0.25 1", "cabinet": "0.7 0.7 0.72 1", "bin": "0.2 0.45 0.3 1",
         "bench": "0.55 0.42 0.3 1", "pallet": "0.7 0.55 0.35 1"}


def _furniture(f: LayoutFurniture) -> str:
    w, d, h = f.size
    cx, cy = f.center
    rgba = _WOOD.get(f.kind, _WOOD["table"])
    name = quoteattr(f.workspace)
    if f.kind in ("table", "desk", "bench"):
        top = (f'<geom name={name} type="box" size="{w / 2} {d / 2} 0.02" pos="0 0 {h - 0.02}" '
               f'rgba="{rgba}" {SCENERY}/>')
        legs = "".join(
            f'<geom type="box" size="0.025 0.025 {(h - 0.04) / 2}" '
            f'pos="{sx * (w / 2 - 0.05)} {sy * (d / 2 - 0.05)} {(h - 0.04) / 2}" '
            f'rgba="{rgba}" {NO_COLLIDE}/>' for sx in (-1, 1) for sy in (-1, 1))
        body = top + legs
    else:
        body = (f'<geom name={name} type="box" size="{w / 2} {d / 2} {h / 2}" pos="0 0 {h / 2}" '
                f'rgba="{rgba}" {SCENERY}/>')
        if f.kind == "bin":
            body += "".join(
                f'<geom type="box" size="{sx} {sy} 0.03" pos="{px} {py} {h + 0.03}" '
                f'rgba="{rgba}" {SCENERY}/>'
                for sx, sy, px, py in ((w / 2, 0.01, 0, d / 2), (0.01, d / 2, w / 2, 0),
                                       (0.01, d / 2, -w / 2, 0)))
    return f'<body name={quoteattr("furniture/" + f.workspace)} pos="{cx} {cy} 0">{body}</body>'


def _object(name: str, xyz: tuple[float, float, float], yaw: float, mass_kg: float) -> str:
    shape = object_shape(name)
    size = " ".join(f"{s:.4f}" for s in shape.size)
    half_yaw = yaw / 2
    quat = f"{math.cos(half_yaw):.6f} 0 0 {math.sin(half_yaw):.6f}"
    x, y, z = xyz
    return (f'<body name={quoteattr(name)} pos="{x:.5f} {y:.5f} {z + shape.half_height:.5f}" '
            f'quat="{quat}"><freejoint/>'
            f'<geom name={quoteattr(name)} type="{shape.kind}" size="{size}" mass="{mass_kg:.5f}" '
            f'rgba="{shape.rgba}" friction="1 0.01 0.001" {OBJECT}/></body>')


def _user(name: str, x: float, y: float) -> str:
    skin = 'rgba="0.35 0.45 0.75 1" group="1"'
    return (f'<body name={quoteattr("user/" + name)} pos="{x} {y} 0">'
            f'<geom type="capsule" fromto="0 0 0.2 0 0 1.3" size="0.16" {skin} {NO_COLLIDE}/>'
            f'<geom type="sphere" size="0.11" pos="0 0 1.55" rgba="0.9 0.75 0.6 1" group="1" '
            f'{NO_COLLIDE}/></body>')


def scene_xml(site: Site, layout: Layout, seed: int = 0) -> str:
    rng = random.Random(seed)
    parts = [_furniture(f) for f in layout.furniture]
    for p in layout.positions:
        parts.append(f'<site name={quoteattr(p.name)} pos="{p.xyz[0]} {p.xyz[1]} {p.xyz[2]}" '
                     f'size="0.012" rgba="0.2 0.8 0.2 0.5" group="4"/>')
    stack: dict[str, float] = {}
    for obj in site.objects:
        pos = layout.position(obj.position)
        if pos is None:  # the site validator guarantees every position exists
            continue
        shape = object_shape(obj.name)
        base = stack.get(obj.position, pos.xyz[2])
        xyz = (pos.xyz[0] + rng.uniform(-JITTER_XY, JITTER_XY),
               pos.xyz[1] + rng.uniform(-JITTER_XY, JITTER_XY), base + 0.0005)
        stack[obj.position] = base + 2 * shape.half_height + 0.001
        parts.append(_object(obj.name, xyz, rng.uniform(-JITTER_YAW, JITTER_YAW),
                             max(obj.weight, 1) / 1000.0))
    for user in site.users:
        pos = layout.position(user.position)
        if pos is not None:
            behind = pos.xyz[1] + 0.8 if pos.surface == "top" else pos.xyz[1] + 0.5
            parts.append(_user(user.name, pos.xyz[0], behind))
    x0, y0, x1, y1 = layout.bounds
    floor = max(x1 - x0, y1 - y0) / 2 + 2
    return f"""<mujoco model={quoteattr(site.name)}>
<compiler angle="radian"/>
<option timestep="{TIMESTEP}" integrator="implicitfast" cone="elliptic" impratio="10"/>
<visual><global offwidth="1280" offheight="720"/><quality shadowsize="2048"/>
 <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/></visual>
<asset>
 <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.74 0.74 0.72"
          width="512" height="512"/>
 <material name="floor" texture="grid" texrepeat="8 8" reflectance="0"/>
 <texture name="sky" type="skybox" builtin="gradient" rgb1="0.9 0.93 0.97" rgb2="0.6 0.7 0.8"
          width="256" height="256"/>
</asset>
<worldbody>
 <light name="sun" pos="{(x0 + x1) / 2} {(y0 + y1) / 2} 6" dir="0 0.3 -1" castshadow="true"/>
 <geom name="floor" type="plane" size="{floor} {floor} 0.1" pos="{(x0 + x1) / 2} {(y0 + y1) / 2} 0"
       material="floor" {SCENERY}/>
 {chr(10).join(parts)}
</worldbody>
</mujoco>"""
