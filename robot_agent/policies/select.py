"""Checkpoint selection by closed-loop success (`fleet train act --validate-every N`).

A behaviour-cloned policy's held-out loss says little about whether it completes the skill:
closed-loop success swings widely between checkpoints of similar loss (compounding errors). The
trainer hands each candidate to `Selector.check`: it is saved to OUT/validation/candidate, scored
by the caller's `validate` callback (a success rate on validation seeds, never the evaluation
seeds), and the best so far kept in OUT/validation/best; `install` copies the best over OUT at the
end. The curve lives in OUT/validation.json (read back on resume) and OUT/validation.png.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path

CURVE = "validation.json"
CHART = "validation.png"


class Selector:
    def __init__(self, out: Path, parts: Sequence, validate: Callable[[Path], float],
                 extras: Callable[[Path], None]) -> None:
        self.out, self.parts, self.validate, self.extras = Path(out), parts, validate, extras
        self.dir = self.out / "validation"
        self.curve: list[tuple[int, float]] = []
        self.best_step: int | None = None
        self.best_rate = -1.0
        saved = self.out / CURVE
        if saved.is_file() and (self.dir / "best").is_dir():  # a resumed run goes on with it
            got = json.loads(saved.read_text())
            self.curve = [(int(s), float(r)) for s, r in got["curve"]]
            self.best_step, self.best_rate = got["best_step"], float(got["best_rate"])

    def check(self, step: int) -> float:
        """Save and score the policy as it is at `step`; keep it if it is the best yet."""
        cand = self.dir / "candidate"
        shutil.rmtree(cand, ignore_errors=True)
        for part in self.parts:
            part.save_pretrained(cand)
        self.extras(cand)
        rate = float(self.validate(cand))
        self.curve.append((step, rate))
        if rate > self.best_rate:  # ties keep the earlier, less fitted one
            best = self.dir / "best"
            shutil.rmtree(best, ignore_errors=True)
            cand.rename(best)
            self.best_step, self.best_rate = step, rate
        self._write()
        return rate

    def install(self) -> None:
        """The best candidate's files become the saved policy at OUT."""
        for f in (self.dir / "best").iterdir():
            if f.is_file():
                shutil.copy2(f, self.out / f.name)

    def _write(self) -> None:
        info = {"curve": self.curve, "best_step": self.best_step, "best_rate": self.best_rate}
        (self.out / CURVE).write_text(json.dumps(info, indent=1))
        chart(self.curve, self.best_step, self.out / CHART)


def chart(curve: list[tuple[int, float]], best: int | None, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    steps, rates = zip(*curve, strict=True) if curve else ((), ())
    ax.plot(steps, [100 * r for r in rates], marker="o")
    if best is not None:
        ax.axvline(best, color="tab:green", linestyle="--", label=f"kept: step {best}")
        ax.legend(loc="lower right")
    ax.set(xlabel="training step", ylabel="validation success (%)", ylim=(-2, 102),
           title="closed-loop success on the validation seeds")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
