"""Queryable servers and entity lifetimes for every role (planner, agent, sim world, observer,
registry): what each used to write for itself.

`Entities` holds the zenoh entities a role declared (queryables, subscribers, publishers,
tokens) and undeclares them newest first, once, tolerating a session already closed.

`QueryServer` (an `Entities`) serves one handler per key expression:
- `serve(key, handler)`: zenoh's own FIFO channel handler, drained by one thread per key
  (`for query in queryable`, as zenoh-python's z_queryable does); a handler may block without
  holding up the other keys, queries on one key are handled in order, the channel is bounded
  (`capacity`) so a flood waits in zenoh rather than growing our memory.
- `serve(key, handler, inline=True)`: the handler runs on zenoh's callback thread: no hand-off
  at all, for handlers that never block (decode, check, reply or pass on to a worker).
A handler that raises answers its query with an `internal` ErrorReply; the server goes on.
Closing undeclares the queryables (their channels close, so each thread's loop ends) and joins
the threads.

`InboxWorker`: zenoh callbacks only enqueue, one worker thread owns the state (the registry,
a standby's replica): the thread, the inbox and the entities' lifetimes, started and closed in
one order.

Reply helpers answer and finalise a query; a querier that went away is not our failure.
"""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable

import zenoh
from pydantic import BaseModel

from protocol.codec import DEFAULT_MAX_BYTES, DecodeError, decode, encode
from protocol.messages import ErrorCode, ErrorReply

log = logging.getLogger(__name__)

Handler = Callable[[zenoh.Query], None]
_JOIN_S = 5.0


def payload(query: zenoh.Query) -> bytes:
    return query.payload.to_bytes() if query.payload is not None else b""


def decode_query[T: BaseModel](query: zenoh.Query, model: type[T],
                               max_bytes: int = DEFAULT_MAX_BYTES) -> T:
    """The query's payload as `model`; raises protocol.codec.DecodeError."""
    return decode(payload(query), model, max_bytes=max_bytes)


def read_query[T: BaseModel](query: zenoh.Query, model: type[T], *, empty: T | None = None,
                             final: bool = True) -> T | None:
    """The query's payload as `model` (`empty` for a query without one, where that is allowed),
    or None once the decode error was answered with an ErrorReply naming the field."""
    if empty is not None and not query.payload:
        return empty
    try:
        return decode_query(query, model)
    except DecodeError as exc:
        refuse(query, ErrorCode.DECODE_ERROR, str(exc), exc.field, final=final)
        return None


def reply(query: zenoh.Query, key: str, model: BaseModel, *, final: bool = True) -> None:
    """Answer; `final` also finalises the query (the querier's get ends). A wildcard query that
    gets one reply per match passes final=False and is finalised by its server."""
    try:
        query.reply(key, encode(model))
    except zenoh.ZError as exc:
        log.info("could not reply on %s: %s", key, exc)
    finally:
        if final:
            query.drop()


def refuse(query: zenoh.Query, code: ErrorCode, message: str, field_name: str | None = None,
           *, final: bool = True) -> None:
    """Answer with an ErrorReply (the querier reads it from `reply.err`)."""
    try:
        query.reply_err(encode(ErrorReply(code=code, message=message[:4000], field=field_name)))
    except zenoh.ZError as exc:
        log.info("could not send an error reply: %s", exc)
    finally:
        if final:
            query.drop()


def _handle(handler: Handler, query: zenoh.Query, finalize: bool) -> None:
    try:
        handler(query)
    except Exception as exc:  # a handler bug answers its query, never ends the server
        log.exception("query on %s failed", query.key_expr)
        refuse(query, ErrorCode.INTERNAL, f"{type(exc).__name__}: {exc}", final=True)
    finally:
        if finalize:
            query.drop()


class Entities:
    """Declared zenoh entities, undeclared newest first on close (thread-safe, idempotent)."""

    def __init__(self) -> None:
        self._items: list = []
        self._lock = threading.Lock()

    def add[E](self, entity: E) -> E:
        with self._lock:
            self._items.append(entity)
        return entity

    def __contains__(self, entity: object) -> bool:
        with self._lock:
            return any(e is entity for e in self._items)

    def close(self) -> None:
        with self._lock:
            items, self._items = self._items, []
        for entity in reversed(items):
            try:
                entity.undeclare()
            except zenoh.ZError as exc:  # the session may already be closed
                log.debug("undeclare failed: %s", exc)

    def __enter__(self) -> Entities:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class InboxWorker:
    """Subclasses set `thread_name`, declare their entities in `_declare` (callbacks put tuples
    in `self._inbox`) and drain the inbox in `_run` until it yields None."""

    thread_name = "worker"

    def __init__(self) -> None:
        self._inbox: queue.SimpleQueue[tuple | None] = queue.SimpleQueue()
        self._entities = Entities()
        self._thread: threading.Thread | None = None

    def _declare(self) -> None:
        raise NotImplementedError

    def _run(self) -> None:
        raise NotImplementedError

    def start(self):
        self._thread = threading.Thread(target=self._run, name=self.thread_name, daemon=True)
        self._thread.start()
        self._declare()
        return self

    def close(self) -> None:
        """Undeclare, then let the worker finish what is already in its inbox."""
        self._entities.close()
        self._inbox.put(None)
        if self._thread is not None:
            self._thread.join(5.0)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()


class QueryServer(Entities):
    """Queryables of one role on one session; use as a context manager or call close()."""

    def __init__(self, session: zenoh.Session, name: str = "serve", *,
                 capacity: int = 256) -> None:
        super().__init__()
        self._session = session
        self._name = name
        self._capacity = capacity
        self._threads: list[threading.Thread] = []

    def serve(self, key: str, handler: Handler, *, inline: bool = False, finalize: bool = True,
              complete: bool = True) -> zenoh.Queryable:
        """`finalize`: the query ends when the handler returns; False for a handler that hands
        the query on (to a worker that replies later with `final=True`)."""
        if inline:
            return self.add(self._session.declare_queryable(
                key, lambda q: _handle(handler, q, finalize), complete=complete))
        queryable = self.add(self._session.declare_queryable(
            key, zenoh.handlers.FifoChannel(self._capacity), complete=complete))
        thread = threading.Thread(target=self._drain, args=(queryable, handler, finalize),
                                  name=f"{self._name}:{key.rsplit('/', 1)[-1]}", daemon=True)
        thread.start()
        self._threads.append(thread)
        return queryable

    @staticmethod
    def _drain(queryable: zenoh.Queryable, handler: Handler, finalize: bool) -> None:
        for query in queryable:  # ends when the queryable is undeclared
            _handle(handler, query, finalize)

    def close(self) -> None:
        super().close()
        for thread in self._threads:
            if thread is not threading.current_thread():
                thread.join(_JOIN_S)
        self._threads.clear()

    def __enter__(self) -> QueryServer:
        return self
