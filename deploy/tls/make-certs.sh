#!/usr/bin/env bash
# Make the fleet's TLS material with openssl: one certificate authority, the router's server
# certificate and one client certificate per robot or role (CN = the name; the ACL in
# deploy/zenohd-acl.json5 matches subjects by that CN).
#
#   deploy/tls/make-certs.sh OUT_DIR [NAME ...]     (default names: planner observer operator)
#
#   OUT_DIR/ca.crt ca.key          the CA (made once; kept and reused when it exists)
#   OUT_DIR/router.crt router.key  the router (made once), SANs from ROUTER_SANS
#   OUT_DIR/NAME.crt NAME.key      a client certificate per name (an existing one is kept)
#
# Environment: ROUTER_SANS (default "DNS:localhost,IP:127.0.0.1"): every name and address the
# clients use in their tls/HOST:7447 endpoint, e.g. "DNS:fleet-router.lan,IP:10.0.0.2"
# (clients verify it). DAYS (default 825): validity of the certificates.
#
# Adding a robot later: run it again with the same OUT_DIR and the new name; it signs with the
# CA already there. Keys are written mode 600. Never commit OUT_DIR (deploy/tls/.gitignore
# ignores keys and certificates made inside deploy/tls/).
set -euo pipefail

usage() { echo "usage: $0 OUT_DIR [NAME ...]" >&2; exit 2; }
[[ $# -ge 1 && $1 != -* ]] || usage
command -v openssl >/dev/null || { echo "make-certs: openssl is not installed" >&2; exit 1; }

out=$1; shift
names=("$@")
[[ ${#names[@]} -gt 0 ]] || names=(planner observer operator)
sans=${ROUTER_SANS:-DNS:localhost,IP:127.0.0.1}
days=${DAYS:-825}

for name in "${names[@]}"; do
  # The CN becomes an ACL subject and a file name: the characters of a fleet key chunk only.
  [[ $name =~ ^[A-Za-z0-9_.-]+$ ]] || { echo "make-certs: bad name '$name' (letters, digits, _ . -)" >&2; exit 2; }
  [[ $name != ca && $name != router ]] || { echo "make-certs: '$name' is reserved" >&2; exit 2; }
done

umask 077
mkdir -p "$out"
ext=$(mktemp)
trap 'rm -f "$ext" "$out"/*.csr' EXIT

newkey() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

# sign NAME CN EXTENSIONS: a certificate for NAME.key, signed by the CA.
sign() {
  printf '%s\n' "$3" >"$ext"
  openssl req -new -key "$out/$1.key" -subj "/CN=$2" -out "$out/$1.csr"
  openssl x509 -req -in "$out/$1.csr" -CA "$out/ca.crt" -CAkey "$out/ca.key" \
    -set_serial "0x$(openssl rand -hex 16)" -days "$days" -sha256 -extfile "$ext" \
    -out "$out/$1.crt" 2>/dev/null
  chmod 644 "$out/$1.crt"
  echo "made $out/$1.crt (CN=$2)"
}

if [[ ! -f $out/ca.crt ]]; then
  newkey "$out/ca.key"
  openssl req -x509 -new -key "$out/ca.key" -subj "/CN=fleet-ca" -days 3650 -sha256 \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
    -addext "subjectKeyIdentifier=hash" -out "$out/ca.crt"
  chmod 644 "$out/ca.crt"
  echo "made $out/ca.crt"
fi

# rustls (zenoh's TLS) checks the router's name against its SANs only, never the CN.
if [[ ! -f $out/router.crt ]]; then
  newkey "$out/router.key"
  sign router router "basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature
extendedKeyUsage=serverAuth,clientAuth
subjectAltName=$sans
authorityKeyIdentifier=keyid"
fi

for name in "${names[@]}"; do
  if [[ -f $out/$name.crt ]]; then echo "kept $out/$name.crt"; continue; fi
  newkey "$out/$name.key"
  sign "$name" "$name" "basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature
extendedKeyUsage=clientAuth
authorityKeyIdentifier=keyid"
done
