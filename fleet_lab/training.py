"""LoRA fine-tuning (peft) of a local causal LM on next-action samples (`fleet data sft`).

Data: JSON lines, each `{"messages": [..., {"role": "assistant", "content": ACTION}]}` (what
datagen.sft.sft_example writes) or `{"prompt": TEXT, "completion": ACTION}`; the loss is on the
answer tokens only. A held-out share, split by record so that steps of one mission never sit
on both sides, is scored before and after training (loss, and the share of answers predicted
exactly token by token under teacher forcing). Checkpoints (adapter, optimizer, scheduler, RNG,
step) go to OUT/checkpoint every `save_every` steps; a new run on the same OUT resumes from there
and sees the batches an uninterrupted run would have (`stop_at` ends a run early on purpose).
The result is OUT/adapter (load it with the hf backend: model_dir=OUT/adapter) and
OUT/metrics.json.
"""

from __future__ import annotations

import hashlib
import json
import math
import random
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from fleet_planner.llm.hf_backend import has_template, load_model, render_prompt
from fleet_planner.prompting import chat_messages
from protocol.errors import FleetError

IGNORE = -100
MAX_LINE = 1_000_000


class TrainError(FleetError):
    """Training data or settings that cannot be used."""


@dataclass(frozen=True, slots=True)
class Example:
    group: str  # the record it came from: the held-out split keeps groups together
    messages: tuple[dict[str, str], ...]  # the prompt turns
    target: str


@dataclass
class TrainConfig:
    data: Path
    model: Path
    out: Path
    epochs: int = 1
    max_steps: int | None = None
    batch_size: int = 4
    grad_accum: int = 1
    lr: float = 2e-4
    warmup_steps: int = 10
    lora_r: int = 16
    lora_alpha: int = 32
    lora_dropout: float = 0.05
    target_modules: str = "all-linear"
    max_length: int = 2048
    eval_fraction: float = 0.1
    save_every: int = 50
    seed: int = 0
    device: str = "auto"
    dtype: str = "auto"
    gradient_checkpointing: bool = False
    resume: bool = True
    progress: bool = True
    stop_at: int | None = None  # end this run at that step, checkpointed (a rerun continues)

    def check(self) -> None:
        if not Path(self.data).is_file():
            raise TrainError(f"no data file {self.data}")
        if not Path(self.model).is_dir():
            raise TrainError(f"no model directory {self.model}")
        positive = {"epochs": self.epochs, "batch_size": self.batch_size, "grad_accum": self.grad_accum,
                    "lora_r": self.lora_r, "max_length": self.max_length, "save_every": self.save_every}
        bad = [k for k, v in positive.items() if v < 1]
        if bad or (self.max_steps is not None and self.max_steps < 1) or self.lr <= 0:
            raise TrainError(f"these settings must be positive: {', '.join(bad) or 'max_steps/lr'}")
        if not 0 <= self.eval_fraction < 1:
            raise TrainError(f"eval_fraction must be in [0, 1), got {self.eval_fraction}")


@dataclass
class EvalStats:
    loss: float
    exact: float  # share of answers whose every token is the argmax (teacher forced)
    samples: int


@dataclass
class TrainResult:
    steps: int
    total: int = 0  # the steps the schedule runs to (more than `steps` after --stop-at)
    losses: list[float] = field(default_factory=list)  # per optimizer step, this run only
    eval_before: EvalStats | None = None
    eval_after: EvalStats | None = None
    resumed_from: int = 0
    train_samples: int = 0
    eval_samples: int = 0
    skipped_long: int = 0
    adapter: str = ""


# --- data --------------------------------------------------------------------------------------
def _example(data: Any, line: int) -> Example:
    if not isinstance(data, dict):
        raise ValueError("a sample must be a JSON object")
    group = str(data.get("record_id") or str(data.get("id") or f"line-{line}").split(":")[0])
    if "messages" in data:
        msgs = data["messages"]
        if (not isinstance(msgs, list) or len(msgs) < 2 or not all(
                isinstance(m, dict) and isinstance(m.get("content"), str) and m.get("role") in
                ("system", "user", "assistant") for m in msgs)):
            raise ValueError("messages must be a list of {role, content} turns")
        if msgs[-1]["role"] != "assistant":
            raise ValueError("the last turn must be the assistant's answer")
        prompt = tuple({"role": m["role"], "content": m["content"]} for m in msgs[:-1])
        return Example(group, prompt, msgs[-1]["content"].strip())
    prompt, completion = data.get("prompt"), data.get("completion")
    if isinstance(prompt, str) and isinstance(completion, str):
        return Example(group, tuple(chat_messages(prompt)), completion.strip())
    raise ValueError("a sample needs messages, or prompt and completion")


def load_sft(path: str | Path) -> list[Example]:
    out = []
    with Path(path).open(encoding="utf-8", errors="replace") as fh:
        for n, text in enumerate(fh, 1):
            if not text.strip():
                continue
            try:
                if len(text) > MAX_LINE:
                    raise ValueError(f"line is {len(text)} characters (limit {MAX_LINE})")
                out.append(_example(json.loads(text), n))
            except (ValueError, json.JSONDecodeError) as exc:
                raise TrainError(f"{path} line {n}: {exc}") from None
    if not out:
        raise TrainError(f"{path} holds no samples")
    return out


def split(examples: list[Example], fraction: float, seed: int) -> tuple[list[Example], list[Example]]:
    """(train, held out), by a hash of the record so the split is stable across runs."""
    def held(group: str) -> bool:
        digest = hashlib.sha256(f"{seed}:{group}".encode()).digest()
        return int.from_bytes(digest[:4], "big") / 2**32 < fraction
    groups = sorted({e.group for e in examples})
    out = {g for g in groups if held(g)}
    if fraction > 0 and not out and len(groups) > 1:
        out = {groups[0]}
    if len(out) == len(groups):
        out.discard(groups[0])
    return [e for e in examples if e.group not in out], [e for e in examples if e.group in out]


def encode(tokenizer: Any, ex: Example, max_length: int) -> tuple[list[int], list[int]] | None:
    """(input ids, labels) with the prompt masked; None when longer than max_length."""
    prompt = render_prompt(tokenizer, list(ex.messages))
    prompt_ids = tokenizer(prompt, add_special_tokens=not has_template(tokenizer))["input_ids"]
    answer_ids = tokenizer(ex.target, add_special_tokens=False)["input_ids"] + [tokenizer.eos_token_id]
    ids = prompt_ids + answer_ids
    if len(ids) > max_length:
        return None
    return ids, [IGNORE] * len(prompt_ids) + answer_ids


def _batch(rows: list[tuple[list[int], list[int]]], pad_id: int, device: Any) -> dict[str, Any]:
    import torch

    width = max(len(ids) for ids, _ in rows)
    ids = [r[0] + [pad_id] * (width - len(r[0])) for r in rows]
    labels = [r[1] + [IGNORE] * (width - len(r[1])) for r in rows]
    mask = [[1] * len(r[0]) + [0] * (width - len(r[0])) for r in rows]
    as_t = lambda x: torch.tensor(x, dtype=torch.long, device=device)  # noqa: E731
    return {"input_ids": as_t(ids), "labels": as_t(labels), "attention_mask": as_t(mask)}


# --- evaluation ----------------------------------------------------------------------------------
def evaluate(model: Any, rows: list[tuple[list[int], list[int]]], pad_id: int,
             batch_size: int) -> EvalStats:
    import torch

    was_training = model.training
    model.eval()
    total, tokens, exact = 0.0, 0, 0
    with torch.no_grad():
        for i in range(0, len(rows), batch_size):
            batch = _batch(rows[i:i + batch_size], pad_id, model.device)
            logits = model(input_ids=batch["input_ids"], attention_mask=batch["attention_mask"]).logits
            logits, labels = logits[:, :-1].float(), batch["labels"][:, 1:]
            loss = torch.nn.functional.cross_entropy(logits.transpose(1, 2), labels,
                                                     ignore_index=IGNORE, reduction="sum")
            scored = labels != IGNORE
            total += loss.item()
            tokens += int(scored.sum())
            right = (logits.argmax(-1) == labels) | ~scored
            exact += int(right.all(dim=1).sum())
    model.train(was_training)
    n = len(rows)
    return EvalStats(total / max(tokens, 1), exact / n if n else 0.0, n)


# --- training ------------------------------------------------------------------------------------
def _lora_model(base: Any, cfg: TrainConfig, checkpoint: Path | None) -> Any:
    from peft import LoraConfig, PeftModel, get_peft_model

    if cfg.gradient_checkpointing:
        base.gradient_checkpointing_enable()
        base.enable_input_require_grads()
    if checkpoint is not None:
        return PeftModel.from_pretrained(base, checkpoint / "adapter", is_trainable=True)
    targets: Any = cfg.target_modules if cfg.target_modules == "all-linear" else [
        t.strip() for t in cfg.target_modules.split(",") if t.strip()]
    config = LoraConfig(r=cfg.lora_r, lora_alpha=cfg.lora_alpha, lora_dropout=cfg.lora_dropout,
                        target_modules=targets, task_type="CAUSAL_LM")
    return get_peft_model(base, config)


def _schedule(step: int, warmup: int, total: int) -> float:
    if step < warmup:
        return (step + 1) / (warmup + 1)
    return max(0.0, (total - step) / max(1, total - warmup))


def _order(n: int, seed: int, epoch: int) -> list[int]:
    order = list(range(n))
    random.Random(seed * 1_000_003 + epoch).shuffle(order)
    return order


def _micro_batches(n: int, cfg: TrainConfig, start_step: int, total: int):
    """Index lists of the micro-batches from optimizer step `start_step` on, epochs chained, so
    a resumed run sees exactly the batches an uninterrupted one would have."""
    per_epoch = math.ceil(n / cfg.batch_size)
    skip = start_step * cfg.grad_accum
    produced = start_step * cfg.grad_accum
    epoch = skip // per_epoch
    offset = skip % per_epoch
    while produced < total * cfg.grad_accum:
        order = _order(n, cfg.seed, epoch)
        for b in range(offset, per_epoch):
            if produced >= total * cfg.grad_accum:
                return
            yield order[b * cfg.batch_size:(b + 1) * cfg.batch_size]
            produced += 1
        epoch, offset = epoch + 1, 0


def _save_checkpoint(model: Any, optimizer: Any, scheduler: Any, out: Path, state: dict[str, Any]) -> None:
    import torch

    tmp = out / "checkpoint.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    model.save_pretrained(tmp / "adapter")
    torch.save({"optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(),
                "torch_rng": torch.get_rng_state()}, tmp / "optim.pt")
    (tmp / "state.json").write_text(json.dumps(state, indent=1))
    final = out / "checkpoint"
    shutil.rmtree(final, ignore_errors=True)
    tmp.rename(final)  # a run killed mid-save leaves the previous checkpoint or none, not half


def _checkpoint(cfg: TrainConfig) -> tuple[Path | None, dict[str, Any]]:
    path = Path(cfg.out) / "checkpoint"
    if not cfg.resume or not (path / "state.json").is_file():
        return None, {}
    state = json.loads((path / "state.json").read_text())
    if (state.get("data"), state.get("model")) != (str(cfg.data), str(cfg.model)):
        raise TrainError(f"{path} belongs to another run (data {state.get('data')}, model "
                         f"{state.get('model')}): use another --out or --no-resume")
    return path, state


def _progress(enabled: bool):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    return Progress(TextColumn("[bold]sft"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("loss {task.fields[loss]}"), TimeRemainingColumn(), disable=not enabled)


def _prepared(cfg: TrainConfig) -> TrainConfig:
    cfg.check()
    cfg = TrainConfig(**{**asdict(cfg), "data": Path(cfg.data).resolve(),
                         "model": Path(cfg.model).resolve(), "out": Path(cfg.out)})
    if (cfg.model / "adapter_config.json").is_file():
        raise TrainError(f"{cfg.model} is an adapter; train from the base model directory")
    cfg.out.mkdir(parents=True, exist_ok=True)
    return cfg


def _rows(tokenizer: Any, cfg: TrainConfig) -> tuple[list[Any], list[Any], int]:
    """(training rows, held-out rows, samples skipped as too long)."""
    train_ex, eval_ex = split(load_sft(cfg.data), cfg.eval_fraction, cfg.seed)
    train_rows = [r for e in train_ex if (r := encode(tokenizer, e, cfg.max_length))]
    eval_rows = [r for e in eval_ex if (r := encode(tokenizer, e, cfg.max_length))]
    if not train_rows:
        raise TrainError(f"no training sample fits max_length={cfg.max_length} tokens")
    return train_rows, eval_rows, len(train_ex) + len(eval_ex) - len(train_rows) - len(eval_rows)


def _optimizer(model: Any, cfg: TrainConfig, total: int, checkpoint: Path | None) -> tuple[Any, Any]:
    import torch

    optimizer = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=cfg.lr)
    scheduler = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda s: _schedule(s, cfg.warmup_steps, total))
    if checkpoint is not None:
        saved = torch.load(checkpoint / "optim.pt", weights_only=False)  # our own file
        optimizer.load_state_dict(saved["optimizer"])
        scheduler.load_state_dict(saved["scheduler"])
        torch.set_rng_state(saved["torch_rng"])
    return optimizer, scheduler


def _finish(model: Any, tokenizer: Any, cfg: TrainConfig, result: TrainResult, losses: list[float]) -> None:
    adapter = cfg.out / "adapter"
    model.save_pretrained(adapter)
    tokenizer.save_pretrained(adapter)
    result.adapter = str(adapter)
    metrics = {**asdict(result), "losses_all": losses, "config": {
        k: str(v) if isinstance(v, Path) else v for k, v in asdict(cfg).items()}}
    (cfg.out / "metrics.json").write_text(json.dumps(metrics, indent=1))


def train_sft(cfg: TrainConfig) -> TrainResult:
    import torch

    cfg = _prepared(cfg)
    checkpoint, state = _checkpoint(cfg)
    torch.manual_seed(cfg.seed)
    device = ("cuda" if torch.cuda.is_available() else "cpu") if cfg.device == "auto" else cfg.device
    dtype = "float32" if cfg.dtype == "auto" and device == "cpu" else cfg.dtype
    base, tokenizer = load_model(cfg.model, device=device, dtype=dtype)
    model = _lora_model(base, cfg, checkpoint)
    model.train()
    train_rows, eval_rows, skipped = _rows(tokenizer, cfg)
    total = cfg.max_steps or cfg.epochs * math.ceil(len(train_rows) / (cfg.batch_size * cfg.grad_accum))
    optimizer, scheduler = _optimizer(model, cfg, total, checkpoint)
    start = int(state.get("step", 0))
    pad = tokenizer.pad_token_id if tokenizer.pad_token_id is not None else tokenizer.eos_token_id
    result = TrainResult(steps=start, total=total, resumed_from=start, train_samples=len(train_rows),
                         eval_samples=len(eval_rows), skipped_long=skipped)
    before = state.get("eval_before")
    result.eval_before = EvalStats(**before) if before else (
        evaluate(model, eval_rows, pad, cfg.batch_size) if eval_rows else None)
    run_state = {"data": str(cfg.data), "model": str(cfg.model), "total": total,
                 "eval_before": asdict(result.eval_before) if result.eval_before else None,
                 "losses": list(state.get("losses", []))}
    _run(model, optimizer, scheduler, train_rows, pad, cfg, start, total, result, run_state)
    if eval_rows:
        result.eval_after = evaluate(model, eval_rows, pad, cfg.batch_size)
    _finish(model, tokenizer, cfg, result, run_state["losses"])
    return result


def _run(model: Any, optimizer: Any, scheduler: Any, rows: list[tuple[list[int], list[int]]], pad: int,
         cfg: TrainConfig, start: int, total: int, result: TrainResult, run_state: dict[str, Any]) -> None:
    step, micro, running = start, 0, 0.0
    with _progress(cfg.progress) as bar:
        task = bar.add_task("sft", total=total, completed=start, loss="-")
        for indices in _micro_batches(len(rows), cfg, start, min(total, cfg.stop_at or total)):
            batch = _batch([rows[i] for i in indices], pad, model.device)
            loss = model(**batch).loss / cfg.grad_accum
            loss.backward()
            running += loss.item()
            micro += 1
            if micro % cfg.grad_accum:
                continue
            optimizer.step()
            scheduler.step()
            optimizer.zero_grad(set_to_none=True)
            step += 1
            result.losses.append(running)
            run_state["losses"].append(running)
            bar.update(task, advance=1, loss=f"{running:.4f}")
            running = 0.0
            if step % cfg.save_every == 0 or step in (total, cfg.stop_at):
                _save_checkpoint(model, optimizer, scheduler, Path(cfg.out), {**run_state, "step": step})
    result.steps = step
