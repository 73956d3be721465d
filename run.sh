#!/usr/bin/env bash
# One entry point for newcomers and CI: `./run.sh demo`, `./run.sh test [pytest args]`,
# `./run.sh setup`, `./run.sh fleet ARGS...`. Set-up is idempotent: the virtual environment in
# .venv is reused while uv.lock is unchanged (uv checks), and built from scratch otherwise.
set -euo pipefail
cd "$(dirname "$0")"

UV_VERSION=0.13.14

find_python() {
    local candidates=()
    if [ -n "${PYTHON:-}" ]; then
        candidates+=("$PYTHON")  # an override is the only choice: never fall back silently
    else
        candidates+=(python3.12)
        for d in "$HOME"/.pyenv/versions/3.12*/bin/python3.12 /usr/local/bin/python3.12 \
                 /usr/bin/python3.12; do
            [ -x "$d" ] && candidates+=("$d")
        done
    fi
    for c in "${candidates[@]}"; do
        if "$c" -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 12) else 1)' >/dev/null 2>&1; then
            command -v "$c" 2>/dev/null || echo "$c"
            return 0
        fi
    done
    if [ -n "${PYTHON:-}" ]; then
        echo "error: PYTHON=$PYTHON is not a working Python 3.12" >&2
    else
        echo "error: Python 3.12 not found. Install it (python3.12 on PATH) or set PYTHON=/path/to/python3.12" >&2
    fi
    return 1
}

setup() {
    local py
    py=$(find_python) || exit 1
    if [ ! -x .tools/bin/uv ] || [ "$(.tools/bin/uv --version 2>/dev/null | cut -d' ' -f2)" != "$UV_VERSION" ]; then
        echo "setup: installing uv $UV_VERSION into .tools/" >&2
        rm -rf .tools
        "$py" -m venv .tools
        .tools/bin/python -m pip install -q "uv==$UV_VERSION"
    fi
    # --frozen: install exactly what uv.lock says; fast no-op when .venv already matches.
    .tools/bin/uv sync --frozen --all-extras --python "$py" --quiet
}

cmd="${1:-help}"
[ $# -gt 0 ] && shift
case "$cmd" in
    setup) setup ;;
    demo) setup; exec .venv/bin/fleet demo "$@" ;;
    test) setup; exec .venv/bin/python -m pytest "$@" ;;
    fleet) setup; exec .venv/bin/fleet "$@" ;;
    *) echo "usage: ./run.sh {demo|test|setup|fleet} [args...]" >&2; exit 2 ;;
esac
