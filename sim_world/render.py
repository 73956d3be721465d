"""Offscreen rendering of a world: PNG frames and an animated GIF of a mission.

Uses MuJoCo's offscreen context; MUJOCO_GL picks the backend (egl by default here, osmesa as the
fallback when EGL cannot start). The camera frames the site's layout from the front, above.
"""

from __future__ import annotations

import logging
import math
import os
from pathlib import Path

import numpy as np

from protocol.errors import FleetError

log = logging.getLogger(__name__)


class RenderError(FleetError, RuntimeError):
    """No offscreen GL context could be made (neither EGL nor OSMesa)."""


def ensure_gl_backend() -> str:
    """Pick MUJOCO_GL before mujoco is imported: keep the user's choice, else egl."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    if os.environ["MUJOCO_GL"] == "egl":
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    return os.environ["MUJOCO_GL"]


class Camera:
    """A free camera looking at the layout's middle from the front (-y), above."""

    def __init__(self, bounds: tuple[float, float, float, float]) -> None:
        x0, y0, x1, y1 = bounds
        self.lookat = np.array([(x0 + x1) / 2, (y0 + y1) / 2 + 0.2, 0.3])
        self.distance = max(2.5, 0.62 * max(x1 - x0, (y1 - y0) * 1.4))
        self.azimuth = 90.0 + 15.0
        self.elevation = -32.0

    def apply(self, cam) -> None:  # a mujoco.MjvCamera
        import mujoco

        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = self.lookat
        cam.distance = self.distance
        cam.azimuth = self.azimuth
        cam.elevation = self.elevation


class Recorder:
    """Renders frames of a world on demand and keeps them for the GIF; rebuilds after hot-add."""

    def __init__(self, world, width: int = 480, height: int = 300, keep_every: int = 1) -> None:
        ensure_gl_backend()
        self.world = world
        self.width, self.height = width, height
        self.camera = Camera(world.layout.bounds)
        self.frames: list[np.ndarray] = []
        self.keep_every = max(1, keep_every)
        self._renderer = None
        self._version = -1
        self._count = 0

    def _ensure(self):
        import mujoco

        if self._renderer is None or self._version != self.world.version:
            if self._renderer is not None:
                self._renderer.close()
            try:
                self._renderer = mujoco.Renderer(self.world.model, self.height, self.width)
            except Exception as exc:  # mujoco raises plain errors for a missing GL
                raise RenderError(f"cannot render offscreen with MUJOCO_GL="
                                  f"{os.environ.get('MUJOCO_GL')}: {exc}; try MUJOCO_GL=osmesa"
                                  ) from exc
            self._version = self.world.version
            self._cam = mujoco.MjvCamera()
            self.camera.apply(self._cam)
        return self._renderer

    def render(self) -> np.ndarray:
        renderer = self._ensure()
        try:
            renderer.update_scene(self.world.data, camera=self._cam)
            return renderer.render().copy()
        except Exception as exc:  # a GL context lost mid-run raises plain errors too
            raise RenderError(f"rendering failed with MUJOCO_GL={os.environ.get('MUJOCO_GL')}: "
                              f"{type(exc).__name__}: {exc}") from exc

    def capture(self) -> None:
        """Keep one frame of the mission."""
        self._count += 1
        if (self._count - 1) % self.keep_every == 0:
            self.frames.append(self.render())

    def write_png(self, path: str | Path, frame: np.ndarray | None = None) -> Path:
        import imageio.v3 as iio

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(path, self.render() if frame is None else frame)
        return path

    def write_gif(self, path: str | Path, fps: float = 10.0, max_frames: int = 600) -> Path | None:
        """The kept frames as an animated GIF (thinned to `max_frames`); None if none kept."""
        import imageio.v3 as iio

        if not self.frames:
            return None
        step = max(1, math.ceil(len(self.frames) / max_frames))
        frames = self.frames[::step]
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        # written aside, then renamed: a process stopped mid-encoding leaves no half GIF
        part = path.with_name(path.name + ".part")
        try:
            iio.imwrite(part, np.stack(frames), extension=".gif", duration=1000.0 * step / fps, loop=0)
            os.replace(part, path)
        finally:
            part.unlink(missing_ok=True)
        return path

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
