"""Bad payloads are counted always and logged at a bounded rate.

A fuzzing peer (or one broken robot) can send thousands of bad messages; each receiver keeps a
`BadInput` and reports every rejected payload to it. The first one from a source is logged at
once, then at most one line per `interval_s` per source, saying how many were suppressed.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field

INTERVAL_S = 10.0


@dataclass
class BadInput:
    logger: logging.Logger
    interval_s: float = INTERVAL_S
    total: int = 0
    by_source: dict[str, int] = field(default_factory=dict)
    _last: dict[str, float] = field(default_factory=dict, repr=False)
    _quiet: dict[str, int] = field(default_factory=dict, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def report(self, source: str, message: str) -> None:
        """Count one bad payload from `source` (a key, a robot), logging when the rate allows."""
        now = time.monotonic()
        with self._lock:
            self.total += 1
            self.by_source[source] = self.by_source.get(source, 0) + 1
            last = self._last.get(source)
            if last is not None and now - last < self.interval_s:
                self._quiet[source] = self._quiet.get(source, 0) + 1
                return
            self._last[source] = now
            quiet = self._quiet.pop(source, 0)
            total = self.total
        more = f" (+{quiet} more from it suppressed; {total} bad payloads in all)" if quiet else ""
        self.logger.warning("%s%s", message, more)
