"""`fleet train legged`: a small learned legged policy by imitation of the trot gait controller,
exported as TorchScript (.pt) or ONNX (.onnx) for a robot file's `locomotion: FILE`; the
policy then walks beside the gait controller and both are printed (distance in 5 s, falls)."""

from __future__ import annotations

from pathlib import Path

import typer

COMMANDS = ((0.3, 0.0, 0.0), (0.2, 0.0, 0.3), (0.35, 0.0, -0.3))


def register(app: typer.Typer) -> None:
    from .train import train_app

    train_app.command("legged")(legged)


def legged(
    out: Path = typer.Option(..., "--out", help="policy file: NAME.pt (TorchScript) or NAME.onnx"),
    walks: int = typer.Option(4, "--walks", min=1, max=100, help="recorded walks of the gait"),
    ticks: int = typer.Option(1500, "--ticks", min=50, max=100_000, help="50 Hz ticks per walk"),
    steps: int = typer.Option(3000, "--steps", min=1, max=1_000_000, help="training steps"),
    noise: float = typer.Option(0.0, "--noise", min=0.0, max=0.5,
                                help="radians of noise on the executed targets while recording"),
) -> None:
    """Train the imitation of the trot gait (legged_gym layout plus a gait clock)."""
    from rich.progress import Progress

    from robot_agent.policies.gait import TrotGait
    from robot_agent.policies.locomotion import LearnedLegs

    from ..legged import YARD, dog_world, train_imitation, walk
    from ..output import console

    if out.suffix not in (".pt", ".onnx"):
        raise typer.BadParameter(f"{out}: name it .pt (TorchScript) or .onnx", param_hint="--out")
    out.parent.mkdir(parents=True, exist_ok=True)
    with Progress(console=console, transient=True) as bar:
        bar.add_task("recording the gait and training", total=None)
        made = train_imitation(out, walks=walks, ticks=ticks, steps=steps, noise=noise)
    console.print(f"{made.pairs} pairs, {steps} steps, loss {made.loss:.5f} in "
                  f"{made.seconds:.0f} s -> {made.path}", highlight=False)
    for command in COMMANDS:
        row = []
        for name in ("gait", "learned"):
            world, legs = dog_world(YARD, 100, "position#1")
            policy = TrotGait(legs, world.control_dt) if name == "gait" else \
                LearnedLegs(made.path, legs, world.control_dt)
            dist, fell = walk(world, legs, policy, command, 5.0)
            row.append(f"{name} {dist:.2f} m{' FELL' if fell else ''}")
        console.print(f"command {command}: {', '.join(row)} in 5 s", highlight=False)
