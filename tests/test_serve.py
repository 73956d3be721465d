"""fleet_bus.serve over a real zenoh router (in this process) and two client sessions."""

from __future__ import annotations

import threading

import pytest
from fleetproc import free_port

from fleet_bus.serve import Entities, QueryServer, decode_query, refuse, reply
from fleet_bus.zenoh_config import open_session, settings_from
from protocol.codec import DecodeError, decode, encode
from protocol.messages import Ack, Cancel, ErrorCode, ErrorReply


@pytest.fixture(scope="module")
def bus():
    ep = f"tcp/127.0.0.1:{free_port()}"
    with open_session(settings_from({"mode": "router", "listen": [ep]}, env={})):
        settings = settings_from({"connect": [ep], "connect_timeout_s": 5}, env={})
        with open_session(settings) as server_side, open_session(settings) as client_side:
            yield server_side, client_side


def ask(session, key: str, body=None) -> list:
    return list(session.get(key, payload=encode(body) if body else None, timeout=5))


def matched(session, key: str, want: bool = True) -> bool:
    """Wait (on zenoh's matching listener) until a queryable on `key` is known, or gone."""
    querier = session.declare_querier(key)
    listener = querier.declare_matching_listener()  # first, so no change falls in between
    try:
        if querier.matching_status.matching == want:
            return True
        return any(status.matching == want for status in listener)
    finally:
        listener.undeclare()
        querier.undeclare()


def on_cancel(query) -> None:
    try:
        cancel = decode_query(query, Cancel)
    except DecodeError as exc:
        return refuse(query, ErrorCode.DECODE_ERROR, str(exc), exc.field)
    if cancel.reason == "boom":
        raise RuntimeError("handler bug")
    reply(query, str(query.key_expr), Ack(ok=True, message=cancel.reason))


@pytest.mark.parametrize("inline", [False, True])
def test_a_server_answers_refuses_survives_a_handler_bug_and_withdraws(bus, inline):
    server_side, client_side = bus
    key = f"t/serve/{inline}/cancel"
    with QueryServer(server_side, "t") as server:
        server.serve(key, on_cancel, inline=inline)
        assert matched(client_side, key)
        [ok] = ask(client_side, key, Cancel(reason="fine"))
        assert decode(ok.ok.payload.to_bytes(), Ack).message == "fine"
        [bad] = ask(client_side, key)  # no payload at all
        assert decode(bad.err.payload.to_bytes(), ErrorReply).code == ErrorCode.DECODE_ERROR
        [bug] = ask(client_side, key, Cancel(reason="boom"))
        error = decode(bug.err.payload.to_bytes(), ErrorReply)
        assert error.code == ErrorCode.INTERNAL and "handler bug" in error.message
        [again] = ask(client_side, key, Cancel(reason="still here"))
        assert again.ok is not None
    assert matched(client_side, key, want=False)
    assert ask(client_side, key, Cancel()) == []  # undeclared: nobody answers
    assert not [t for t in threading.enumerate() if t.name.startswith("t:")]  # threads joined


def test_a_blocking_handler_holds_up_only_its_own_key(bus):
    server_side, client_side = bus
    release, entered = threading.Event(), threading.Event()

    def slow(query) -> None:
        entered.set()
        release.wait(10)
        reply(query, str(query.key_expr), Ack(ok=True))

    with QueryServer(server_side, "t2") as server:
        server.serve("t/serve/slow", slow)
        server.serve("t/serve/fast", on_cancel)
        assert matched(client_side, "t/serve/slow") and matched(client_side, "t/serve/fast")
        waiting = threading.Thread(target=ask, args=(client_side, "t/serve/slow"))
        waiting.start()
        assert entered.wait(5)
        [fast] = ask(client_side, "t/serve/fast", Cancel(reason="meanwhile"))
        assert decode(fast.ok.payload.to_bytes(), Ack).message == "meanwhile"
        release.set()
        waiting.join(5)


def test_entities_are_undeclared_newest_first_once():
    undone = []

    class Fake:
        def __init__(self, name):
            self.name = name

        def undeclare(self):
            undone.append(self.name)

    with Entities() as entities:
        a, b = entities.add(Fake("a")), entities.add(Fake("b"))
        assert a in entities and b in entities
    entities.close()
    assert undone == ["b", "a"]
