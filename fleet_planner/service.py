"""The planner service: mission submit, status and cancel over zenoh; missions run concurrently.

Keys (DESIGN.md): `NS/mission/submit` (MissionRequest -> MissionAccepted), `NS/mission/*/status`
(StatusQuery -> MissionStatus; a wildcard query gets one reply per mission), `NS/mission/*/cancel`
(Cancel -> Ack) and `NS/site` (Site). Every MissionEvent goes out on `NS/mission/{id}/event`,
reliable and blocking, numbered from 0 per mission, and is kept for status replies (catch-up).

Each mission runs the planning loop (loop.py) in a pool of `max_missions` threads with its own
backend instance, the shared ZenohExecutor, the live registry as its fleet and the service's one
WorldBelief (so missions see each other's effects); more missions wait queued (up to
`max_queued`, then `overloaded`).

Faults (issue 14): missions, events and the belief go to a PlannerStore (durable.py, SQLite WAL)
and `restore()` takes them back at start (an unfinished mission is resumed where its robots
are, or ended "planner restarted"); `NS/planner/info` says who answers, `NS/planner/belief`
serves the belief to a standby (replica.py, leader.py); a robot lost mid-call gets a grace
period (linkloss.py) before its step fails.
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

from fleet_bus.badinput import BadInput
from fleet_bus.provenance import Stamp, querier
from fleet_bus.readiness import declare_ready
from fleet_bus.registry import FleetRegistry
from fleet_bus.serve import QueryServer, read_query, refuse, reply
from fleet_bus.serve import payload as _payload
from protocol import messages as M
from protocol.actions import parse_action
from protocol.codec import DecodeError, decode, encode
from protocol.keys import Keys
from protocol.results import executed_plan
from protocol.site import Site

from .continuity import BeliefKeeper, in_flight, next_step
from .dispatch import ZenohExecutor
from .durable import PlannerStore, StoredMission, restored_world
from .leader import Leadership
from .linkloss import DEFAULT_GRACE_S, LinkLoss
from .loop import Backend, Mission, PlanningLoop, WorldBelief
from .replica import Replica
from .reservations import ReservationBook
from .world import WorldState

log = logging.getLogger(__name__)

BackendFactory = Callable[[str | None], Backend]  # None: the service's default backend


class BackendUnavailable(LookupError):
    """The factory's answer to a backend name it cannot build; the message says why."""


# The server finalises each query when its handler returns (a status query may get several).
_reply = partial(reply, final=False)
_refuse = partial(refuse, final=False)
_read = partial(read_query, final=False)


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
    request: M.MissionRequest | None = None
    resumed: bool = False  # restored unfinished from the store: settle its call in flight first
    submitted_by: str | None = None  # session ids, as stamped on the queries (provenance.py)
    cancelled_by: str | None = None

    def status(self, with_events: bool, planner: str | None = None) -> M.MissionStatus:
        with self.lock:
            return M.MissionStatus(
                mission_id=self.mission.mission_id, task=self.mission.task[:4096],
                state=self.state, reason=self.reason[:4096],
                executed=executed_plan((e.event for e in self.events), signal=False),
                created=self.created, updated=self.updated,
                events=list(self.events) if with_events else [],
                reference_plan=self.mission.reference_plan, request=self.request,
                planner=planner, submitted_by=self.submitted_by, cancelled_by=self.cancelled_by)


class MissionService:
    """Use as a context manager on an open session, with a started registry."""

    def __init__(self, session: zenoh.Session, keys: Keys, site: Site, registry: FleetRegistry,
                 backends: BackendFactory, *, max_missions: int = 4, max_queued: int = 64,
                 call_timeout_s: float = 60.0, keep: int = 1000,
                 executor: ZenohExecutor | None = None, store: PlannerStore | None = None,
                 planner_id: str = "planner", link_grace_s: float = DEFAULT_GRACE_S,
                 ready: threading.Event | None = None, sequential: bool = False,
                 wait_timeout_s: float = 300.0) -> None:
        self.keys = keys
        self.store = store  # None: nothing survives a restart
        self.planner_id = planner_id
        self.ready = ready or threading.Event()  # set once the backend can plan
        self.started = time.time()
        self.restored = 0
        self._restore_done = threading.Event()  # "ready" in PlannerInfo waits for it too
        self.bad_input = BadInput(log)  # bad payloads: counted, logged at a bounded rate
        self._link_loss = LinkLoss(session, keys, registry, grace_s=link_grace_s)
        self.site = site
        self.registry = registry
        self._session = session
        self._backends = backends
        self._executor = executor or ZenohExecutor(session, keys, registry,
                                                   link_loss=self._link_loss)
        self._max_missions = max_missions
        self._max_queued = max_queued
        self._call_timeout = call_timeout_s
        self._keep = keep
        self._runs: dict[str, MissionRun] = {}
        # One belief for all missions: the second mission starts where the first left things.
        self.belief = WorldBelief(restored_world(WorldState.build(site, []),
                                                 store.belief() if store else None),
                                  reports=self._reports)  # the robots' own reports win
        # Missions hold the robots and objects of their plan; others wait (reservations.py).
        self.book = ReservationBook(timeout_s=wait_timeout_s)
        self._parallel = not sequential  # plan backends run independent steps at once
        self._keeper = BeliefKeeper(session, keys.planner_belief(), store,
                                    lambda: self.belief.snapshot(self.registry.cards()))
        self._lock = threading.Lock()
        self._pool = ThreadPoolExecutor(max_workers=max_missions, thread_name_prefix="mission")
        self._server = QueryServer(session, "planner")

    # lifecycle

    def start(self) -> MissionService:
        for key, handler in ((self.keys.mission_submit(), self._on_submit),
                             (self.keys.any_mission_status(), self._on_status),
                             (self.keys.any_mission_cancel(), self._on_cancel),
                             (self.keys.any_mission_answer(), self._on_answer),
                             (self.keys.site(), self._on_site),
                             (self.keys.planner_info(), self._on_info),
                             (self.keys.planner_belief(), self._on_belief)):
            self._server.serve(key, handler)
        self._keeper.start()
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
        self._keeper.close()
        self._server.close()

    def __enter__(self) -> MissionService:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # queries

    def _on_site(self, query: zenoh.Query) -> None:
        _reply(query, self.keys.site(), self.site)

    def _on_info(self, query: zenoh.Query) -> None:
        with self._lock:
            runs = list(self._runs.values())
        _reply(query, self.keys.planner_info(), M.PlannerInfo(
            planner=self.planner_id, ready=self.ready.is_set() and self._restore_done.is_set(),
            missions=len(runs),
            running=sum(not r.done.is_set() for r in runs), started=self.started,
            restored=self.restored))

    def _on_belief(self, query: zenoh.Query) -> None:
        _reply(query, self.keys.planner_belief(), self._keeper.snapshot())

    def _on_submit(self, query: zenoh.Query) -> None:
        try:
            request = decode(_payload(query), M.MissionRequest)
        except DecodeError as exc:
            self.bad_input.report("submit", f"planner: bad mission request dropped: {exc}")
            return _refuse(query, M.ErrorCode.DECODE_ERROR, str(exc), exc.field)
        try:
            run = self.submit(request, submitted_by=querier(query) or "unstamped")
        except BackendUnavailable as exc:
            return _refuse(query, M.ErrorCode.BAD_REQUEST, str(exc), "d.backend")
        except OverflowError as exc:
            return _refuse(query, M.ErrorCode.OVERLOADED, str(exc))
        log.info("mission %s submitted by session %s", run.mission.mission_id, run.submitted_by)
        _reply(query, self.keys.mission_submit(),
               M.MissionAccepted(mission_id=run.mission.mission_id, queued_at=run.created))

    def _on_status(self, query: zenoh.Query) -> None:
        if (ask := _read(query, M.StatusQuery, empty=M.StatusQuery())) is None:
            return
        runs = self._matching(query)
        if runs is None:
            return _refuse(query, M.ErrorCode.NOT_FOUND, f"no mission {query.key_expr}")
        for run in runs:
            _reply(query, self.keys.mission_status(run.mission.mission_id),
                   run.status(ask.with_events, self.planner_id))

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
        if (order := _read(query, M.Cancel, empty=M.Cancel())) is None:
            return
        run = self._run_for(query)
        if run is None:
            return _refuse(query, M.ErrorCode.NOT_FOUND, f"no mission {query.key_expr}")
        key = self.keys.mission_cancel(run.mission.mission_id)
        if run.done.is_set():
            return _reply(query, key, M.Ack(ok=False, message=f"already {run.state}"))
        run.cancelled_by = querier(query) or "unstamped"
        run.reason = f"{order.reason} (by session {run.cancelled_by})"
        log.info("mission %s cancelled by session %s", run.mission.mission_id, run.cancelled_by)
        run.cancel.set()
        _reply(query, key, M.Ack(ok=True, message=f"cancelling {run.mission.mission_id}"))

    def _run_for(self, query: zenoh.Query) -> MissionRun | None:
        """The mission a concrete NS/mission/{id}/... key names, if this planner knows it."""
        parsed = self.keys.parse_mission_key(str(query.key_expr))
        with self._lock:
            return self._runs.get(parsed[0]) if parsed else None

    def _on_answer(self, query: zenoh.Query) -> None:
        """The operator's choice for a mission's question: the backend re-targets its goals."""
        if (answer := _read(query, M.Answer)) is None:
            return
        run = self._run_for(query)
        if run is None:
            return _refuse(query, M.ErrorCode.NOT_FOUND, f"no mission {query.key_expr}")
        key = self.keys.mission_answer(run.mission.mission_id)
        take = getattr(run.backend, "answer", None)
        if run.done.is_set() or take is None:
            why = f"already {run.state}" if run.done.is_set() else "its backend asks nothing"
            return _reply(query, key, M.Ack(ok=False, message=why))
        message = take(answer.choice)
        _reply(query, key, M.Ack(ok=not message.startswith("no "), message=message))

    # missions

    def submit(self, request: M.MissionRequest, *, submitted_by: str | None = None) -> MissionRun:
        try:
            backend = self._backends(request.backend)
        except BackendUnavailable:
            raise
        except Exception as exc:  # a backend that fails to build is the request's problem
            raise BackendUnavailable(f"backend {request.backend or 'default'}: {exc}") from exc
        mission = Mission(task=request.task, goals=list(request.goals),
                          requester=request.requester, max_steps=request.max_steps,
                          reference_plan=request.reference_plan)
        run = MissionRun(mission, backend, request=request)
        run.submitted_by = submitted_by
        with self._lock:
            waiting = sum(r.state == M.MissionState.QUEUED for r in self._runs.values())
            if waiting >= self._max_queued:
                raise OverflowError(f"{waiting} missions are queued already; try later")
            self._runs[mission.mission_id] = run
            self._forget_old()
        if self.store is not None:
            self.store.add_mission(mission.mission_id, request, run.created)
        # The request is the first event: a standby that follows the events can resume it.
        self._emit_once(run, M.Accepted(request=request, submitted_by=submitted_by))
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

    # restart and takeover

    def restore(self, *, resume: bool = True) -> int:
        """Take back the missions in the store: finished ones as history; an unfinished one is
        resumed where its robots are (its call in flight settled first), or, with `resume` off
        or its backend gone, ended with the reason "planner restarted"."""
        stored = self.store.missions() if self.store is not None else []
        for record in stored:
            run = self._restored_run(record)
            with self._lock:
                self._runs[record.mission_id] = run
            if run.done.is_set():
                continue
            run.resumed = resume and run.backend is not None
            self._pool.submit(self._run if run.resumed else self._end_restarted, run)
            log.info("mission %s %s after the restart", record.mission_id,
                     "resumed" if run.resumed else "ended")
        self.restored = len(stored)
        self._restore_done.set()
        return len(stored)

    def _restored_run(self, record: StoredMission) -> MissionRun:
        req, finished = record.request, record.state.finished
        mission = Mission(task=req.task if req else "", goals=list(req.goals) if req else [],
                          mission_id=record.mission_id, requester=req.requester if req else None,
                          max_steps=req.max_steps if req else 40,
                          reference_plan=req.reference_plan if req else None)
        mission.first_step = next_step(record.events)
        backend = None
        if not finished and req is not None:
            try:
                backend = self._backends(req.backend)
            except Exception as exc:  # that backend is no longer allowed here, say
                log.warning("mission %s cannot resume: %s", record.mission_id, exc)
        run = MissionRun(mission, backend, events=list(record.events), created=record.created,
                         request=req, state=record.state if finished else M.MissionState.QUEUED,
                         reason=record.reason)
        if finished:
            run.done.set()
        return run

    def _end_restarted(self, run: MissionRun) -> None:
        try:
            self._emit_once(run, M.Ended(state=M.MissionState.FAILED, reason="planner restarted"))
        finally:
            run.done.set()

    def _emit_once(self, run: MissionRun, body: M.EventBody) -> None:
        """One event outside a mission's run (its own publisher for the while)."""
        publisher = self._session.declare_publisher(self.keys.mission_event(run.mission.mission_id))
        try:
            self._emit(run, publisher, body)
        finally:
            publisher.undeclare()

    def _settle_in_flight(self, run: MissionRun, emit: Callable[[M.EventBody], None]) -> None:
        """A call that was out when the planner died: ask its robot what became of it, record
        the real outcome, and advance the belief if it ran."""
        used = {e.event.call.robot for e in run.events if isinstance(e.event, M.Dispatched)}
        if not self.registry.wait_for(lambda r: used <= set(r), self._link_loss.grace_s):
            log.warning("mission %s resumes without %s", run.mission.mission_id,
                        ", ".join(sorted(used - set(self.registry.robots()))))
        pending = in_flight(run.events)
        if pending is None:
            return
        step, call, action = pending
        deadline = time.monotonic() + call.timeout_s + self._link_loss.grace_s
        answer = self._link_loss.recover(call, deadline, run.cancel)
        if isinstance(answer, str):
            answer = M.SkillResult(call_id=call.call_id, ok=False,
                                   code=M.SkillErrorCode.ROBOT_LOST,
                                   message=f"{call.robot}: {answer}"[:4096])
        emit(M.Result(step=step, result=answer))
        if answer.ok and action:
            self.belief.record(parse_action(action))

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
            if run.resumed:
                self._settle_in_flight(run, lambda e: self._emit(run, publisher, e))
            loop = PlanningLoop(run.backend, self._executor, self.site, self.registry.cards,
                                on_event=lambda e: self._emit(run, publisher, e),
                                call_timeout_s=self._call_timeout, belief=self.belief,
                                book=self.book, parallel=self._parallel,
                                rejoin_s=self._link_loss.grace_s)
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
        if self.store is not None:
            self.store.add_event(event)
        self._keeper.touch()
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


def backend_factory(default: str, *, allowed: Sequence[str] = (), warm_up: bool = False,
                    warmed: threading.Event | None = None) -> BackendFactory:
    """The backends a mission may use, fixed by the planner's operator at start: `default` and
    each of `allowed` (specs, backends.py). A mission chooses one by its label or name, never by
    a spec: nothing in a request is parsed as a spec or imported. With `warm_up`, the default
    backend loads its models in the background now (the service answers at once; a first
    mission that needs them waits only for what is left). `warmed` is set once the default
    backend can plan without loading anything (at once without a warm-up)."""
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
    warmed = warmed if warmed is not None else threading.Event()
    if warm_up and callable(hook):
        threading.Thread(target=_warm, args=(default, hook, warmed), name="warm-up",
                         daemon=True).start()
    else:
        warmed.set()
    return make


def _warm(name: str, hook: Callable[[], None], warmed: threading.Event) -> None:
    t0 = time.perf_counter()
    try:
        hook()
        log.info("backend %s warmed up in %.1f s", name, time.perf_counter() - t0)
    except Exception as exc:  # the first mission will meet (and report) the same problem
        log.warning("backend %s could not warm up: %s", name, exc)
    finally:
        warmed.set()


def serve_planner(session: zenoh.Session, namespace: str, site: Site, backends: BackendFactory,
                  stop: threading.Event, *, db: str | None = None, resume: bool = True,
                  ready: threading.Event | None = None, **options) -> None:
    """Registry, leadership and, while active, the mission service until `stop` is set.

    A planner that finds an older one up stands by, copying what it publishes into its store
    (replica.py), and takes over when that one's token goes. Active, it restores the store's
    missions and belief, then declares `NS/planner/ready/{id}` once `ready` (the backend's
    warm-up) is set. Options go to MissionService."""
    keys = Keys(namespace)
    store = PlannerStore(db or ":memory:")
    try:
        with FleetRegistry(session, keys) as registry, Leadership(session, keys) as lead:
            if not lead.active and not _stand_by(session, keys, store, lead, stop):
                return
            with MissionService(session, keys, site, registry, backends, store=store,
                                planner_id=lead.planner_id, ready=ready, **options) as service:
                restored = service.restore(resume=resume)
                _announce_ready(session, keys, service, site, restored, stop)
    finally:
        store.close()


def _stand_by(session: zenoh.Session, keys: Keys, store: PlannerStore, lead: Leadership,
              stop: threading.Event) -> bool:
    """Follow the active planner until this one takes over (True) or stops (False)."""
    log.info("planner %s standing by: %s is active", lead.planner_id, lead.leader)
    with Replica(session, keys, store) as replica:
        if not lead.wait_active(stop):
            return False
    log.warning("planner %s taking over (%d event(s) copied from the active planner)",
                lead.planner_id, replica.events)
    return True


def _announce_ready(session: zenoh.Session, keys: Keys, service: MissionService, site: Site,
                    restored: int, stop: threading.Event) -> None:
    """Once the backend can plan: the readiness token and the log line; then serve."""
    if not service.ready.is_set():
        log.info("planner %s active, warming the backend up before it says ready",
                 service.planner_id)
    while not service.ready.wait(0.2):
        if stop.is_set():
            return
    with declare_ready(session, keys, "planner", service.planner_id):
        log.info("planner ready on %s (%s): site %s, %d workspaces, %d objects, %d mission(s) "
                 "restored", keys.namespace, service.planner_id, site.name, len(site.workspaces),
                 len(site.objects), restored)
        stop.wait()
