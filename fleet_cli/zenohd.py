"""`fleet router --program zenohd`: the same router settings, served by Eclipse's `zenohd` binary.

The settings are merged as for the Python router (fleet_bus.zenoh_config) and written as the
JSON5 file zenohd reads (`zenohd -c FILE`); its output is passed through, and once zenohd says
where it can be reached this prints the same `listening on` line as `fleet router`, so
`fleet up` and the tests wait for either the same way. SIGTERM/Ctrl-C stop zenohd.
"""

from __future__ import annotations

import json
import logging
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path

from fleet_bus.zenoh_config import ZenohSettings, build_config
from protocol.errors import FleetError

log = logging.getLogger("fleet.router")
REACHED = "Zenoh can be reached at"
STOP_S = 5.0


def run_zenohd(settings: ZenohSettings, stop, reload=None) -> int:
    """Serve until `stop` (or `reload`, when given) is set; zenohd's exit is an error else."""
    exe = shutil.which("zenohd")
    if exe is None:
        raise FleetError("zenohd is not on PATH (cargo install zenohd --version 1.10.2 --locked)")
    config = json.loads(str(build_config(settings)))  # the whole merged config
    with tempfile.TemporaryDirectory(prefix="zenohd-") as tmp:
        path = Path(tmp) / "zenohd.json5"
        path.write_text(json.dumps(config))
        path.chmod(0o600)
        proc = subprocess.Popen([exe, "-c", str(path)], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, errors="replace")
        try:
            return _follow(proc, settings, stop, reload or threading.Event())
        finally:
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(STOP_S)
                except subprocess.TimeoutExpired:
                    proc.kill()


def _follow(proc: subprocess.Popen, settings: ZenohSettings, stop, reload) -> int:
    def watch_stop() -> None:
        while not (stop.wait(0.05) or reload.is_set()):
            pass
        if proc.poll() is None:
            proc.terminate()

    threading.Thread(target=watch_stop, daemon=True).start()
    assert proc.stdout is not None
    for line in proc.stdout:
        print(line.rstrip(), flush=True)
        if REACHED in line:
            log.info("router (zenohd pid %d) listening on %s", proc.pid,
                     ", ".join(settings.listen_endpoints))
    code = proc.wait()
    if code and not (stop.is_set() or reload.is_set()):
        raise FleetError(f"zenohd exited with {code}")
    return 0
