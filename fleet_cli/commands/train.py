"""`fleet train sft`: LoRA fine-tuning on next-action samples; `fleet train act`: lerobot ACT."""

from __future__ import annotations

from pathlib import Path

import typer

train_app = typer.Typer(name="train", help="Fine-tune planners, train robot policies.", no_args_is_help=True)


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


@train_app.command("act")
def act(
    dataset: Path = typer.Option(..., "--dataset", help="LeRobotDataset folder (fleet sim record)"),
    out: Path = typer.Option(..., "--out", help="policy folder (lerobot saved-policy format)"),
    steps: int = typer.Option(2000, "--steps", min=1, help="optimizer steps in all"),
    batch_size: int = typer.Option(32, "--batch-size", min=1),
    lr: float = typer.Option(1e-4, "--lr", min=0.0),
    cosine: bool = typer.Option(False, "--cosine/--constant-lr", help="decay the lr to 0 on a "
                                "half cosine over --steps"),
    weight_decay: float = typer.Option(1e-4, "--weight-decay", min=0.0),
    ema: float = typer.Option(0.0, "--ema", min=0.0, max=0.99999,
                              help="save a moving average of the weights with this decay; 0: no"),
    chunk_size: int = typer.Option(50, "--chunk-size", min=1, help="actions predicted per call"),
    n_action_steps: int = typer.Option(1, "--n-action-steps", min=1,
                                       help="actions executed per prediction (1 with ensembling)"),
    ensemble: float = typer.Option(0.01, "--temporal-ensemble", min=0.0,
                                   help="ACT's temporal ensembling coefficient; 0: plain chunks"),
    dim_model: int = typer.Option(128, "--dim-model", min=8),
    layers: int = typer.Option(2, "--layers", min=1, help="transformer encoder layers"),
    images: bool = typer.Option(True, "--images/--state-only",
                                help="use the dataset's camera frames when it has any"),
    actions: str = typer.Option("relative", "--actions",
                                help="what the policy outputs: relative (each chunk minus the "
                                     "joints it was predicted from), absolute joint targets, "
                                     "delta (target minus that tick's joints), object / goal "
                                     "(chunk minus the IK solution above the object / goal)"),
    eval_fraction: float = typer.Option(0.1, "--eval-fraction", help="share of episodes held out"),
    save_every: int = typer.Option(500, "--save-every", min=1, help="checkpoint every N steps"),
    seed: int = typer.Option(0, "--seed"),
    device: str = typer.Option("auto", "--device", help="auto, cpu, cuda, cuda:1..."),
    resume: bool = typer.Option(True, "--resume/--no-resume", help="continue from OUT/checkpoint"),
    validate_every: int = typer.Option(0, "--validate-every", min=0,
                                       help="run the policy closed loop on validation seeds every "
                                            "N steps and keep the best checkpoint; 0: no"),
    validate_seeds: str = typer.Option("500-529", "--validate-seeds",
                                       help="validation seeds FIRST-LAST (not the recorded ones)"),
    site: str = typer.Option(None, "--site", help="site to validate in (default: the recording's)"),
    skill: str = typer.Option(None, "--skill", help="skill to validate (default: the recording's)"),
    workspace: str = typer.Option(None, "--workspace", help="workspace (default: the recording's)"),
) -> None:
    """Train lerobot's ACT policy on demonstrations; the held-out episodes are scored before
    and after. Run it with a robot file's `policies: {pick: OUT}`."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    from robot_agent.policies.act_train import ActTrainConfig, train_act

    from ..output import console

    cfg = ActTrainConfig(dataset=dataset, out=out, steps=steps, batch_size=batch_size, lr=lr,
                         cosine=cosine, weight_decay=weight_decay, ema=ema,
                         chunk_size=chunk_size, n_action_steps=n_action_steps,
                         temporal_ensemble_coeff=ensemble or None,
                         dim_model=dim_model, n_heads=4 if dim_model % 4 == 0 else 1,
                         dim_feedforward=4 * dim_model, n_encoder_layers=layers,
                         use_images=images, actions=actions, eval_fraction=eval_fraction,
                         save_every=save_every, seed=seed, device=device, resume=resume,
                         validate_every=validate_every)
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/"
                  "{task.total} {task.fields[note]}"), TimeRemainingColumn(),
                  console=console, transient=True) as bar:
        task = bar.add_task("training ACT", total=steps, note="")
        validate = (_validator(dataset, validate_seeds, site, skill, workspace, bar)
                    if validate_every else None)
        result = train_act(cfg, lambda step, _total, loss: bar.update(
            task, completed=step, note=f"loss {loss:.4f}"), validate)
    if result.resumed_from:
        console.print(f"resumed from step {result.resumed_from}")
    console.print(f"{result.steps} steps on {result.device} in {result.seconds:.1f} s; "
                  f"{result.train_episodes} episodes ({result.train_frames} frames) trained on, "
                  f"{result.eval_episodes} held out; final training loss {result.train_loss:.4f}")
    if result.eval_loss_after is not None:
        console.print(f"held-out L1 action loss: {result.eval_loss_before:.4f} before, "
                      f"{result.eval_loss_after:.4f} after")
    for step, rate in result.validation:
        console.print(f"validation at step {step}: {100 * rate:.0f}% success")
    if result.selected_step is not None:
        console.print(f"kept the checkpoint of step {result.selected_step} (best on the "
                      f"validation seeds); chart: {Path(out) / 'validation.png'}")
    console.print(f"policy: {out}; metrics: {Path(out) / 'metrics.json'}")


def _validator(dataset: Path, seeds_text: str, site: str | None, skill: str | None,
               workspace: str | None, bar):
    """The closed-loop validation of `--validate-every`, with a progress bar of its own."""
    from sim_world.render import ensure_gl_backend

    ensure_gl_backend()
    from ..episodes import EpisodeError, factory_from_recording
    from ..policy_eval import validator
    from ..sitefiles import load_site

    try:
        first, _, last = seeds_text.partition("-")
        seeds = range(int(first), int(last or first) + 1)
    except ValueError:
        raise typer.BadParameter(f"{seeds_text!r}: give FIRST-LAST, e.g. 500-529",
                                 param_hint="--validate-seeds") from None
    try:
        factory, recorded = factory_from_recording(dataset, load_site(site) if site else None,
                                                   skill, workspace)
        task = bar.add_task("validating", total=len(seeds), note="", visible=False)

        def advance() -> None:
            bar.update(task, visible=True, advance=1)

        check = validator(factory, seeds, recorded, advance)
    except EpisodeError as exc:
        raise typer.BadParameter(str(exc)) from None

    def run(folder: Path) -> float:
        bar.reset(task, total=len(seeds), visible=True)
        rate = check(folder)
        bar.update(task, visible=False)
        return rate

    return run
