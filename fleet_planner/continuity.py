"""What a planner needs to carry on after a restart or a takeover.

`in_flight(events)` finds the call a mission had out when its planner died (a Dispatched with
no Result after it) and `next_step(events)` the step number to go on from, so a resumed mission
keeps its step and call numbering. `BeliefKeeper` (one thread) saves the shared belief into the
planner store and puts it on `NS/planner/belief` for a standby, at most every `period_s`, after
any mission event (the belief advances just after a step's Result).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Iterable

import zenoh

from protocol import messages as M
from protocol.codec import encode

from .durable import PlannerStore, belief_snapshot
from .world import WorldState

log = logging.getLogger(__name__)

SAVE_PERIOD_S = 0.2


def in_flight(events: Iterable[M.MissionEvent]) -> tuple[int, M.ToolCall, str] | None:
    """(step, call, planned action) of the last call dispatched without a result, if any."""
    planned: dict[int, str] = {}
    pending: dict[int, M.ToolCall] = {}
    for event in events:
        body = event.event
        if isinstance(body, M.Planned):
            planned[body.step] = body.action
        elif isinstance(body, M.Dispatched):
            pending[body.step] = body.call
        elif isinstance(body, M.Result):
            pending.pop(body.step, None)
    if not pending:
        return None
    step = max(pending)
    return step, pending[step], planned.get(step, "")


def next_step(events: Iterable[M.MissionEvent]) -> int:
    steps = [getattr(e.event, "step", -1) for e in events]
    return max(steps, default=-1) + 1


class BeliefKeeper:
    """Saves and publishes the belief after changes; `touch()` from any thread."""

    def __init__(self, session: zenoh.Session, key: str, store: PlannerStore | None,
                 current: Callable[[], WorldState], period_s: float = SAVE_PERIOD_S) -> None:
        self._session = session
        self._key = key
        self._store = store
        self._current = current
        self._period = period_s
        self._dirty = threading.Event()
        self._closed = threading.Event()
        self.version = 0
        self._thread = threading.Thread(target=self._run, name="belief-keeper", daemon=True)

    def start(self) -> BeliefKeeper:
        self._thread.start()
        return self

    def touch(self) -> None:
        self._dirty.set()

    def snapshot(self) -> M.BeliefSnapshot:
        return belief_snapshot(self._current(), self.version)

    def close(self) -> None:
        self._closed.set()
        self._dirty.set()
        self._thread.join(2.0)
        self._save()  # the last state, whatever happened meanwhile

    def _run(self) -> None:
        while not self._closed.is_set():
            self._dirty.wait()
            if self._closed.wait(self._period):
                return
            self._dirty.clear()
            self._save()

    def _save(self) -> None:
        try:
            self.version += 1
            snapshot = self.snapshot()
            if self._store is not None:
                self._store.save_belief(snapshot)
            self._session.put(self._key, encode(snapshot))
        except Exception:  # a failed save is retried on the next change
            log.exception("planner: belief not saved")
