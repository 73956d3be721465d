"""Lay a site out on the floor: furniture per workspace, real coordinates for every position.

Pure geometry (no MuJoCo). Furniture stands in a row along x with its front at y = 0 facing -y;
a stationary arm stands at the front centre of its top, and the positions of that workspace lie
on an arc behind it, within its reach. Ground robots serve a furniture position from an approach
point in front of it; floor workspaces (ws_ground, ...) are grids of floor spots further out.
An aisle between the two is a lane that crosses no furniture.
"""

from __future__ import annotations

import math
import re

from protocol.errors import FleetError
from protocol.sim import Layout, LayoutFurniture, LayoutPosition
from protocol.site import Site, Workspace

# kind -> (top height, minimum depth) in metres
FURNITURE: dict[str, tuple[float, float]] = {
    "table": (0.72, 0.6), "desk": (0.74, 0.6), "counter": (0.9, 0.6), "shelf": (0.9, 0.45),
    "cabinet": (0.8, 0.5), "bin": (0.45, 0.5), "bench": (0.5, 0.5), "pallet": (0.15, 0.8),
}
FLOOR_WORDS = ("ground", "floor", "area", "zone", "room", "dock", "yard", "hall", "corridor",
               "lobby", "outdoor", "street", "road")
ALIASES = {"kitchen": "counter", "rack": "shelf", "drawer": "cabinet", "box": "bin",
           "workbench": "table", "station": "table", "office": "desk", "sink": "counter"}

MOUNT_INSET = 0.12  # arm base behind the front edge
ARC_RADII = (0.38, 0.52)  # the inner ring, then an outer ring for busy workspaces
RING_SIZE = 6
APPROACH_STANDOFF = 0.36  # a ground robot's centre in front of the front edge
APPROACH_SPREAD = 0.45  # lateral spread of approach points across the front
AISLE_GAP = 0.95  # aisle in front of the furniture fronts
FLOOR_SPACING = 1.0
FURNITURE_GAP = 0.8


class LayoutError(FleetError, ValueError):
    """A site that cannot be laid out (positions given coordinates only in part, say)."""


def furniture_kind(ws: Workspace) -> str:
    """'floor' or a FURNITURE kind, from the workspace's hint or its name."""
    hint = (ws.furniture or ws.name.removeprefix("ws_")).lower()
    stem = re.sub(r"[^a-z]", "", hint)
    if any(w in stem for w in FLOOR_WORDS):
        return "floor"
    for word in sorted([*FURNITURE, *ALIASES], key=len, reverse=True):
        if word in stem:
            return ALIASES.get(word, word)
    return "table"


def build_layout(site: Site) -> Layout:
    floors = [ws for ws in site.workspaces if furniture_kind(ws) == "floor"]
    others = [ws for ws in site.workspaces if furniture_kind(ws) != "floor"]
    furniture, positions = _lay_furniture(others)
    aisle_y = -AISLE_GAP
    positions += _lay_floors(floors, aisle_y - 0.8)
    return Layout(site=site.name, positions=positions, furniture=furniture, aisle_y=aisle_y,
                  bounds=_bounds(positions, furniture))


def _explicit(ws: Workspace) -> bool:
    given = [p.xyz is not None for p in ws.positions]
    if any(given) and not all(given):
        raise LayoutError(f"{ws.name}: give xyz for all of its positions or for none")
    return all(given)


def _arc(n: int) -> list[tuple[float, float]]:
    """(dx, dy) of n positions around a mount, behind it (dy > 0)."""
    out = []
    rings = [min(RING_SIZE, n - i) for i in range(0, n, RING_SIZE)]
    for r, count in enumerate(rings):
        radius = ARC_RADII[min(r, len(ARC_RADII) - 1)] + 0.14 * max(0, r - 1)
        for k in range(count):
            a = math.radians(90.0 if count == 1 else 20.0 + 140.0 * k / (count - 1))
            out.append((radius * math.cos(a), radius * math.sin(a)))
    return out


def _lay_furniture(wss: list[Workspace]) -> tuple[list[LayoutFurniture], list[LayoutPosition]]:
    furniture: list[LayoutFurniture] = []
    positions: list[LayoutPosition] = []
    widths = [_width(len(ws.positions)) for ws in wss]
    x = -(sum(widths) + FURNITURE_GAP * max(0, len(wss) - 1)) / 2
    for ws, width in zip(wss, widths, strict=True):
        kind = furniture_kind(ws)
        if _explicit(ws):
            f, ps = _around_given(ws, kind)
        else:
            f, ps = _auto(ws, kind, x + width / 2, width)
        furniture.append(f)
        positions += ps
        x += width + FURNITURE_GAP
    return furniture, positions


def _width(n: int) -> float:
    radius = ARC_RADII[0] if n <= RING_SIZE else ARC_RADII[1] + 0.14 * max(0, n // RING_SIZE - 1)
    return 2 * radius + 0.3


def _auto(ws: Workspace, kind: str, cx: float, width: float
          ) -> tuple[LayoutFurniture, list[LayoutPosition]]:
    height, min_depth = FURNITURE[kind]
    offsets = _arc(len(ws.positions))
    depth = max(min_depth, MOUNT_INSET + max(dy for _, dy in offsets) + 0.15)
    mount = (cx, MOUNT_INSET, height)
    f = LayoutFurniture(workspace=ws.name, kind=kind, center=(cx, depth / 2),
                        size=(width, depth, height), mount=mount)
    positions = []
    for p, (dx, dy) in zip(ws.positions, offsets, strict=True):
        spread = APPROACH_SPREAD * dx / max(abs(o[0]) for o in offsets) if abs(dx) > 1e-9 else 0
        positions.append(LayoutPosition(
            name=p.name, workspace=ws.name, xyz=(cx + dx, MOUNT_INSET + dy, height),
            surface="top", approach=(cx + spread, -APPROACH_STANDOFF), facing=math.pi / 2))
    return f, positions


def _around_given(ws: Workspace, kind: str) -> tuple[LayoutFurniture, list[LayoutPosition]]:
    xs = [p.xyz[0] for p in ws.positions]
    ys = [p.xyz[1] for p in ws.positions]
    height = sum(p.xyz[2] for p in ws.positions) / len(ws.positions)
    x0, x1, y0, y1 = min(xs) - 0.2, max(xs) + 0.2, min(ys) - 0.2, max(ys) + 0.2
    cx = (x0 + x1) / 2
    f = LayoutFurniture(workspace=ws.name, kind=kind, center=(cx, (y0 + y1) / 2),
                        size=(x1 - x0, y1 - y0, height), mount=(cx, y0 + MOUNT_INSET, height))
    positions = [LayoutPosition(name=p.name, workspace=ws.name, xyz=p.xyz, surface="top",
                                approach=(p.xyz[0], y0 - APPROACH_STANDOFF), facing=math.pi / 2)
                 for p in ws.positions]
    return f, positions


def _lay_floors(wss: list[Workspace], y_top: float) -> list[LayoutPosition]:
    auto = [p for ws in wss if not _explicit(ws) for p in ws.positions]
    ws_of = {p.name: ws.name for ws in wss for p in ws.positions}
    per_row = max(1, min(6, math.ceil(math.sqrt(len(auto) * 2)))) if auto else 1
    out = []
    for i, p in enumerate(auto):
        row, col = divmod(i, per_row)
        n_here = min(per_row, len(auto) - row * per_row)
        x = (col - (n_here - 1) / 2) * FLOOR_SPACING
        y = y_top - row * FLOOR_SPACING
        out.append(LayoutPosition(name=p.name, workspace=ws_of[p.name], xyz=(x, y, 0.0),
                                  surface="floor", approach=(x, y), facing=math.pi / 2))
    for ws in wss:
        if _explicit(ws):
            out += [LayoutPosition(name=p.name, workspace=ws.name, xyz=p.xyz, surface="floor",
                                   approach=(p.xyz[0], p.xyz[1]), facing=math.pi / 2)
                    for p in ws.positions]
    return out


def _bounds(positions: list[LayoutPosition], furniture: list[LayoutFurniture]
            ) -> tuple[float, float, float, float]:
    xs = [p.xyz[0] for p in positions] + [p.approach[0] for p in positions]
    ys = [p.xyz[1] for p in positions] + [p.approach[1] for p in positions]
    for f in furniture:
        xs += [f.center[0] - f.size[0] / 2, f.center[0] + f.size[0] / 2]
        ys += [f.center[1] - f.size[1] / 2, f.center[1] + f.size[1] / 2]
    return (min(xs) - 1.0, min(ys) - 1.0, max(xs) + 1.0, max(ys) + 1.0)
