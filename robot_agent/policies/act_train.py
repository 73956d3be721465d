"""Train lerobot's ACT policy on a recorded LeRobotDataset (`fleet train act`).

The last `eval_fraction` of the episodes is held out and scored (ACT's L1 action loss) before and
after training. State-only by default; when the dataset has camera features ACT takes them too
(its ResNet backbone starts from scratch: nothing downloads). CPU or CUDA.

Output folder OUT is a lerobot saved-policy folder (`save_pretrained`: config.json,
model.safetensors, the pre/post-processor pipelines with the dataset's normalization stats),
loadable with `from_pretrained` by lerobot's own tools and by our runner; OUT/checkpoint/ holds
the latest checkpoint (the same files plus the optimizer state and step) that a rerun resumes
from; OUT/metrics.json the figures.

With a `validate` callback and `validate_every` N, every N steps (and at the end) the policy so
far is saved to OUT/validation/candidate and scored closed loop by the callback (its success
rate on validation seeds, distinct from the training and the evaluation seeds); the best one is
kept in OUT/validation/best and becomes the saved policy at OUT (closed-loop success swings
widely between checkpoints of similar loss). The curve is in OUT/validation.json and a chart in
OUT/validation.png.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .ema import Ema, averaged
from .features import (
    ABSOLUTE,
    ACTION,
    ACTION_FRAMES,
    DELTA,
    ENV,
    GOAL,
    IMAGE_PREFIX,
    OBJECT,
    RELATIVE,
    RELATIVE_JOINTS,
    STATE,
    chunk_actions,
    reference,
)
from .lerobot_env import PolicyError, pick_device, quiet, require
from .select import Selector

STATE_FILE = "training_state.pt"


@dataclass(slots=True)
class ActTrainConfig:
    dataset: Path
    out: Path
    steps: int = 2000
    batch_size: int = 32
    lr: float = 1e-4
    cosine: bool = False  # lr decays to 0 at `steps` on a half cosine (set from the step: resumable)
    weight_decay: float = 1e-4
    ema: float = 0.0  # decay of a moving average of the weights that is saved instead; 0: none
    chunk_size: int = 50  # pick 74% vs 68% at 20 (no VAE, checkpoints kept by validation)
    n_action_steps: int = 1
    # each tick's action averages every chunk predicted for it (ACT's temporal ensembling; needs
    # n_action_steps 1): smooth closed-loop motion that reacts every tick. None: plain chunking
    temporal_ensemble_coeff: float | None = 0.01
    kl_weight: float = 10.0
    dim_model: int = 128
    n_heads: int = 4
    dim_feedforward: int = 512
    n_encoder_layers: int = 2
    n_decoder_layers: int = 1
    # the demonstrations are deterministic (one scripted plan per start): ACT's VAE only adds a
    # latent the policy must do without at run time (pick 72% without it, 54% with, 1500 steps)
    use_vae: bool = False
    use_images: bool = True  # when the dataset has any
    # what the policy outputs (features.chunk_actions; the runner adds the reference back):
    # chunks relative to the joints now, pick 94% on the bench vs 74% with the recorded absolute
    # targets and 16% with per-tick deltas (checkpoints kept by validation)
    actions: str = RELATIVE
    eval_fraction: float = 0.1
    save_every: int = 500
    seed: int = 0
    device: str = "auto"
    resume: bool = True
    num_workers: int = 0
    threads: int = 1  # CPU threads; more than one spin-waits on a shared machine (10x slower)
    validate_every: int = 0  # steps between closed-loop validations (with a callback); 0: none

    def __post_init__(self) -> None:
        if not 0.0 <= self.eval_fraction < 0.9:
            raise PolicyError(f"eval_fraction {self.eval_fraction}: give 0 to 0.9")
        if self.temporal_ensemble_coeff is not None and self.n_action_steps != 1:
            raise PolicyError(f"temporal ensembling executes one action per prediction: give "
                              f"n_action_steps 1, not {self.n_action_steps}, or no ensembling")
        if self.n_action_steps > self.chunk_size:
            raise PolicyError(f"n_action_steps {self.n_action_steps} exceeds chunk_size "
                              f"{self.chunk_size}")
        if self.actions not in ACTION_FRAMES:
            raise PolicyError(f"actions {self.actions!r}: give one of {', '.join(ACTION_FRAMES)}")
        if self.dim_model % self.n_heads:
            raise PolicyError(f"dim_model {self.dim_model} is not a multiple of n_heads "
                              f"{self.n_heads}")


@dataclass(slots=True)
class ActTrainResult:
    steps: int
    resumed_from: int
    train_episodes: int
    eval_episodes: int
    train_frames: int
    eval_loss_before: float | None
    eval_loss_after: float | None
    train_loss: float
    seconds: float
    device: str
    out: str
    history: list[tuple[int, float]] = field(default_factory=list)
    # closed-loop validation: (step, success rate) and the step whose policy was kept
    validation: list[tuple[int, float]] = field(default_factory=list)
    selected_step: int | None = None


Validate = Callable[[Path], float]  # a saved-policy folder -> its closed-loop success rate


def load_dataset(root: Path, episodes: list[int] | None = None, delta: dict | None = None):
    require()
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    if not (root / "meta" / "info.json").is_file():
        raise PolicyError(f"{root} is not a LeRobotDataset (no meta/info.json); record one with "
                          "`fleet sim record`")
    quiet()
    try:
        return LeRobotDataset(f"local/{root.name}", root=root, episodes=episodes,
                              delta_timestamps=delta, video_backend="pyav")
    except (OSError, ValueError, KeyError) as exc:
        raise PolicyError(f"{root}: cannot read the dataset: {exc}") from None


def _split(n: int, fraction: float) -> tuple[list[int], list[int]]:
    held = min(n - 1, math.ceil(n * fraction)) if fraction > 0 and n > 1 else 0
    return list(range(n - held)), list(range(n - held, n))


def _policy_config(cfg: ActTrainConfig, device: str, meta):
    from lerobot.configs import NormalizationMode
    from lerobot.policies.act.configuration_act import ACTConfig

    act = ACTConfig(chunk_size=cfg.chunk_size, n_action_steps=cfg.n_action_steps,
                    dim_model=cfg.dim_model, n_heads=cfg.n_heads,
                    dim_feedforward=cfg.dim_feedforward, n_encoder_layers=cfg.n_encoder_layers,
                    n_decoder_layers=cfg.n_decoder_layers, use_vae=cfg.use_vae,
                    temporal_ensemble_coeff=cfg.temporal_ensemble_coeff, kl_weight=cfg.kl_weight,
                    pretrained_backbone_weights=None, device=device, push_to_hub=False)
    # ACT leaves the environment state (the object's pose) unnormalized by default: raw
    # centimetre differences are too faint a signal for a precise grasp
    act.normalization_mapping = {**act.normalization_mapping, "ENV": NormalizationMode.MEAN_STD}
    if not cfg.use_images:
        from lerobot.utils.feature_utils import dataset_to_policy_features  # lerobot 0.6

        feats = dataset_to_policy_features(meta.features)
        act.input_features = {k: f for k, f in feats.items()
                              if k != "action" and not k.startswith(IMAGE_PREFIX)}
    return act


def train_act(cfg: ActTrainConfig,
              progress: Callable[[int, int, float], None] | None = None,
              validate: Validate | None = None) -> ActTrainResult:
    """Train (or resume) and save; `progress(step, total, loss)` after every step; with
    `validate` and `cfg.validate_every`, keep the checkpoint that validates best."""
    require()
    import torch
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import get_policy_class, make_policy, make_pre_post_processors

    t0 = time.monotonic()
    device = pick_device(cfg.device)
    if cfg.threads > 0:
        torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    full = load_dataset(cfg.dataset)
    fps = full.meta.fps
    train_eps, eval_eps = _split(full.meta.total_episodes, cfg.eval_fraction)
    delta = {"action": [i / fps for i in range(cfg.chunk_size)]}
    train_ds = _fast(load_dataset(cfg.dataset, train_eps, delta), cfg)
    eval_ds = _fast(load_dataset(cfg.dataset, eval_eps, delta), cfg) if eval_eps else None
    ckpt = Path(cfg.out) / "checkpoint"
    start = 0
    if cfg.resume and (ckpt / STATE_FILE).is_file():
        pcfg = PreTrainedConfig.from_pretrained(ckpt)
        pcfg.device = device
        policy = get_policy_class(pcfg.type).from_pretrained(ckpt, config=pcfg)
        pre, post = make_pre_post_processors(pcfg, pretrained_path=str(ckpt),
                                             preprocessor_overrides={
                                                 "device_processor": {"device": device}})
        state = torch.load(ckpt / STATE_FILE, map_location=device, weights_only=False)
        start = int(state["step"])
    else:
        pcfg = _policy_config(cfg, device, full.meta)
        policy = make_policy(pcfg, ds_meta=full.meta)
        stats = full.meta.stats
        if cfg.actions != ABSOLUTE:
            stats = {**stats, ACTION: train_ds.action_stats()}
        pre, post = make_pre_post_processors(pcfg, dataset_stats=floored(stats))
        state = None
    opt = torch.optim.AdamW(policy.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    ema = Ema(policy, cfg.ema) if cfg.ema > 0 else None
    if state is not None:
        opt.load_state_dict(state["optimizer"])
        if ema is not None and "ema" in state:
            ema.load(state["ema"])
    before = _eval_loss(policy, pre, eval_ds, cfg) if eval_ds is not None else None
    selector = (Selector(Path(cfg.out), (policy, pre, post), validate,
                         lambda folder: _sidecar(folder, full.meta, cfg.actions))
                if validate is not None and cfg.validate_every > 0 else None)

    def at_step(step: int) -> None:
        if ema is not None:
            ema.update()
        if step % cfg.save_every == 0 and step < cfg.steps:
            _save(policy, pre, post, opt, ckpt, step, ema)
        if selector is not None and (step % cfg.validate_every == 0 or step == cfg.steps):
            with averaged(ema):
                selector.check(step)
            policy.train()

    history, loss = _loop(policy, pre, opt, train_ds, cfg, start, progress, at_step)
    _save(policy, pre, post, opt, ckpt, max(start, cfg.steps), ema)
    with averaged(ema):
        after = _eval_loss(policy, pre, eval_ds, cfg) if eval_ds is not None else None
        if selector is not None and selector.best_step is not None:
            selector.install()
        else:
            for part in (policy, pre, post):
                part.save_pretrained(cfg.out)
    _sidecar(Path(cfg.out), full.meta, cfg.actions)
    result = ActTrainResult(steps=max(start, cfg.steps), resumed_from=start,
                            train_episodes=len(train_eps), eval_episodes=len(eval_eps),
                            train_frames=len(train_ds), eval_loss_before=before,
                            eval_loss_after=after, train_loss=loss,
                            seconds=time.monotonic() - t0, device=device, out=str(cfg.out),
                            history=history,
                            validation=selector.curve if selector is not None else [],
                            selected_step=selector.best_step if selector is not None else None)
    meta = {"config": {k: str(v) if isinstance(v, Path) else v for k, v in asdict(cfg).items()},
            "result": asdict(result)}
    (Path(cfg.out) / "metrics.json").write_text(json.dumps(meta, indent=1))
    return result


STD_FLOOR = 0.01  # metres or radians: below it a feature's spread is noise, not signal


def floored(stats: dict) -> dict:
    """The dataset's normalization stats with every std at least STD_FLOOR: a feature that
    is constant over the demonstrations (the table's height, one object's size) would otherwise
    be divided by ~1e-8 and its float noise blown up to huge inputs at run time."""
    import numpy as np

    out = {}
    for key, st in stats.items():
        st = dict(st)
        if "std" in st and not key.startswith(IMAGE_PREFIX):
            st["std"] = np.maximum(np.asarray(st["std"], dtype=np.float64), STD_FLOOR)
        out[key] = st
    return out


class VectorChunks:
    """A state-only LeRobotDataset's frames in memory, served as lerobot's delta-timestamp
    items would be (the action chunk of the next `chunk` steps, padded at an episode's end and
    flagged in `action_is_pad`) but without a per-item parquet query: what makes CPU training
    of a small ACT fast. Datasets with images go through lerobot's own loader."""

    def __init__(self, ds, chunk: int, actions: str = ABSOLUTE) -> None:
        import numpy as np
        import torch

        names = [k for k in (STATE, ENV, ACTION, "episode_index") if k in ds.hf_dataset.features]
        # whole columns, not row by row (and no camera frames)
        cols = ds.hf_dataset.select_columns(names).with_format("numpy")[:]
        self.keys = [k for k in (STATE, ENV) if k in ds.meta.features]
        self.obs = {k: torch.from_numpy(np.stack(cols[k]).astype(np.float32)) for k in self.keys}
        act = np.stack(cols[ACTION]).astype(np.float32)
        ep = np.asarray(cols["episode_index"])
        n = len(act)
        idx = np.arange(n)[:, None] + np.arange(chunk)[None, :]
        last = np.zeros(n, dtype=np.int64)  # each frame's episode's last row
        for e in np.unique(ep):
            rows = np.nonzero(ep == e)[0]
            last[rows] = rows[-1]
        pad = idx > last[:, None]
        idx = np.minimum(idx, last[:, None])
        state = np.stack(cols[STATE]).astype(np.float32)
        env = np.stack(cols[ENV]).astype(np.float32) if ENV in cols else None
        self.action = torch.from_numpy(chunk_actions(act, state, env, idx, actions))
        self.pad = torch.from_numpy(pad)
        self.index = torch.arange(n)

    def __len__(self) -> int:
        return len(self.index)

    def action_stats(self) -> dict:
        """Normalization stats of the chunks' actions (their padding left out), as lerobot's
        own stats of the recorded targets are for absolute ones."""
        import numpy as np

        a = self.action[~self.pad].double().numpy()
        return {"mean": a.mean(0), "std": a.std(0), "min": a.min(0), "max": a.max(0),
                "count": np.array([len(a)])}

    def __getitem__(self, i: int) -> dict:
        item = {k: v[i] for k, v in self.obs.items()}
        item.update({ACTION: self.action[i], "action_is_pad": self.pad[i], "index": self.index[i]})
        return item


def _fast(ds, cfg: ActTrainConfig):
    has_images = any(k.startswith(IMAGE_PREFIX) for k in ds.meta.features)
    if cfg.actions in (OBJECT, GOAL) and ENV not in ds.meta.features:
        raise PolicyError(f"{cfg.actions} actions need the recording's {ENV}")
    if has_images and cfg.use_images:
        if cfg.actions == DELTA:  # lerobot's loader gives no future joints to subtract
            raise PolicyError("delta actions are made from state-only frames here: train an "
                              "image policy with relative or absolute actions, or --state-only")
        return ds if cfg.actions == ABSOLUTE else Reframed(ds, cfg)
    return VectorChunks(ds, cfg.chunk_size, cfg.actions)


class Reframed:
    """lerobot's own items (camera frames) with their action chunk in the policy's frame: minus
    the reference of the item's own observation (features.reference)."""

    def __init__(self, ds, cfg: ActTrainConfig) -> None:
        self.ds, self.frame = ds, cfg.actions
        self.stats = VectorChunks(ds, cfg.chunk_size, cfg.actions).action_stats()

    def __len__(self) -> int:
        return len(self.ds)

    def action_stats(self) -> dict:
        return self.stats

    def __getitem__(self, i: int) -> dict:
        import torch

        item = dict(self.ds[i])
        env = item[ENV].numpy() if ENV in item else None
        ref = reference(item[STATE].numpy(), env, self.frame)
        action = item[ACTION].clone()
        action[..., :RELATIVE_JOINTS] -= torch.as_tensor(ref, dtype=action.dtype)
        item[ACTION] = action
        return item



def _batches(ds, cfg: ActTrainConfig, shuffle: bool, seed: int):
    import torch

    gen = torch.Generator().manual_seed(seed)
    return torch.utils.data.DataLoader(ds, batch_size=cfg.batch_size, shuffle=shuffle,
                                       drop_last=False, num_workers=cfg.num_workers,
                                       generator=gen)


def _loop(policy, pre, opt, ds, cfg: ActTrainConfig, start: int, progress, at_step
          ) -> tuple[list[tuple[int, float]], float]:
    import torch

    policy.train()
    step, loss_v, history, epoch = start, float("nan"), [], start
    while step < cfg.steps:
        for batch in _batches(ds, cfg, True, cfg.seed + epoch):
            if cfg.cosine:
                for group in opt.param_groups:
                    group["lr"] = cfg.lr * 0.5 * (1 + math.cos(math.pi * step / cfg.steps))
            loss, _ = policy.forward(pre(batch))
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
            opt.step()
            step += 1
            loss_v = float(loss.detach())
            if step % 50 == 0 or step == cfg.steps:
                history.append((step, loss_v))
            if progress is not None:
                progress(step, cfg.steps, loss_v)
            at_step(step)
            if step >= cfg.steps:
                break
        epoch += 1
    return history, loss_v


def _eval_loss(policy, pre, ds, cfg: ActTrainConfig) -> float:
    """Mean L1 action loss on the held-out episodes (the VAE off: as at run time)."""
    import torch

    policy.eval()
    total, n = 0.0, 0
    with torch.no_grad():
        for batch in _batches(ds, cfg, False, 0):
            _, parts = policy.forward(pre(batch))
            k = len(batch["index"])
            total += parts["l1_loss"] * k
            n += k
    policy.train()
    return total / max(n, 1)


def _sidecar(out: Path, meta, actions: str = ABSOLUTE) -> None:
    """The step budget of a skill run by this policy (twice a demonstration's mean length) and
    what its actions are (the runner turns relative ones back into joint targets)."""
    from .lerobot_runner import SIDECAR

    mean = meta.total_frames / max(1, meta.total_episodes)
    info = {"max_steps": round(2 * mean), "fps": meta.fps, "robot_type": meta.robot_type,
            "dataset": str(meta.root), "actions": actions}
    (out / SIDECAR).write_text(json.dumps(info, indent=1))


def _save(policy, pre, post, opt, ckpt: Path, step: int, ema: Ema | None = None) -> None:
    """The raw weights (training resumes from them) and the average in the training state."""
    import torch

    ckpt.mkdir(parents=True, exist_ok=True)
    for part in (policy, pre, post):
        part.save_pretrained(ckpt)
    tmp = ckpt / (STATE_FILE + ".tmp")
    extra = {"ema": ema.state()} if ema is not None else {}
    torch.save({"step": step, "optimizer": opt.state_dict(), **extra}, tmp)
    tmp.replace(ckpt / STATE_FILE)
