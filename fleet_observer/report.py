"""`fleet report MISSION`: a mission's timeline from the observer's store, and a Gantt chart PNG.

The chart has one row per robot and one bar per dispatched step, from dispatch to result (green:
ok, red: failed, grey: no result recorded). Pure functions of the store's rows; matplotlib is
imported only when a chart is drawn.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from protocol import messages as M

from .store import MissionRow, StepRow


@dataclass(frozen=True, slots=True)
class TimelineLine:
    t: float  # seconds since the mission's first event
    seq: int
    kind: str
    step: int | None
    text: str


def describe(body: M.EventBody) -> str:
    if isinstance(body, M.Accepted):
        asked = body.request.task or ", ".join(str(g) for g in body.request.goals)
        return f"accepted: {asked[:120]}"
    if isinstance(body, M.Planned):
        return f"planned {body.action}" + (f" ({body.backend})" if body.backend else "")
    if isinstance(body, M.Dispatched):
        c = body.call
        return f"dispatched {c.robot}.{c.skill}({', '.join(c.args)}) as {c.call_id}"
    if isinstance(body, M.Result):
        r = body.result
        verdict = "ok" if r.ok else f"FAILED {r.code}: {r.message}"
        return f"result {verdict} in {r.duration_s:.2f} s"
    if isinstance(body, M.Rejected):
        return f"rejected {body.raw!r} [{body.code}] {body.reason} (attempt {body.attempt})"
    if isinstance(body, M.Signalled):
        return f"signal {body.signal}" + (f": {body.reason}" if body.reason else "")
    if isinstance(body, M.Waiting):
        return body.reason or f"waiting for {', '.join(body.resources)}"
    if isinstance(body, M.Question):
        options = "; ".join(f"{i}. {c}" for i, c in enumerate(body.choices, 1))
        return f"question: {body.prompt} {options} (going on with {body.chosen})"
    if isinstance(body, M.Ended):
        return f"ended {body.state} after {body.steps} step(s): {body.reason}"
    return body.type


def timeline(events: list[M.MissionEvent]) -> list[TimelineLine]:
    if not events:
        return []
    t0 = min(e.stamp for e in events)
    return [TimelineLine(e.stamp - t0, e.seq, e.event.type, getattr(e.event, "step", None),
                         describe(e.event)) for e in sorted(events, key=lambda e: e.seq)]


@dataclass(frozen=True, slots=True)
class Bar:
    robot: str
    start: float
    end: float
    label: str
    ok: bool | None


def bars(steps: list[StepRow]) -> list[Bar]:
    """One bar per dispatched step, in seconds since the first dispatch."""
    dispatched = [s for s in steps if s.dispatched_at is not None and s.robot]
    if not dispatched:
        return []
    t0 = min(s.dispatched_at for s in dispatched)
    out = []
    for s in dispatched:
        end = s.finished_at if s.finished_at is not None else s.dispatched_at
        out.append(Bar(s.robot, s.dispatched_at - t0, max(end - t0, s.dispatched_at - t0),
                       f"{s.skill}({', '.join(s.args)})", s.ok))
    return out


def overlap_s(chart: list[Bar]) -> tuple[float, float]:
    """(makespan, seconds during which two or more robots ran steps at once): what the parallel
    mode gains shows as the second number."""
    if not chart:
        return 0.0, 0.0
    edges = sorted([(b.start, 1) for b in chart] + [(b.end, -1) for b in chart])
    together, running, last = 0.0, 0, edges[0][0]
    for t, change in edges:
        if running >= 2:
            together += t - last
        running, last = running + change, t
    return max(b.end for b in chart) - min(b.start for b in chart), together


def gantt_png(mission: MissionRow, steps: list[StepRow], out: str | Path) -> Path | None:
    """Write the robots x time chart; None when no step was dispatched."""
    chart = bars(steps)
    if not chart:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robots = sorted({b.robot for b in chart})
    fig, ax = plt.subplots(figsize=(10, 1.2 + 0.6 * len(robots)), dpi=110)
    colours = {True: "#3a9d5d", False: "#d0443e", None: "#9a9a9a"}
    span = max(b.end for b in chart) or 1.0
    for b in chart:
        y = robots.index(b.robot)
        width = max(b.end - b.start, span / 400)  # an instant step stays visible
        ax.barh(y, width, left=b.start, height=0.6, color=colours[b.ok], edgecolor="black",
                linewidth=0.5)
        ax.text(b.start + width / 2, y, b.label, ha="center", va="center", fontsize=7,
                clip_on=True)
    ax.set_yticks(range(len(robots)), robots)
    ax.set_xlabel("seconds since the first dispatch")
    makespan, together = overlap_s(chart)
    ax.set_title(f"mission {mission.id}: {mission.state}" +
                 (f" - {mission.task[:60]}" if mission.task else "") +
                 f"\nmakespan {makespan:.2f} s, robots working at once for {together:.2f} s",
                 fontsize=9)
    ax.invert_yaxis()
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out

