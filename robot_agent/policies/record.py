"""Demonstrations from the scripted controllers: every arm command of a skill, with the
observation it answered, becomes one frame (see features.py for the layout).

`Tap` wraps any sim link (the zenoh `SimLink` or a world in this process): while recording, each
command with arm targets is kept with the observation it answers and, when a camera callback is
given, that tick's images. `demonstrate` runs one scripted skill through the tap and returns its
outcome and frames; a failed demonstration is returned too (the caller drops it).

With `noise` (radians) the arm executes the scripted joint targets plus a slowly varying random
offset while the frame keeps the clean target (DART-style noise injection): the demonstrations
then show states off the nominal path labelled with the command that leads back onto it, which a
policy needs to correct its own drift in closed loop.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from protocol.sim import Command, Observation

from ..driver import SkillOutcome
from .features import ACTION, ENV, IMAGE_PREFIX, STATE, Target, env_vector, state_vector

Camera = Callable[[], dict[str, np.ndarray]]


@dataclass(slots=True)
class Frame:
    obs: Observation
    action: list[float]
    images: dict[str, np.ndarray] = field(default_factory=dict)


class Tap:
    """A sim link that keeps what it forwards while `recording` is set."""

    HOLD_TICKS = 25  # the injected offset is redrawn this often and blended in between

    def __init__(self, link, camera: Camera | None = None, noise: float = 0.0,
                 seed: int = 0) -> None:
        self.link = link
        self.camera = camera
        self.recording = False
        self.frames: list[Frame] = []
        self.noise = noise
        self._rng = np.random.default_rng(seed)
        self._off = self._next = np.zeros(5)
        self._tick = 0

    def __getattr__(self, name: str):
        return getattr(self.link, name)

    def send(self, cmd: Command) -> None:
        last = self.link.last
        if self.recording and cmd.active and cmd.arm is not None and last is not None:
            images = self.camera() if self.camera is not None else {}
            self.frames.append(Frame(last, list(cmd.arm), images))
            if self.noise > 0:
                cmd = cmd.model_copy(update={"arm": self._perturbed(cmd.arm)})
        self.link.send(cmd)

    def _perturbed(self, arm: list[float]) -> list[float]:
        k = self._tick % self.HOLD_TICKS
        if k == 0:
            self._off, self._next = self._next, self._rng.normal(0.0, self.noise, 5)
        self._tick += 1
        off = self._off + (self._next - self._off) * (k / self.HOLD_TICKS)
        return [*(float(a + o) for a, o in zip(arm[:5], off, strict=True)), *arm[5:]]


def demonstrate(tap: Tap, run: Callable[[], SkillOutcome]) -> tuple[SkillOutcome, list[Frame]]:
    """Run one scripted skill with the tap recording; its frames in order."""
    tap.frames = []
    tap.recording = True
    try:
        outcome = run()
    except Exception as exc:  # a SkillAbort: the demonstration failed, the caller drops it
        code = getattr(exc, "code", None)
        if code is None:
            raise
        outcome = SkillOutcome.failure(code, str(exc))
    finally:
        tap.recording = False
    return outcome, tap.frames


def frame_dicts(frames: list[Frame], spec, target: Target, task: str, on_base: bool = False
                ) -> list[dict]:
    """The frames as LeRobotDataset `add_frame` dictionaries."""
    out = []
    for f in frames:
        row = {STATE: np.asarray(state_vector(f.obs), dtype=np.float32),
               ENV: np.asarray(env_vector(f.obs, spec, target, on_base), dtype=np.float32),
               ACTION: np.asarray(f.action, dtype=np.float32), "task": task}
        for cam, img in f.images.items():
            row[IMAGE_PREFIX + cam] = img
        out.append(row)
    return out
