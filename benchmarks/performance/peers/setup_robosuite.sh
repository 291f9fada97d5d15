#!/usr/bin/env bash
# Create .venv-robosuite: an isolated venv holding robosuite 1.5.x and the
# older mujoco it needs (robosuite 1.5 asserts on joint types under mujoco 4.x).
# Idempotent: does nothing if the venv already imports robosuite.
# On failure prints "robosuite peer unavailable: <reason>" to stderr, exits 3.
set -u

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
VENV="$ROOT/.venv-robosuite"
PY="$VENV/bin/python"
LOG="$(mktemp)"
trap 'rm -f "$LOG"' EXIT

fail() {
    echo "robosuite peer unavailable: $1" >&2
    exit 3
}

works() {
    [ -x "$PY" ] && "$PY" -c 'import robosuite, mujoco' >/dev/null 2>&1
}

works && exit 0

[ -x "$PY" ] || python3 -m venv "$VENV" >"$LOG" 2>&1 \
    || fail "cannot create venv ($(tail -n 1 "$LOG"))"

"$PY" -m pip install -q "robosuite>=1.5,<1.6" "mujoco==3.3.2" >"$LOG" 2>&1 \
    || fail "pip install failed ($(grep -m 1 -i error "$LOG" || tail -n 1 "$LOG"))"

works || fail "robosuite does not import after install"
