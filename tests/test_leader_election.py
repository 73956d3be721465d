"""Leader election at start-up, against a real router process: a planner started while another
is up must see it at once, every time (a second active planner is a split brain)."""

from __future__ import annotations

import threading

import pytest
from fleetproc import Fleet, wait_until

from fleet_planner.leader import Leadership
from protocol.keys import Keys


@pytest.fixture
def fleet(tmp_path):
    with Fleet(tmp_path) as f:
        f.router()
        yield f


def test_every_planner_started_after_the_active_one_stands_by_at_once(fleet):
    keys = Keys(fleet.namespace)
    with Leadership(fleet.session(), keys) as first:
        assert first.active
        for _ in range(8):  # the zenoh history quirk answered empty 8 times in 10
            session = fleet.session()
            with Leadership(session, keys) as later:
                assert not later.active, "a later planner declared itself active"
                assert later.leader == first.planner_id
            session.close()


def test_the_standby_takes_over_when_the_active_token_goes_and_not_before(fleet):
    keys = Keys(fleet.namespace)
    active_session = fleet.session()
    active = Leadership(active_session, keys).start()
    standby = Leadership(fleet.session(), keys).start()
    stop, took_over = threading.Event(), threading.Event()
    waiter = threading.Thread(target=lambda: standby.wait_active(stop) and took_over.set())
    waiter.start()
    try:
        assert not took_over.wait(1.0)
        active.close()
        active_session.close()
        assert wait_until(took_over.is_set, 15), "the standby never took over"
        assert standby.active
    finally:
        stop.set()
        waiter.join(10)
        standby.close()
