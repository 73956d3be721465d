"""`fleet train sft --data SFT.jsonl --model DIR --out DIR`: LoRA fine-tuning on next-action samples."""

from __future__ import annotations

from pathlib import Path

import typer

train_app = typer.Typer(name="train", help="Fine-tune planners.", no_args_is_help=True)


def register(app: typer.Typer) -> None:
    app.add_typer(train_app, name="train")


@train_app.command("sft")
def sft(
    data: Path = typer.Option(..., "--data", help="next-action samples, JSON lines (fleet data sft)"),
    model: Path = typer.Option(..., "--model", help="local base model directory (transformers)"),
    out: Path = typer.Option(..., "--out", help="output directory: checkpoint/, adapter/, metrics.json"),
    epochs: int = typer.Option(1, "--epochs", min=1),
    max_steps: int | None = typer.Option(None, "--max-steps", min=1, help="stop after N optimizer steps"),
    batch_size: int = typer.Option(4, "--batch-size", min=1),
    grad_accum: int = typer.Option(1, "--grad-accum", min=1),
    lr: float = typer.Option(2e-4, "--lr"),
    warmup: int = typer.Option(10, "--warmup", min=0, help="warm-up steps"),
    lora_r: int = typer.Option(16, "--lora-r", min=1),
    lora_alpha: int = typer.Option(32, "--lora-alpha", min=1),
    target_modules: str = typer.Option("all-linear", "--target-modules",
                                       help="all-linear, or module names separated by commas"),
    max_length: int = typer.Option(2048, "--max-length", min=16, help="longer samples are skipped"),
    eval_fraction: float = typer.Option(0.1, "--eval-fraction", help="share of records held out"),
    save_every: int = typer.Option(50, "--save-every", min=1, help="checkpoint every N steps"),
    seed: int = typer.Option(0, "--seed"),
    device: str = typer.Option("auto", "--device", help="auto, cpu, cuda, cuda:1..."),
    dtype: str = typer.Option("auto", "--dtype", help="auto, float32, bfloat16, float16"),
    gradient_checkpointing: bool = typer.Option(False, "--gradient-checkpointing"),
    resume: bool = typer.Option(True, "--resume/--no-resume", help="continue from OUT/checkpoint"),
    stop_at: int | None = typer.Option(None, "--stop-at", min=1,
                                       help="end this run at step N, checkpointed; rerun to continue"),
) -> None:
    """Train a LoRA adapter; the held-out share is scored before and after (loss, exact answers).

    Load the result with the hf backend: `--backend hf,model_dir=OUT/adapter`."""
    from fleet_lab.training import TrainConfig, train_sft

    from ..output import console

    cfg = TrainConfig(data=data, model=model, out=out, epochs=epochs, max_steps=max_steps,
                      batch_size=batch_size, grad_accum=grad_accum, lr=lr, warmup_steps=warmup,
                      lora_r=lora_r, lora_alpha=lora_alpha, target_modules=target_modules,
                      max_length=max_length, eval_fraction=eval_fraction, save_every=save_every,
                      seed=seed, device=device, dtype=dtype,
                      gradient_checkpointing=gradient_checkpointing, resume=resume, stop_at=stop_at)
    result = train_sft(cfg)
    if result.resumed_from:
        console.print(f"resumed from step {result.resumed_from}")
    console.print(f"steps {result.steps} of {result.total}; {result.train_samples} training samples, "
                  f"{result.eval_samples} held out, {result.skipped_long} skipped as too long")
    for name, stats in (("held-out before", result.eval_before), ("held-out after", result.eval_after)):
        if stats is not None:
            console.print(f"{name}: loss {stats.loss:.4f}, exact answers {100 * stats.exact:.1f}%")
    console.print(f"adapter: {result.adapter}; metrics: {Path(out) / 'metrics.json'}")
