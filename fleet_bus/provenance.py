"""Who sent a sample or a reply, as far as zenoh can tell: the sending session's id (ZenohId).

Zenoh 1.x carries a reply's `replier_id` (filled in by the replying session's zenoh library)
and a sample's `source_info` (filled in by the sender, when it chooses to). Fleet roles stamp
what they publish with `Stamp` (the robot's state and card, the planner's mission events), and
receivers compare `sender()` / `replier()` with the session they trust for that key:

- the registry binds a robot to the session that answered its card query (fleet_bus.registry);
- the observer takes mission events only from the session that serves the mission's status.

What this is worth: a stock zenoh library cannot make a reply look like another session's, and
a sender can only stamp an entity id it has seen. In the secure mode the router's ACL keeps a
robot's keys to its own certificate and lets no robot subscribe, so a second session with that
certificate can neither see nor copy the real robot's ids. A modified zenoh build can write any
id it likes; there the ACL (by certificate) is the only line (deploy/README.md, "Trust model").
"""

from __future__ import annotations

import itertools
import threading

import zenoh


class Stamp:
    """Source info for the puts of one entity (a publisher or queryable): its id, a sequence."""

    def __init__(self, entity: zenoh.Publisher | zenoh.Queryable) -> None:
        self._id = entity.id
        self._sn = itertools.count()
        self._lock = threading.Lock()

    def __call__(self) -> zenoh.SourceInfo:
        with self._lock:
            return zenoh.SourceInfo(self._id, next(self._sn))


def sender(sample: zenoh.Sample) -> str | None:
    """The session id the sample says it came from, None when it was not stamped."""
    info = sample.source_info
    return str(info.source_id.zid) if info is not None else None


def replier(reply: zenoh.Reply) -> str | None:
    """The session id that answered this reply (None for a reply zenoh made itself)."""
    rid = reply.replier_id
    return str(rid.zid) if rid is not None else None


def session_id(session: zenoh.Session) -> str:
    return str(session.zid())


def querier(query: zenoh.Query) -> str | None:
    """The session id a query says it came from (FleetClient stamps submit and cancel)."""
    info = query.source_info
    return str(info.source_id.zid) if info is not None else None
