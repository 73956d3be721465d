"""Observer ingest: mission events per second into SQLite with zero loss.

A `fleet router` and a `fleet observer` process. This process publishes `--events` MissionEvents
(Planned/Dispatched/Result triples over `--missions` missions, reliable and blocking, as the
planner does) and times until the observer's database holds every one of them. Baseline, in the
same run: the same events through the same router to a bare subscriber in a second session here
that only counts them. Zero loss is checked (every (mission, seq) stored exactly once).

    .venv/bin/python bench/bench_observer.py [--events 20000 --missions 20]
"""

from __future__ import annotations

import argparse
import sqlite3
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import zenoh  # noqa: E402
from fleetproc import Fleet, wait_until  # noqa: E402

from protocol import messages as M  # noqa: E402
from protocol.codec import encode  # noqa: E402
from protocol.keys import Keys  # noqa: E402


def payloads(n: int, missions: int) -> list[tuple[str, bytes]]:
    out = []
    for i in range(n):
        mid, seq = f"m{i % missions}", i // missions
        step = seq // 3
        call = M.ToolCall(call_id=f"{mid}-{step}", robot="ro_dog1", skill="moveto",
                          args=["none", f"position#{step % 9 + 1}"])
        body = (M.Planned(step=step, action=f"ro_dog1.moveto(none, position#{step % 9 + 1})"),
                M.Dispatched(step=step, call=call),
                M.Result(step=step, result=M.SkillResult(call_id=call.call_id, ok=True,
                                                         duration_s=0.1)))[seq % 3]
        out.append((mid, encode(M.MissionEvent(mission_id=mid, seq=seq, event=body))))
    return out


def publish(session, keys: Keys, events: list[tuple[str, bytes]]) -> float:
    pubs = {mid: session.declare_publisher(keys.mission_event(mid),
                                           congestion_control=zenoh.CongestionControl.BLOCK,
                                           reliability=zenoh.Reliability.RELIABLE)
            for mid in {m for m, _ in events}}
    time.sleep(0.5)  # let the declarations reach the router
    t0 = time.monotonic()
    for mid, data in events:
        pubs[mid].put(data)
    for p in pubs.values():
        p.undeclare()
    return t0


def baseline(fleet: Fleet, events: list[tuple[str, bytes]]) -> float:
    keys = Keys(f"{fleet.namespace}-raw")
    count, done = [0], threading.Event()

    def take(_sample) -> None:
        count[0] += 1
        if count[0] == len(events):
            done.set()

    listener = fleet.session()
    with listener.declare_subscriber(keys.any_mission_event(), take):
        time.sleep(0.5)
        t0 = publish(fleet.session(), keys, events)
        assert done.wait(120), f"raw subscriber got {count[0]}/{len(events)}"
        return len(events) / (time.monotonic() - t0)


def stored(db: Path) -> int:
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
            return conn.execute("SELECT count(*) FROM events").fetchone()[0]
    except sqlite3.Error:
        return 0


def observed(fleet: Fleet, events: list[tuple[str, bytes]], db: Path) -> float:
    fleet.observer(db)
    t0 = publish(fleet.session(), Keys(fleet.namespace), events)
    assert wait_until(lambda: stored(db) >= len(events), 300, step=0.01), stored(db)
    rate = len(events) / (time.monotonic() - t0)
    with sqlite3.connect(db) as conn:
        distinct = conn.execute("SELECT count(DISTINCT mission_id || ':' || seq) FROM events"
                                ).fetchone()[0]
    assert distinct == len(events) == stored(db), "events lost or stored twice"
    return rate


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--events", type=int, default=20000)
    ap.add_argument("--missions", type=int, default=20)
    args = ap.parse_args()
    events = payloads(args.events, args.missions)
    with tempfile.TemporaryDirectory() as tmp, Fleet(Path(tmp)) as fleet:
        fleet.router()
        raw = baseline(fleet, events)
        obs = observed(fleet, events, Path(tmp) / "bench.db")
    print(f"bare subscriber : {raw:10.0f} events/s ({args.events} events)")
    print(f"observer -> SQLite: {obs:8.0f} events/s, zero loss ({args.events} stored, "
          f"{args.missions} missions)")
    print(f"ratio observer/bare: {obs / raw:.2f}")


if __name__ == "__main__":
    main()
