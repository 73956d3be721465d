"""Locomotion policies: a velocity command (vx, vy, yaw rate; body frame) to actuator targets at
the control rate. The gait controller (gait.py) walks the dog without training; `LearnedLegs`
runs a learned policy exported as TorchScript (`.pt`) or ONNX (`.onnx`, needs onnxruntime) with
the observation layout legged-robot training frameworks (legged_gym, Isaac Lab) export:

    base angular velocity (3, body frame) * 0.25, projected gravity (3), command (3) * (2, 2, 0.25),
    joint positions - default (12), joint velocities (12) * 0.05, last action (12)   = 45 floats

and joint targets = default + ACTION_SCALE * action. Optional extension (`CLOCK_OBS_SIZE` = 47):
a gait clock appended, sin and cos of 2 pi phase, the phase advancing by dt / period each tick
from the policy's reset (as policies trained for a periodic gait take it: without a clock, a
network imitating the trot sees no reason to lift a foot and stands). `LearnedLegs` reads which
layout a file takes from its input size. `DiffDrive` turns the command into wheel speeds.
`body_frame` reads what they all need from an observation. No torch at import.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path

from protocol.sim import LegSpec, Observation, WheelSpec

OBS_SIZE = 45
CLOCK_OBS_SIZE = OBS_SIZE + 2
CLOCK_PERIOD_S = 0.36  # the trot gait's period (gait.PERIOD_S): the clock its imitators learned
ACTION_SCALE = 0.25
ANG_VEL_SCALE = 0.25
DOF_VEL_SCALE = 0.05
COMMAND_SCALE = (2.0, 2.0, 0.25)


def _rotate_to_body(quat: Sequence[float], v: Sequence[float]) -> list[float]:
    """v (world frame) in the body frame of orientation quat (w, x, y, z): R^T v."""
    w, x, y, z = quat
    r = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return [sum(r[k][i] * v[k] for k in range(3)) for i in range(3)]


def projected_gravity(obs: Observation) -> list[float]:
    return _rotate_to_body(obs.base[3:7], (0.0, 0.0, -1.0))


def body_frame(obs: Observation) -> tuple[list[float], list[float], float, float]:
    """Linear velocity in the body frame, angular velocity (body frame), roll and pitch."""
    lin = _rotate_to_body(obs.base[3:7], obs.base_vel[:3])
    g = projected_gravity(obs)
    roll = math.atan2(-g[1], -g[2])
    pitch = math.atan2(g[0], math.hypot(g[1], g[2]))
    return lin, list(obs.base_vel[3:6]), roll, pitch


def world_to_body(obs: Observation, vx: float, vy: float) -> tuple[float, float]:
    w, x, y, z = obs.base[3:7]
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    c, s = math.cos(yaw), math.sin(yaw)
    return c * vx + s * vy, -s * vx + c * vy


def legged_observation(obs: Observation, command: Sequence[float], spec: LegSpec,
                       last_action: Sequence[float], phase: float | None = None) -> list[float]:
    """The 45-float observation of a learned legged policy (layout in the module docstring),
    47 with the gait clock when `phase` (0..1) is given."""
    _, ang, _, _ = body_frame(obs)
    out = [*(a * ANG_VEL_SCALE for a in ang), *projected_gravity(obs),
           *(c * k for c, k in zip(command, COMMAND_SCALE, strict=True)),
           *(q - d for q, d in zip(obs.legs_q, spec.stand, strict=True)),
           *(v * DOF_VEL_SCALE for v in obs.legs_qd), *last_action]
    if phase is not None:
        out += [math.sin(2 * math.pi * phase), math.cos(2 * math.pi * phase)]
    return out


class LearnedLegs:
    """A learned legged locomotion policy from a TorchScript or ONNX file."""

    kind = "learned"

    def __init__(self, path: str | Path, spec: LegSpec, dt: float = 0.02,
                 clock_period_s: float = CLOCK_PERIOD_S) -> None:
        from .lerobot_env import PolicyError

        self.path, self.spec = Path(path), spec
        self.dt, self.period = dt, clock_period_s
        if not self.path.is_file():
            raise PolicyError(f"{self.path}: no such locomotion policy file")
        if self.path.suffix == ".onnx":
            try:
                import onnxruntime
            except ImportError:
                raise PolicyError("an ONNX locomotion policy needs onnxruntime: pip install "
                                  "onnxruntime") from None
            self._session = onnxruntime.InferenceSession(str(self.path))
            self._input = self._session.get_inputs()[0].name
            size = self._session.get_inputs()[0].shape[-1]
            self._run = self._run_onnx
        else:
            import torch

            try:
                with warnings.catch_warnings():  # torch deprecates jit; exporters still use it
                    warnings.simplefilter("ignore", DeprecationWarning)
                    self._module = torch.jit.load(str(self.path), map_location="cpu").eval()
            except (RuntimeError, ValueError) as exc:
                raise PolicyError(f"{self.path}: not a TorchScript module: {exc}") from None
            size = _torch_input_size(self._module)
            self._run = self._run_torch
        if size not in (OBS_SIZE, CLOCK_OBS_SIZE):
            raise PolicyError(f"{self.path}: takes {size} inputs; a legged policy takes "
                              f"{OBS_SIZE} (legged_gym layout) or {CLOCK_OBS_SIZE} (with the gait "
                              f"clock)")
        self.clocked = size == CLOCK_OBS_SIZE
        self.reset()

    def reset(self) -> None:
        self.last_action = [0.0] * 12
        self.phase = 0.0

    def _run_torch(self, x: list[float]) -> list[float]:
        import torch

        with torch.inference_mode():
            return self._module(torch.tensor([x], dtype=torch.float32))[0].tolist()

    def _run_onnx(self, x: list[float]) -> list[float]:
        import numpy as np

        return self._session.run(None, {self._input: np.asarray([x], np.float32)})[0][0].tolist()

    def act(self, command: Sequence[float], obs: Observation) -> list[float]:
        phase = None
        if self.clocked:  # advanced before use, as the gait controller's own phase
            self.phase = phase = (self.phase + self.dt / self.period) % 1.0
        action = self._run(legged_observation(obs, command, self.spec, self.last_action, phase))
        if len(action) != 12 or not all(math.isfinite(a) for a in action):
            from .lerobot_env import PolicyError

            raise PolicyError(f"{self.path}: the policy gave {len(action)} actions, not 12 "
                              "finite ones")
        self.last_action = action
        return [d + ACTION_SCALE * a for d, a in zip(self.spec.stand, action, strict=True)]


def _torch_input_size(module) -> int | None:
    """The input width of a TorchScript MLP: its first matrix's second dimension."""
    for p in module.parameters():
        if p.dim() == 2:
            return int(p.shape[1])
    return None


class DiffDrive:
    """Differential drive: forward speed and yaw rate to wheel speeds (rad/s); a lateral
    command cannot be followed by wheels and is dropped (the route law steers instead)."""

    kind = "diff-drive"

    def __init__(self, spec: WheelSpec) -> None:
        self.spec = spec

    def reset(self) -> None:
        pass

    def act(self, command: Sequence[float], obs: Observation) -> list[float]:
        vx, _, wz = command
        r, half = self.spec.radius, self.spec.track / 2
        left, right = (vx - wz * half) / r, (vx + wz * half) / r
        top = self.spec.max_wheel_speed
        scale = max(1.0, abs(left) / top, abs(right) / top)
        out = [0.0] * len(self.spec.joints)
        for i in self.spec.left:
            out[i] = left / scale
        for i in self.spec.right:
            out[i] = right / scale
        return out
