"""Closed-loop success of a manipulation policy (or of the scripted controller) over seeds:
each seed a fresh randomized episode in a world in this process (fleet_cli.episodes). Used by
`fleet train act --validate-every` to pick the checkpoint that validates best, and by
bench/bench_act.py to report the evaluation seeds' rate.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from .episodes import EpisodeError, EpisodeFactory

VALIDATION_SEEDS = range(500, 530)  # neither training (1000+) nor the bench's evaluation (0-49)


@dataclass(slots=True)
class Rate:
    wins: int
    runs: int
    tick_ms: float  # median wall time of one closed-loop tick (policy and physics)
    failures: list[str] = field(default_factory=list)

    @property
    def rate(self) -> float:
        return self.wins / self.runs if self.runs else 0.0


def success_rate(factory: EpisodeFactory, seeds: Iterable[int], policy=None,
                 advance: Callable[[], None] | None = None) -> Rate:
    """Run the policy (None: the scripted controller) on each seed's episode."""
    wins, runs, ticks, failures = 0, 0, [], []
    for seed in seeds:
        runs += 1
        try:
            ep = factory.build(seed)
        except EpisodeError as exc:  # the set-up (a pick before a place) failed: a loss
            failures.append(f"{seed} setup: {exc}")
        else:
            t, tick0 = time.perf_counter(), ep.world.tick
            out = ep.run_policy(policy) if policy is not None else ep.call()
            ticks.append((time.perf_counter() - t) / max(1, ep.world.tick - tick0))
            wins += out.ok
            if not out.ok:
                failures.append(f"{seed}: {out.message[:100]}")
        if advance is not None:
            advance()
    return Rate(wins, runs, 1000 * statistics.median(ticks) if ticks else 0.0, failures)


def validator(factory: EpisodeFactory, seeds: range, trained_on: range = range(0),
              advance: Callable[[], None] | None = None) -> Callable[[Path], float]:
    """A `train_act` validate callback: load the saved candidate, its success over `seeds`."""
    from robot_agent.policies.lerobot_runner import LerobotPolicy

    clash = set(seeds) & set(trained_on)
    if clash:
        raise EpisodeError(f"validation seeds {seeds.start}-{seeds.stop - 1} overlap the "
                           f"recorded demonstrations' seeds {trained_on.start}-"
                           f"{trained_on.stop - 1}: validate on others")
    if not seeds:
        raise EpisodeError("give at least one validation seed")
    return lambda folder: success_rate(factory, seeds, LerobotPolicy(folder), advance).rate
