"""The fleet registry: who is alive now, with their cards and latest states.

Built from liveliness (`NS/robot/*/alive`, subscribed with history, so robots already up are seen
at once) and cards (queried when a token appears, and put by agents on change). A robot is part
of the environment once its card is in; it is gone the moment its token is withdrawn, which a
crash, SIGKILL or a lost link causes within the robot's transport lease (zenoh_config.lease_s).

Trust: a robot is bound to the session (ZenohId) that answers its card query; its cards and
states are taken only from that session (fleet_bus.provenance). A card or state from another
session, or a second session answering for it, marks the robot *conflicted*: logged, listed by
`conflicted()` (and `fleet robots`), left out of `robots()`/`cards()` so it is never dispatched
to. A conflicted robot is asked again every RECHECK_S; when one session alone answers and no
stranger wrote meanwhile (the old session was gone: a restart), it is usable again.

Zenoh callbacks only enqueue; one worker thread owns the tables. Readers get copies.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import StrEnum

import zenoh

from fleet_bus.badinput import BadInput
from fleet_bus.provenance import replier, sender
from fleet_bus.serve import InboxWorker
from protocol.codec import DecodeError, decode
from protocol.keys import Keys
from protocol.messages import RobotState
from protocol.names import is_robot
from protocol.site import RobotCard

log = logging.getLogger(__name__)

CARD_TIMEOUT_S = 2.0
CARD_TRIES = 3
BAD_INPUT = BadInput(log)  # every registry of the process counts into one
RECHECK_S = 1.0  # how often a conflicted robot's card is asked again


class Change(StrEnum):
    JOINED = "joined"  # token and card both in: usable
    LEFT = "left"
    CARD = "card"  # a new card from a robot already in
    STATE = "state"
    CONFLICTED = "conflicted"  # another session spoke for it: out of the environment


@dataclass(frozen=True, slots=True)
class RegistryEvent:
    change: Change
    robot: str
    stamp: float = field(default_factory=time.time)


@dataclass(slots=True)
class RobotEntry:
    name: str
    alive_since: float
    card: RobotCard | None = None
    state: RobotState | None = None
    epoch: int = 0  # bumps on every (re)join, so stale card replies are ignored
    last_heard: float = 0.0  # time.time() of its latest card or state
    session: str | None = None  # the ZenohId that speaks for this robot
    conflict: str | None = None  # why another session is thought to speak for it too
    stranger_at: float = 0.0  # when another session last wrote or answered for it

    @property
    def ready(self) -> bool:
        return self.card is not None and self.conflict is None

    def card_now(self) -> RobotCard | None:
        """The card, with the position of the latest state."""
        if self.card is None or self.state is None or self.state.position == self.card.position:
            return self.card
        return self.card.model_copy(update={"position": self.state.position})


Listener = Callable[[RegistryEvent], None]


class FleetRegistry(InboxWorker):
    """A live view of one namespace's robots. Use as a context manager on an open session."""

    # subscriptions feed one inbox for one worker thread (the registry's state has one writer)
    thread_name = "registry"

    def __init__(self, session: zenoh.Session, keys: Keys, *,
                 card_timeout_s: float = CARD_TIMEOUT_S) -> None:
        super().__init__()
        self.keys = keys
        self._session = session
        self._card_timeout = card_timeout_s
        self._lock = threading.Condition()
        self._robots: dict[str, RobotEntry] = {}
        self._listeners: list[Listener] = []
        self._watchers: dict[str, dict[int, Callable[[str], None]]] = {}
        self._next_watch = 0
        self._epoch = 0
        self._newly_conflicted: list[str] = []  # worker thread only
        self._checking: set[str] = set()  # conflicted robots with a check round in flight

    def _declare(self) -> None:
        s, k = self._session, self.keys
        self._entities.add(s.declare_subscriber(
            k.any_robot_state(), lambda x: self._inbox.put(("state", x))))
        self._entities.add(s.declare_subscriber(
            k.any_robot_card(), lambda x: self._inbox.put(("card_put", x))))
        self._entities.add(s.liveliness().declare_subscriber(
            k.any_robot_alive(), lambda x: self._inbox.put(("alive", x)), history=True))

    # reading

    def robots(self) -> dict[str, RobotEntry]:
        """Robots alive now whose card is in (copies)."""
        with self._lock:
            return {n: replace(e) for n, e in self._robots.items() if e.ready}

    def cards(self) -> list[RobotCard]:
        """The cards of the robots alive now, positions as last reported."""
        with self._lock:
            return [e.card_now() for _, e in sorted(self._robots.items()) if e.ready]

    def entry(self, name: str) -> RobotEntry | None:
        """A copy of one robot's entry (ready or not), None if it is not alive."""
        with self._lock:
            entry = self._robots.get(name)
            return replace(entry) if entry else None

    def card(self, name: str) -> RobotCard | None:
        with self._lock:
            entry = self._robots.get(name)
            return entry.card_now() if entry else None

    def conflicted(self) -> dict[str, RobotEntry]:
        """Robots alive now that more than one session speaks for (copies): never dispatched."""
        with self._lock:
            return {n: replace(e) for n, e in self._robots.items() if e.conflict}

    def session_of(self, name: str) -> str | None:
        """The ZenohId bound to a usable robot, None if it is not usable now."""
        with self._lock:
            entry = self._robots.get(name)
            return entry.session if entry and entry.ready else None

    def alive(self, name: str) -> bool:
        with self._lock:
            return name in self._robots

    def wait_for(self, predicate: Callable[[dict[str, RobotEntry]], bool],
                 timeout: float) -> bool:
        """Block until predicate(robots()) holds, or timeout; True if it held."""
        deadline = time.monotonic() + timeout
        with self._lock:
            while True:
                ready = {n: e for n, e in self._robots.items() if e.ready}
                if predicate(ready):
                    return True
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._lock.wait(left)

    # being told

    def add_listener(self, listener: Listener) -> None:
        """Called from the registry thread for every change; it must not block."""
        with self._lock:
            self._listeners.append(listener)

    def watch(self, name: str, on_lost: Callable[[str], None]) -> Callable[[], None]:
        """Call on_lost(name) once when the robot's token goes (at once if it is gone now).

        Returns a function that removes the watch. on_lost must not block.
        """
        with self._lock:
            gone = name not in self._robots
            if not gone:
                self._next_watch += 1
                wid = self._next_watch
                self._watchers.setdefault(name, {})[wid] = on_lost
        if gone:
            on_lost(name)
            return lambda: None

        def unwatch() -> None:
            with self._lock:
                self._watchers.get(name, {}).pop(wid, None)

        return unwatch

    # the worker

    def _run(self) -> None:
        handlers = {"alive": self._on_alive, "card_put": self._on_card_put,
                    "card_reply": self._on_card_reply, "card_done": self._on_card_done,
                    "state": self._on_state, "check_reply": self._on_check_reply,
                    "check_done": self._on_check_done}
        next_check = time.monotonic() + RECHECK_S
        while True:
            try:
                item = self._inbox.get(timeout=RECHECK_S)
            except queue.Empty:
                item = ("tick",)
            if item is None:
                return
            try:
                if item[0] != "tick":
                    handlers[item[0]](*item[1:])
                while self._newly_conflicted:
                    self._emit(Change.CONFLICTED, self._newly_conflicted.pop(0))
                if time.monotonic() >= next_check:
                    next_check = time.monotonic() + RECHECK_S
                    self._recheck()
            except Exception:  # one bad message must not stop the registry
                log.exception("registry: %s failed", item[0])

    def _robot_of(self, key: object, leaf: str) -> str | None:
        parsed = self.keys.parse_robot_key(str(key))
        if parsed is None or parsed[1] != leaf or not is_robot(parsed[0]):
            BAD_INPUT.report(f"{leaf}:{key}", f"registry: ignored {leaf} on {key} (not a robot "
                             "key)")
            return None
        return parsed[0]

    def _on_alive(self, sample: zenoh.Sample) -> None:
        name = self._robot_of(sample.key_expr, "alive")
        if name is None:
            return
        if sample.kind == zenoh.SampleKind.DELETE:
            return self._lost(name)
        with self._lock:
            if name in self._robots:
                return
            self._epoch += 1
            self._robots[name] = RobotEntry(name, time.time(), epoch=self._epoch)
        self._fetch_card(name, self._epoch, CARD_TRIES)

    def _lost(self, name: str) -> None:
        with self._lock:
            entry = self._robots.pop(name, None)
            watchers = list(self._watchers.pop(name, {}).values())
            self._lock.notify_all()
        if entry is None:
            return
        log.info("registry: %s left", name)
        for on_lost in watchers:
            on_lost(name)
        if entry.ready:
            self._emit(Change.LEFT, name)

    def _fetch_card(self, name: str, epoch: int, tries: int) -> None:
        def on_reply(rep: zenoh.Reply) -> None:
            self._inbox.put(("card_reply", name, epoch, rep))

        def on_done() -> None:
            self._inbox.put(("card_done", name, epoch, tries))

        self._ask_card(name, on_reply, on_done)

    def _ask_card(self, name: str, on_reply: Callable, on_done: Callable) -> bool:
        # Every queryable answers (target ALL, no consolidation): a second one is a stranger.
        try:
            self._session.get(self.keys.robot_card(name), zenoh.handlers.Callback(on_reply, on_done),
                              target=zenoh.QueryTarget.ALL,
                              consolidation=zenoh.ConsolidationMode.NONE,
                              timeout=self._card_timeout)
            return True
        except zenoh.ZError as exc:
            log.warning("registry: cannot ask %s for its card: %s", name, exc)
            return False

    def _on_card_reply(self, name: str, epoch: int, rep: zenoh.Reply) -> None:
        if rep.ok is None:
            log.warning("registry: %s answered its card query with an error", name)
            return
        self._take_card(name, rep.ok.payload.to_bytes(), epoch, replier(rep))

    def _on_card_done(self, name: str, epoch: int, tries: int) -> None:
        with self._lock:
            entry = self._robots.get(name)
            missing = entry is not None and entry.epoch == epoch and not entry.ready
        if missing and tries > 1:
            log.info("registry: no card from %s yet, asking again", name)
            self._fetch_card(name, epoch, tries - 1)
        elif missing:
            log.warning("registry: %s is alive but sent no valid card", name)

    def _on_card_put(self, sample: zenoh.Sample) -> None:
        name = self._robot_of(sample.key_expr, "card")
        if name is not None and sample.kind == zenoh.SampleKind.PUT:
            self._take_card(name, sample.payload.to_bytes(), None, sender(sample))

    @staticmethod
    def _from(name: str, data: bytes, cls: type[RobotCard] | type[RobotState], what: str):
        """A robot's own message from its own key, or None (logged) for anything else."""
        try:
            msg = decode(data, cls)
        except DecodeError as exc:
            BAD_INPUT.report(name, f"registry: bad {what} from {name} dropped: {exc}")
            return None
        if msg.name != name:
            BAD_INPUT.report(name, f"registry: {what} for {msg.name} arrived on {name}'s key, "
                             "dropped")
            return None
        return msg

    def _take_card(self, name: str, data: bytes, epoch: int | None, sid: str | None) -> None:
        card = self._from(name, data, RobotCard, "card")
        if card is None:
            return
        with self._lock:
            entry = self._robots.get(name)
            if entry is None or (epoch is not None and entry.epoch != epoch):
                return
            if not self._claim(entry, sid, "card"):
                return
            joined, entry.card = not entry.ready, card
            entry.last_heard = time.time()
            self._lock.notify_all()
        if joined:
            log.info("registry: %s joined (%s, %d skills)", name, card.kind, len(card.skills))
        self._emit(Change.JOINED if joined else Change.CARD, name)

    def _on_state(self, sample: zenoh.Sample) -> None:
        name = self._robot_of(sample.key_expr, "state")
        if name is None or sample.kind != zenoh.SampleKind.PUT:
            return
        state = self._from(name, sample.payload.to_bytes(), RobotState, "state")
        if state is None:
            return
        with self._lock:
            entry = self._robots.get(name)
            if entry is None or (entry.state is not None and _older(state, entry.state)):
                return
            if not self._claim(entry, sender(sample), "state"):
                return
            entry.state, entry.last_heard = state, time.time()
            ready = entry.ready
        if ready:
            self._emit(Change.STATE, name)

    # trust: one session per robot

    def _claim(self, entry: RobotEntry, sid: str | None, what: str) -> bool:
        """Whether session `sid` may write entry's card or state (lock held).

        The first stamped writer or answerer after the token is the robot's session; anyone
        else makes the robot conflicted. Unstamped writes are never taken.
        """
        if entry.session is None and sid is not None:
            entry.session = sid
        if sid is not None and sid == entry.session:
            return True
        entry.stranger_at = time.time()
        if entry.conflict is None:
            entry.conflict = f"{what} from session {sid or '(unstamped)'}, bound to {entry.session}"
            log.warning("registry: %s conflicted: %s; not dispatched to until one session "
                        "alone speaks for it", entry.name, entry.conflict)
            self._lock.notify_all()
            if entry.card is not None:
                self._newly_conflicted.append(entry.name)  # told after the lock is released
        return False

    def _recheck(self) -> None:
        with self._lock:
            names = [(n, e.epoch) for n, e in self._robots.items()
                     if e.conflict and n not in self._checking]
        for name, epoch in names:
            self._checking.add(name)  # one round at a time per robot
            answers: dict[str, bytes] = {}
            started = time.time()
            if not self._ask_card(name, lambda r, a=answers: self._inbox.put(
                    ("check_reply", r, a)), lambda n=name, e=epoch, a=answers, t=started:
                    self._inbox.put(("check_done", n, e, a, t))):
                self._checking.discard(name)

    @staticmethod
    def _on_check_reply(rep: zenoh.Reply, answers: dict[str, bytes]) -> None:
        if rep.ok is not None:
            answers[replier(rep) or "(unknown)"] = rep.ok.payload.to_bytes()

    def _on_check_done(self, name: str, epoch: int, answers: dict[str, bytes],
                       started: float) -> None:
        self._checking.discard(name)
        card = None
        if len(answers) == 1 and "(unknown)" not in answers:
            card = self._from(name, next(iter(answers.values())), RobotCard, "card")
        with self._lock:
            entry = self._robots.get(name)
            if card is None or entry is None or entry.epoch != epoch or \
                    entry.conflict is None or entry.stranger_at >= started:
                return
            entry.session, entry.conflict, entry.card = next(iter(answers)), None, card
            self._lock.notify_all()
        log.info("registry: %s usable again: session %s alone speaks for it", name, entry.session)
        self._emit(Change.JOINED, name)

    def _emit(self, change: Change, name: str) -> None:
        event = RegistryEvent(change, name)
        with self._lock:
            listeners = list(self._listeners)
        for listener in listeners:
            try:
                listener(event)
            except Exception:
                log.exception("registry listener failed on %s", event)


def _older(new: RobotState, old: RobotState) -> bool:
    """A state from before the latest one (an agent restart resets seq, so look at time too)."""
    return new.seq < old.seq and new.stamp <= old.stamp
