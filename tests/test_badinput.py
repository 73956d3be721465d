"""Bad payloads are counted always and logged at a bounded rate (fleet_bus.badinput)."""

from __future__ import annotations

import logging

from fleet_bus.badinput import BadInput


def test_a_flood_of_bad_payloads_logs_a_line_per_source_and_counts_them_all(caplog):
    bad = BadInput(logging.getLogger("test.badinput"), interval_s=3600)
    with caplog.at_level(logging.WARNING, logger="test.badinput"):
        for i in range(1000):
            bad.report("ro_a", f"bad state {i}")
        bad.report("ro_b", "bad card")
    assert bad.total == 1001 and bad.by_source == {"ro_a": 1000, "ro_b": 1}
    assert [r.getMessage() for r in caplog.records] == ["bad state 0", "bad card"]


def test_after_the_interval_the_next_line_says_how_many_were_suppressed(caplog):
    bad = BadInput(logging.getLogger("test.badinput"), interval_s=0.0)
    bad._quiet["ro_a"] = 41  # as if 41 came within the last interval
    bad._last["ro_a"] = 0.0
    with caplog.at_level(logging.WARNING, logger="test.badinput"):
        bad.report("ro_a", "bad state")
    assert "+41 more from it suppressed" in caplog.records[-1].getMessage()
