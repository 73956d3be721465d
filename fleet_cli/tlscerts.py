"""The fleet's certificates with openssl: a CA, the router's, one per role and one per robot.

    DIR/ca.crt ca.key           the CA (made once, reused: adding a robot signs with it)
    DIR/router.crt router.key   the router's server certificate; SANs name where clients dial
    DIR/NAME.crt NAME.key       a client certificate, CN = NAME (the ACL subject)

Keys are written mode 0600 in a 0700 folder and never leave it; `check()` is what `fleet up`
runs before starting anything: a missing or unreadable file, an expired certificate, one from
another CA, one whose CN names another role, or a key that does not match its certificate is a
CertError naming the file. deploy/tls/make-certs.sh does the same by hand.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Iterable
from pathlib import Path

from protocol.errors import FleetError

NAME = re.compile(r"^[A-Za-z0-9_.-]+$")
RESERVED = ("ca", "router")
DEFAULT_SANS = ("DNS:localhost", "IP:127.0.0.1")
CA_DAYS = 3650
_CLIENT_EXT = ("basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature\n"
               "extendedKeyUsage=clientAuth\nauthorityKeyIdentifier=keyid\n")
_ROUTER_EXT = ("basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature\n"
               "extendedKeyUsage=serverAuth,clientAuth\nauthorityKeyIdentifier=keyid\n"
               "subjectAltName={sans}\n")


class CertError(FleetError, ValueError):
    """Certificates that cannot be made or used; the message names the file and the fault."""


def _openssl(*args: str, data: bytes | None = None) -> str:
    exe = shutil.which("openssl")
    if exe is None:
        raise CertError("openssl is not installed (apt install openssl)")
    done = subprocess.run([exe, *args], input=data, capture_output=True, timeout=60)
    if done.returncode != 0:
        raise CertError(f"openssl {args[0]} failed: {done.stderr.decode(errors='replace')[:300]}")
    return done.stdout.decode(errors="replace")


def check_name(name: str) -> str:
    if not NAME.match(name) or name in RESERVED:
        raise CertError(f"certificate name {name!r}: use letters, digits, '_', '.' or '-' "
                        f"(and not {' or '.join(RESERVED)})")
    return name


def _newkey(path: Path) -> None:
    _openssl("genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out",
             str(path))
    path.chmod(0o600)


def _sign(out: Path, name: str, cn: str, ext: str, days: int) -> Path:
    crt, key = out / f"{name}.crt", out / f"{name}.key"
    _newkey(key)
    with tempfile.TemporaryDirectory(dir=out) as tmp:
        csr, extfile = Path(tmp) / "req.csr", Path(tmp) / "ext.cnf"
        extfile.write_text(ext)
        _openssl("req", "-new", "-key", str(key), "-subj", f"/CN={cn}", "-out", str(csr))
        _openssl("x509", "-req", "-in", str(csr), "-CA", str(out / "ca.crt"), "-CAkey",
                 str(out / "ca.key"), "-set_serial", "0x" + os.urandom(16).hex(), "-days",
                 str(days), "-sha256", "-extfile", str(extfile), "-out", str(crt))
    crt.chmod(0o644)
    return crt


def make(out: Path, names: Iterable[str], *, sans: Iterable[str] = DEFAULT_SANS,
         days: int = 825) -> list[str]:
    """Make what is missing in `out`; returns one line per file made or kept."""
    names = [check_name(n) for n in dict.fromkeys(names)]
    if not 1 <= days <= CA_DAYS:
        raise CertError(f"days {days}: give 1 to {CA_DAYS}")
    out.mkdir(parents=True, exist_ok=True)
    out.chmod(0o700)
    said: list[str] = []
    if not (out / "ca.crt").is_file():
        _newkey(out / "ca.key")
        _openssl("req", "-x509", "-new", "-key", str(out / "ca.key"), "-subj", "/CN=fleet-ca",
                 "-days", str(CA_DAYS), "-sha256",
                 "-addext", "basicConstraints=critical,CA:TRUE",
                 "-addext", "keyUsage=critical,keyCertSign,cRLSign",
                 "-addext", "subjectKeyIdentifier=hash", "-out", str(out / "ca.crt"))
        (out / "ca.crt").chmod(0o644)
        said.append(f"made {out / 'ca.crt'}")
    elif not (out / "ca.key").is_file():
        raise CertError(f"{out / 'ca.key'} is missing: new certificates need the CA's key")
    todo = [("router", _ROUTER_EXT.format(sans=",".join(sans)))] + \
        [(n, _CLIENT_EXT) for n in names]
    for name, ext in todo:
        if (out / f"{name}.crt").is_file():
            said.append(f"kept {out / f'{name}.crt'}")
        else:
            said.append(f"made {_sign(out, name, name, ext, days)} (CN={name})")
    return said


def common_name(crt: Path) -> str:
    subject = _openssl("x509", "-in", str(crt), "-noout", "-subject", "-nameopt", "multiline")
    found = re.search(r"commonName\s*=\s*(\S+)", subject)
    return found.group(1) if found else ""


def check(certs: Path, names: Iterable[str]) -> None:
    """Every file `fleet up` will hand out is there, valid now, from this CA, for that name."""
    ca = certs / "ca.crt"
    if not ca.is_file():
        raise CertError(f"{ca}: no CA certificate; make the fleet's certificates with "
                        f"`fleet certs {certs} --fleet FLEET.yaml`")
    for name in ("router", *names):
        _check_one(certs, ca, name)


def _check_one(certs: Path, ca: Path, name: str) -> None:
    crt, key = certs / f"{name}.crt", certs / f"{name}.key"
    for path in (crt, key):
        if not path.is_file():
            raise CertError(f"{path} is missing (run `fleet certs {certs} {name}`)")
        if not os.access(path, os.R_OK):
            raise CertError(f"{path} cannot be read by this user")
    if key.stat().st_mode & 0o077:
        raise CertError(f"{key} is readable by others (mode {key.stat().st_mode & 0o777:o}): "
                        f"chmod 600 {key}")
    try:
        _openssl("x509", "-in", str(crt), "-noout", "-checkend", "0")
    except CertError:
        end = _openssl("x509", "-in", str(crt), "-noout", "-enddate").strip()
        raise CertError(f"{crt} has expired ({end}); make a new one: remove it and its key, "
                        f"then `fleet certs {certs} {name}`") from None
    try:
        _openssl("verify", "-CAfile", str(ca), str(crt))
    except CertError:
        raise CertError(f"{crt} is not signed by the fleet's CA {ca}") from None
    cn = common_name(crt)
    if cn != name:
        raise CertError(f"{crt} is the certificate of {cn!r}, not of {name!r}")
    if _public(["pkey", "-in", str(key)]) != _public(["x509", "-in", str(crt), "-noout"]):
        raise CertError(f"{key} is not the key of {crt}")


def _public(args: list[str]) -> str:
    flag = "-pubkey" if args[0] == "x509" else "-pubout"
    return _openssl(*args, flag)
