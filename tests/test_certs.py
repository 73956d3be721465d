"""`fleet certs` and the secure `fleet up`'s certificate check, with real openssl and processes.

A fleet file with a `security:` section starts nothing unless every certificate it hands out is
there, valid now, signed by the fleet's CA, made for that role or robot, with its own key kept
private: each fault below is a clear error naming the file, and no child process starts.
"""

from __future__ import annotations

import re
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from fleetproc import ROOT, child_env

from fleet_cli.tlscerts import CertError, check, common_name, make

pytestmark = pytest.mark.skipif(shutil.which("openssl") is None, reason="openssl is not installed")

ROBOTS = ("ro_dog1", "ro_arm1")


def fleet(*args: str, timeout: float = 90) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fleet_cli", *args], cwd=ROOT, env=child_env(),
                          capture_output=True, text=True, timeout=timeout)


def _fleet_file(tmp: Path, certs: Path) -> Path:
    spec = {"namespace": "test/certs", "security": {"certs": str(certs)},
            "observer": {"db": str(tmp / "fleet.db")},
            "planner": {"site": "office", "warm_up": False},
            "agents": [str(ROOT / "deploy" / "robots" / f"{r}.yaml") for r in ROBOTS]}
    path = tmp / "fleet.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> Path:
    """A complete certificate folder made by `fleet certs DIR --fleet FILE`."""
    tmp = tmp_path_factory.mktemp("good")
    certs = tmp / "certs"
    done = fleet("certs", str(certs), "--fleet", str(_fleet_file(tmp, certs)))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "valid for: planner, observer, operator, sim, ro_dog1, ro_arm1" in done.stdout
    return certs


def test_fleet_certs_makes_private_keys_and_reuses_its_ca(good, tmp_path):
    assert stat.S_IMODE(good.stat().st_mode) == 0o700
    for name in ("ca", "router", "planner", "observer", "operator", "sim", *ROBOTS):
        assert stat.S_IMODE((good / f"{name}.key").stat().st_mode) == 0o600, name
        assert common_name(good / f"{name}.crt") == ("fleet-ca" if name == "ca" else name)
    certs = tmp_path / "certs"
    shutil.copytree(good, certs)
    ca = (certs / "ca.crt").read_bytes()
    done = fleet("certs", str(certs), "ro_new")  # a robot added later
    assert done.returncode == 0, done.stderr
    assert "kept" in done.stdout and f"made {certs / 'ro_new.crt'}" in done.stdout
    assert (certs / "ca.crt").read_bytes() == ca
    check(certs, ["ro_new", "planner"])  # signed by the same CA
    bad = fleet("certs", str(certs), "../escape")
    assert bad.returncode == 2 and "certificate name '../escape'" in bad.stderr


def _resign(certs: Path, name: str, *, days: int = 1, cn: str | None = None,
            ca: Path | None = None) -> None:
    """Replace name's certificate (same key) by one with these properties."""
    ca = ca or certs
    csr = certs / f"{name}.csr"
    subprocess.run(["openssl", "req", "-new", "-key", str(certs / f"{name}.key"), "-subj",
                    f"/CN={cn or name}", "-out", str(csr)], check=True, capture_output=True)
    subprocess.run(["openssl", "x509", "-req", "-in", str(csr), "-CA", str(ca / "ca.crt"),
                    "-CAkey", str(ca / "ca.key"), "-set_serial", "0x42", "-days", str(days),
                    "-out", str(certs / f"{name}.crt")], check=True, capture_output=True)
    csr.unlink()


def _expired(certs: Path, tmp: Path) -> None:
    _resign(certs, "planner", days=-1)


def _other_ca(certs: Path, tmp: Path) -> None:
    make(tmp / "rogue", ["ro_dog1"])
    _resign(certs, "ro_dog1", ca=tmp / "rogue")


def _wrong_role(certs: Path, tmp: Path) -> None:
    _resign(certs, "observer", cn="operator")


def _missing_key(certs: Path, tmp: Path) -> None:
    (certs / "ro_arm1.key").unlink()


def _open_key(certs: Path, tmp: Path) -> None:
    (certs / "sim.key").chmod(0o644)


def _foreign_key(certs: Path, tmp: Path) -> None:
    shutil.copy(certs / "observer.key", certs / "operator.key")


@pytest.mark.parametrize(("breakage", "message"), [
    (_expired, r"planner\.crt has expired"),
    (_other_ca, r"ro_dog1\.crt is not signed by the fleet's CA"),
    (_wrong_role, r"observer\.crt is the certificate of 'operator', not of 'observer'"),
    (_missing_key, r"ro_arm1\.key is missing"),
    (_open_key, r"sim\.key is readable by others .*chmod 600"),
    (_foreign_key, r"operator\.key is not the key of .*operator\.crt"),
], ids=["expired", "wrong CA", "wrong role", "missing key", "key readable by others",
        "key of another"])
def test_bad_certificates_start_nothing(good, tmp_path, breakage, message):
    certs = tmp_path / "certs"
    shutil.copytree(good, certs)
    breakage(certs, tmp_path)
    with pytest.raises(CertError, match=message):
        check(certs, ["planner", "observer", "operator", "sim", *ROBOTS])
    logs = tmp_path / "logs"
    done = fleet("up", str(_fleet_file(tmp_path, certs)), "--logs", str(logs))
    assert done.returncode == 2, done.stdout + done.stderr
    assert "CertError" in done.stderr
    assert re.search(message, done.stderr.replace("\n", "")), done.stderr
    assert not list(logs.glob("*.log")), "a child was started"


def test_a_secure_fleet_file_refuses_plain_listeners_and_shared_agents(tmp_path):
    from fleet_cli.supervisor import FleetFileError, load_fleet_file

    path = tmp_path / "fleet.yaml"
    path.write_text(yaml.safe_dump({"security": {"certs": "c"},
                                    "router": {"listen": ["tcp/127.0.0.1:7447"]}}))
    with pytest.raises(FleetFileError, match="router.listen .*tls/HOST:PORT only"):
        load_fleet_file(path)
    path.write_text(yaml.safe_dump({"security": {"certs": "c"}, "agents": [["a.yaml", "b.yaml"]]}))
    with pytest.raises(FleetFileError, match="its own entry"):
        load_fleet_file(path)
    path.write_text(yaml.safe_dump({"security": {"certs": "c"}}))
    assert load_fleet_file(path).router.listen == ["tls/127.0.0.1:7447"]  # the default, in TLS
