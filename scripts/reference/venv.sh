#!/usr/bin/env bash
# Creates the Python venv that records the Gymnasium reference traces, idempotently:
#   .venv-reference/ (git-ignored) with exactly scripts/reference/requirements.txt, from PyPI.
# Prints the venv's python on stdout, so callers can do: py="$(scripts/reference/venv.sh)".
# Needs python3.11 (PYTHON overrides it) with the venv module; the pins are for CPython 3.11.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="$root/.venv-reference"
req="$root/scripts/reference/requirements.txt"
stamp="$venv/.requirements.sha256"

say() { echo "reference venv: $*" >&2; }
fail() { say "$*"; exit 1; }

want="$(sha256sum "$req" | cut -d' ' -f1)"
# Tests run in parallel and several ask for the venv at once: one makes it, the others wait.
exec 9>"$root/.venv-reference.lock"
flock 9 || fail "could not lock $root/.venv-reference.lock"
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    echo "$venv/bin/python"
    exit 0
fi

py="${PYTHON:-$(command -v python3.11 || command -v python3 || true)}"
[ -n "$py" ] || fail "no python3 found; install Python 3.11 (or set PYTHON) and rerun"
ver="$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)" \
    || fail "cannot run $py; install Python 3.11 (or set PYTHON to a python3.11) and rerun"
[ "$ver" = "3.11" ] || fail "$py is Python $ver; the pins in $req are for 3.11 (set PYTHON to a python3.11)"

rm -rf "$venv"
"$py" -m venv "$venv" >&2 \
    || fail "could not create $venv with $py -m venv (Debian: apt-get install python3-venv)"
# Wheels only, but for rliable, published as a source distribution alone (pure Python).
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --only-binary=:all: \
    --no-binary=rliable -r "$req" >&2 \
    || fail "pip could not install $req from PyPI into $venv (network or index problem, see above)"
echo "$want" > "$stamp"
echo "$venv/bin/python"
