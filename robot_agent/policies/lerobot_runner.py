"""Run any lerobot policy saved in its saved-policy folder (config.json with the policy `type`,
model.safetensors, policy_preprocessor.json / policy_postprocessor.json), closed loop.

The type is read from the folder and the class found by lerobot's own factory, so ACT,
Diffusion, VQ-BeT... load the same way; `select_action` is called once per control tick and the
policy's own action queue does the chunking its config asks for (`n_action_steps`, or temporal
ensembling). `fleet_policy.json` beside them (written by `fleet train act`) gives the skill's step
budget and what the actions are (features.py): joint targets; `delta` ones (the runner adds the
joints of the tick); or chunks relative to a reference (`relative`, `object`, `goal`: the runner
asks for the whole chunk, adds the reference it was predicted from, and ensembles or queues those
targets itself, as ACT's select_action does with its own). Without it the call's timeout bounds
the run and the actions are joint targets (policies saved before the other frames existed).
"""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import numpy as np

from .features import (
    ABSOLUTE,
    ACTION,
    ACTION_FRAMES,
    ACTION_NAMES,
    DELTA,
    ENV,
    ENV_NAMES,
    IMAGE_PREFIX,
    RELATIVE_JOINTS,
    STATE,
    STATE_NAMES,
    reference,
)
from .lerobot_env import PolicyError, pick_device, require

SIDECAR = "fleet_policy.json"
_LOAD_LOCK = threading.Lock()  # lerobot's registries are not made for concurrent first loads


class LerobotPolicy:
    def __init__(self, path: str | Path, device: str = "cpu") -> None:
        require()
        from lerobot.configs.policies import PreTrainedConfig
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors

        self.path = Path(path)
        if not (self.path / "config.json").is_file():
            raise PolicyError(f"{self.path}: not a saved lerobot policy (no config.json)")
        self.device = pick_device(device)
        import torch

        if self.device == "cpu":
            torch.set_num_threads(1)  # one control step at a time: threads only spin-wait
        with _LOAD_LOCK:
            try:
                cfg = PreTrainedConfig.from_pretrained(self.path)
                cfg.device = self.device
                self.policy = get_policy_class(cfg.type).from_pretrained(self.path, config=cfg)
                self.pre, self.post = make_pre_post_processors(
                    cfg, pretrained_path=str(self.path),
                    preprocessor_overrides={"device_processor": {"device": self.device}})
            except (OSError, ValueError, KeyError, TypeError) as exc:
                raise PolicyError(f"{self.path}: cannot load the policy: {exc}") from None
        self.policy.eval()
        self.type = cfg.type
        self.inputs = set(cfg.input_features)
        self.cameras = sorted(k.removeprefix(IMAGE_PREFIX) for k in self.inputs
                              if k.startswith(IMAGE_PREFIX))
        self.action_dim = cfg.output_features[ACTION].shape[0]
        _check_layout(self.path, cfg)
        side = self.path / SIDECAR
        self.info = json.loads(side.read_text()) if side.is_file() else {}
        self.max_steps = int(self.info.get("max_steps", 0)) or None
        self.actions = self.info.get("actions", ABSOLUTE)
        if self.actions not in ACTION_FRAMES:
            raise PolicyError(f"{side}: actions {self.actions!r} is none of "
                              f"{', '.join(ACTION_FRAMES)}")
        self.last_latency_s = 0.0
        self._chunks = _Chunks(cfg) if self.actions not in (ABSOLUTE, DELTA) else None

    def reset(self) -> None:
        self.policy.reset()
        if self._chunks is not None:
            self._chunks.reset()

    def act(self, state: list[float], env: list[float],
            images: dict[str, np.ndarray] | None = None) -> list[float]:
        """One control tick: the action (joint targets) for this observation."""
        import torch

        t = time.perf_counter()
        obs: dict = {}
        if STATE in self.inputs:
            obs[STATE] = torch.tensor(state, dtype=torch.float32)
        if ENV in self.inputs:
            obs[ENV] = torch.tensor(env, dtype=torch.float32)
        for cam in self.cameras:
            img = (images or {}).get(cam)
            if img is None:
                raise PolicyError(f"the policy needs camera {cam!r}, which this robot lacks")
            obs[IMAGE_PREFIX + cam] = torch.from_numpy(img).permute(2, 0, 1).float() / 255.0
        with torch.inference_mode():
            if self._chunks is not None:
                action = self._chunks.next(lambda: self._targets(obs, state, env))
            else:
                action = self.post(self.policy.select_action(self.pre(obs)))
                if self.actions == DELTA:
                    action = self._plus_reference(action, state, env)
        self.last_latency_s = time.perf_counter() - t
        return action.reshape(-1).cpu().tolist()

    def _targets(self, obs: dict, state: list[float], env: list[float]):
        """A chunk predicted from this observation, as joint targets (1, chunk, 7)."""
        chunk = self.post(self.policy.predict_action_chunk(self.pre(obs)))
        return self._plus_reference(chunk, state, env)

    def _plus_reference(self, action, state: list[float], env: list[float]):
        import torch

        ref = reference(np.asarray(state), np.asarray(env), self.actions)
        out = action.clone()
        out[..., :RELATIVE_JOINTS] += torch.as_tensor(ref, dtype=out.dtype, device=out.device)
        return out


class _Chunks:
    """What ACT's select_action does with its chunks, on joint targets made from relative
    chunks: temporal ensembling when the config asks for it, else a queue of n_action_steps."""

    def __init__(self, cfg) -> None:
        from lerobot.policies.act.modeling_act import ACTTemporalEnsembler

        coeff = getattr(cfg, "temporal_ensemble_coeff", None)
        self.ensembler = (ACTTemporalEnsembler(coeff, cfg.chunk_size)
                          if coeff is not None else None)
        self.n = getattr(cfg, "n_action_steps", 1)
        self.queue: list = []

    def reset(self) -> None:
        if self.ensembler is not None:
            self.ensembler.reset()
        self.queue = []

    def next(self, predict):
        if self.ensembler is not None:
            return self.ensembler.update(predict())
        if not self.queue:
            self.queue = list(predict()[0, :self.n])
        return self.queue.pop(0)


def _check_layout(path: Path, cfg) -> None:
    """A policy trained on another feature layout (an older recording) is refused at load, not
    fed wrong vectors mid-skill."""
    want = {STATE: len(STATE_NAMES), ENV: len(ENV_NAMES)}
    for key, n in want.items():
        feat = cfg.input_features.get(key)
        if feat is not None and tuple(feat.shape) != (n,):
            raise PolicyError(f"{path}: the policy takes {key} of shape {tuple(feat.shape)}, "
                              f"this driver gives ({n},): record and train it again")
    if tuple(cfg.output_features[ACTION].shape) != (len(ACTION_NAMES),):
        raise PolicyError(f"{path}: the policy gives actions of shape "
                          f"{tuple(cfg.output_features[ACTION].shape)}, the arm takes "
                          f"({len(ACTION_NAMES)},)")
