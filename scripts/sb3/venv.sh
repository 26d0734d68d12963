#!/usr/bin/env bash
# Creates the Stable-Baselines3 venv of the speed comparison, idempotently: .venv-sb3/ (git-ignored)
# with exactly scripts/sb3/requirements.txt from PyPI (about 6 GB: torch's PyPI wheels bring
# CUDA's). Prints its python on stdout.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="$root/.venv-sb3"
req="$root/scripts/sb3/requirements.txt"
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$req" | cut -d' ' -f1)"
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    echo "$venv/bin/python"
    exit 0
fi
py="${PYTHON:-$(command -v python3.11 || command -v python3 || true)}"
[ -n "$py" ] || { echo "sb3 venv: no python3 found (install Python 3.11)" >&2; exit 1; }
rm -rf "$venv"
"$py" -m venv "$venv" >&2
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --only-binary=:all: \
    -r "$req" >&2 || { echo "sb3 venv: pip could not install $req" >&2; exit 1; }
echo "$want" > "$stamp"
echo "$venv/bin/python"
