"""The planner service: mission submit, status and cancel over zenoh; missions run concurrently.

Keys (DESIGN.md): `NS/mission/submit` (MissionRequest -> MissionAccepted), `NS/mission/*/status`
(StatusQuery -> MissionStatus; a wildcard query gets one reply per mission), `NS/mission/*/cancel`
(Cancel -> Ack) and `NS/site` (Site). Every MissionEvent goes out on `NS/mission/{id}/event`,
reliable and blocking, numbered from 0 per mission, and is kept for status replies (catch-up).

Each mission runs the planning loop (loop.py) in a pool of `max_missions` threads with its own
backend instance, the shared ZenohExecutor, the live registry as its fleet and the service's one
WorldBelief (so missions see each other's effects); more missions wait queued (up to
`max_queued`, then `overloaded`).
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial

import zenoh

from fleet_bus.provenance import Stamp
from fleet_bus.registry import FleetRegistry
from fleet_bus.serve import QueryServer, refuse, reply
from fleet_bus.serve import payload as _payload
from protocol import messages as M
from protocol.codec import DecodeError, decode, encode
from protocol.keys import Keys
from protocol.results import executed_plan
from protocol.site import Site

from .dispatch import ZenohExecutor
from .loop import Backend, Mission, PlanningLoop, WorldBelief
from .reservations import ReservationBook
from .world import WorldState

log = logging.getLogger(__name__)

BackendFactory = Callable[[str | None], Backend]  # None: the service's default backend


class BackendUnavailable(LookupError):
    """The factory's answer to a backend name it cannot build; the message says why."""


# The server finalises each query when its handler returns (a status query may get several).
_reply = partial(reply, final=False)
_refuse = partial(refuse, final=False)


@dataclass
class MissionRun:
    mission: Mission
    backend: Backend
    state: M.MissionState = M.MissionState.QUEUED
    reason: str = ""
    events: list[M.MissionEvent] = field(default_factory=list)
    created: float = field(default_factory=time.time)
    updated: float = field(default_factory=time.time)
    cancel: threading.Event = field(default_factory=threading.Event)
    done: threading.Event = field(default_factory=threading.Event)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def status(self, with_events: bool) -> M.MissionStatus:
        with self.lock:
            return M.MissionStatus(
                mission_id=self.mission.mission_id, task=self.mission.task[:4096],
                state=self.state, reason=self.reason[:4096],
                executed=executed_plan((e.event for e in self.events), signal=False),
                created=self.created, updated=self.updated,
                events=list(self.events) if with_events else [],
                reference_plan=self.mission.reference_plan)


class MissionService:
    """Use as a context manager on an open session, with a started registry."""

    def __init__(self, session: zenoh.Session, keys: Keys, site: Site, registry: FleetRegistry,
                 backends: BackendFactory, *, max_missions: int = 4, max_queued: int = 64,
                 call_timeout_s: float = 60.0, keep: int = 1000,
                 executor: ZenohExecutor | None = None, sequential: bool = False,
                 wait_timeout_s: float = 300.0) -> None:
        self.keys = keys
        self.site = site
        self.registry = registry
        self._session = session
        self._backends = backends
        self._executor = executor or ZenohExecutor(session, keys, registry)
        self._max_missions = max_missions
        self._max_queued = max_queued
        self._call_timeout = call_timeout_s
        self._keep = keep
        self._runs: dict[str, MissionRun] = {}
        # One belief for all missions: the second mission starts where the first left things.
        self.belief = WorldBelief(WorldState.build(site, []),
                                  reports=self._reports)  # the robots' own reports win
        # Missions hold the robots and objects of their plan; others wait (reservations.py).
        self.book = ReservationBook(timeout_s=wait_timeout_s)
        self._parallel = not sequential  # plan backends run independent steps at once
        self._lock = threading.Lock()
        self._pool = ThreadPoolExecutor(max_workers=max_missions, thread_name_prefix="mission")
        self._server = QueryServer(session, "planner")

    # lifecycle

    def start(self) -> MissionService:
        for key, handler in ((self.keys.mission_submit(), self._on_submit),
                             (self.keys.any_mission_status(), self._on_status),
                             (self.keys.any_mission_cancel(), self._on_cancel),
                             (self.keys.site(), self._on_site)):
            self._server.serve(key, handler)
        return self

    def close(self, timeout: float = 10.0) -> None:
        """Cancel what runs, let missions publish their end, then withdraw."""
        with self._lock:
            runs = list(self._runs.values())
        for run in runs:
            if not run.done.is_set():
                run.reason = run.reason or "planner stopping"
                run.cancel.set()
        deadline = time.monotonic() + timeout
        for run in runs:
            run.done.wait(max(0.0, deadline - time.monotonic()))
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._server.close()

    def __enter__(self) -> MissionService:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # queries

    def _on_site(self, query: zenoh.Query) -> None:
        _reply(query, self.keys.site(), self.site)

    def _on_submit(self, query: zenoh.Query) -> None:
        try:
            request = decode(_payload(query), M.MissionRequest)
        except DecodeError as exc:
            log.warning("planner: bad mission request dropped: %s", exc)
            return _refuse(query, M.ErrorCode.DECODE_ERROR, str(exc), exc.field)
        try:
            run = self.submit(request)
        except BackendUnavailable as exc:
            return _refuse(query, M.ErrorCode.BAD_REQUEST, str(exc), "d.backend")
        except OverflowError as exc:
            return _refuse(query, M.ErrorCode.OVERLOADED, str(exc))
        _reply(query, self.keys.mission_submit(),
               M.MissionAccepted(mission_id=run.mission.mission_id, queued_at=run.created))

    def _on_status(self, query: zenoh.Query) -> None:
        try:
            ask = decode(_payload(query), M.StatusQuery) if query.payload else M.StatusQuery()
        except DecodeError as exc:
            return _refuse(query, M.ErrorCode.DECODE_ERROR, str(exc), exc.field)
        runs = self._matching(query)
        if runs is None:
            return _refuse(query, M.ErrorCode.NOT_FOUND, f"no mission {query.key_expr}")
        for run in runs:
            _reply(query, self.keys.mission_status(run.mission.mission_id),
                   run.status(ask.with_events))

    def _matching(self, query: zenoh.Query) -> list[MissionRun] | None:
        """The missions a status or cancel query names; None for one unknown concrete id."""
        parsed = self.keys.parse_mission_key(str(query.key_expr))
        with self._lock:
            if parsed is not None and parsed[0] in self._runs:
                return [self._runs[parsed[0]]]
            runs = list(self._runs.values())
        asked = zenoh.KeyExpr(str(query.key_expr))
        hits = [r for r in runs if asked.intersects(self.keys.mission_status(r.mission.mission_id))]
        return hits if hits or parsed is None else None

    def _on_cancel(self, query: zenoh.Query) -> None:
        try:
            order = decode(_payload(query), M.Cancel) if query.payload else M.Cancel()
        except DecodeError as exc:
            return _refuse(query, M.ErrorCode.DECODE_ERROR, str(exc), exc.field)
        parsed = self.keys.parse_mission_key(str(query.key_expr))
        with self._lock:
            run = self._runs.get(parsed[0]) if parsed else None
        if run is None:
            return _refuse(query, M.ErrorCode.NOT_FOUND, f"no mission {query.key_expr}")
        key = self.keys.mission_cancel(run.mission.mission_id)
        if run.done.is_set():
            return _reply(query, key, M.Ack(ok=False, message=f"already {run.state}"))
        run.reason = order.reason
        run.cancel.set()
        _reply(query, key, M.Ack(ok=True, message=f"cancelling {run.mission.mission_id}"))

    # missions

    def submit(self, request: M.MissionRequest) -> MissionRun:
        try:
            backend = self._backends(request.backend)
        except BackendUnavailable:
            raise
        except Exception as exc:  # a backend that fails to build is the request's problem
            raise BackendUnavailable(f"backend {request.backend or 'default'}: {exc}") from exc
        mission = Mission(task=request.task, goals=list(request.goals),
                          requester=request.requester, max_steps=request.max_steps,
                          reference_plan=request.reference_plan)
        run = MissionRun(mission, backend)
        with self._lock:
            waiting = sum(r.state == M.MissionState.QUEUED for r in self._runs.values())
            if waiting >= self._max_queued:
                raise OverflowError(f"{waiting} missions are queued already; try later")
            self._runs[mission.mission_id] = run
            self._forget_old()
        self._pool.submit(self._run, run)
        log.info("mission %s queued: %s", mission.mission_id, (mission.task or "goals")[:80])
        return run

    def _forget_old(self) -> None:
        finished = [k for k, r in self._runs.items() if r.done.is_set()]
        for key in finished[:max(0, len(self._runs) - self._keep)]:
            del self._runs[key]

    def get(self, mission_id: str) -> MissionRun | None:
        with self._lock:
            return self._runs.get(mission_id)

    def _run(self, run: MissionRun) -> None:
        publisher = self._session.declare_publisher(
            self.keys.mission_event(run.mission.mission_id),
            congestion_control=zenoh.CongestionControl.BLOCK,
            reliability=zenoh.Reliability.RELIABLE)
        try:
            with run.lock:
                run.state, run.updated = M.MissionState.RUNNING, time.time()
            if run.cancel.is_set():
                self._emit(run, publisher, M.Ended(state=M.MissionState.CANCELLED,
                                                   reason=run.reason or "cancelled"))
                return
            loop = PlanningLoop(run.backend, self._executor, self.site, self.registry.cards,
                                on_event=lambda e: self._emit(run, publisher, e),
                                call_timeout_s=self._call_timeout, belief=self.belief,
                                book=self.book, parallel=self._parallel)
            loop.run(run.mission, run.cancel)
        except Exception as exc:  # a planner bug ends this mission, not the service
            log.exception("mission %s crashed", run.mission.mission_id)
            if not run.state.finished:
                self._emit(run, publisher, M.Ended(state=M.MissionState.FAILED,
                                                   reason=f"planner error: {exc}"[:4096]))
        finally:
            self.book.release(run.mission.mission_id)
            publisher.undeclare()
            run.done.set()

    def _emit(self, run: MissionRun, publisher: zenoh.Publisher, body: M.EventBody) -> None:
        if isinstance(body, M.Ended) and body.state == M.MissionState.CANCELLED and run.reason:
            body = body.model_copy(update={"reason": run.reason[:4096]})
        with run.lock:
            event = M.MissionEvent(mission_id=run.mission.mission_id, seq=len(run.events),
                                   event=body)
            run.events.append(event)
            self._track(run, body)
            run.updated = event.stamp
        publisher.put(encode(event), source_info=Stamp(publisher)())  # the observer checks

    def _reports(self) -> dict[str, M.RobotState | None]:
        return {name: entry.state for name, entry in self.registry.robots().items()}

    @staticmethod
    def _track(run: MissionRun, body: M.EventBody) -> None:
        if isinstance(body, M.Waiting):
            run.state, run.reason = M.MissionState.WAITING, body.reason
        elif isinstance(body, M.Dispatched | M.Result) and run.state == M.MissionState.WAITING:
            run.state, run.reason = M.MissionState.RUNNING, ""
        elif isinstance(body, M.Ended):
            run.state, run.reason = body.state, body.reason
            log.info("mission %s %s: %s", run.mission.mission_id, body.state, body.reason)


def backend_factory(default: str, *, allowed: Sequence[str] = (),
                    warm_up: bool = False) -> BackendFactory:
    """The backends a mission may use, fixed by the planner's operator at start: `default` and
    each of `allowed` (specs, backends.py). A mission chooses one by its label or name, never by
    a spec: nothing in a request is parsed as a spec or imported. With `warm_up`, the default
    backend loads its models in the background now (the service answers at once; a first
    mission that needs them waits only for what is left)."""
    from .backends import SpecError, allowed_specs, create_backend_from

    table = allowed_specs([default, *allowed])  # name -> Spec; SpecError at start-up
    default_spec = table[next(iter(table))]

    def make(name: str | None) -> Backend:
        spec = default_spec if not name else table.get(name)
        if spec is None:
            raise BackendUnavailable(f"backend {name!r} is not allowed on this planner; "
                                     f"allowed: {', '.join(table)}")
        try:
            return create_backend_from(spec)
        except SpecError as exc:
            raise BackendUnavailable(str(exc)) from exc

    first = make(None)  # fail at start-up, not at the first mission, when it cannot be built
    hook = getattr(first, "warm_up", None)
    if warm_up and callable(hook):
        threading.Thread(target=_warm, args=(default, hook), name="warm-up", daemon=True).start()
    return make


def _warm(name: str, hook: Callable[[], None]) -> None:
    t0 = time.perf_counter()
    try:
        hook()
        log.info("backend %s warmed up in %.1f s", name, time.perf_counter() - t0)
    except Exception as exc:  # the first mission will meet (and report) the same problem
        log.warning("backend %s could not warm up: %s", name, exc)


def serve_planner(session: zenoh.Session, namespace: str, site: Site, backends: BackendFactory,
                  stop: threading.Event, **options) -> None:
    """Registry + mission service until `stop` is set; options go to MissionService."""
    keys = Keys(namespace)
    with FleetRegistry(session, keys) as registry, \
            MissionService(session, keys, site, registry, backends, **options):
        log.info("planner ready on %s: site %s, %d workspaces, %d objects", namespace,
                 site.name, len(site.workspaces), len(site.objects))
        stop.wait()

