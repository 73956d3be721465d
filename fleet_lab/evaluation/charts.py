"""The results as a grouped bar chart (PNG): one group per metric, one bar per planner."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .metrics import MRED_TYPES, Summary


def bar_chart(path: str | Path, summaries: Sequence[Summary], judge: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")  # files only; never a display
    import matplotlib.pyplot as plt

    metrics = ["ASR", f"expert\n({judge})", "RPAS", "GCS", *MRED_TYPES]
    values = [[s.asr, s.expert, s.rpas, s.gcs, *(s.rates[t] for t in MRED_TYPES)] for s in summaries]
    width = 0.8 / max(1, len(summaries))
    fig, ax = plt.subplots(figsize=(max(8, 1.2 * len(metrics)), 4.5), dpi=120)
    for i, (s, vals) in enumerate(zip(summaries, values, strict=True)):
        xs = [j + (i - (len(summaries) - 1) / 2) * width for j in range(len(metrics))]
        ax.bar(xs, vals, width, label=f"{s.planner} (n={s.n})")
    ax.set_xticks(range(len(metrics)), metrics)
    ax.set_ylim(0, 100)
    ax.set_ylabel("% / grade (0-100)")
    ax.set_title("RPAS evaluation (MRED columns: share of samples with the error)")
    ax.axvline(3.5, color="grey", linewidth=0.6)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path
