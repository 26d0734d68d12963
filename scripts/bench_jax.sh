#!/usr/bin/env bash
# The PPO minibatch update of `cinder bench learner` against JAX's (jit, CPU) equivalent
# (scripts/jax/ppo_update.py), measured back to back, ROUNDS times each way, alternating:
#   scripts/bench_jax.sh [CINDER [ROUNDS]]     (default: target/release/cinder, 3)
# Creates .venv-jax/ (git-ignored) with exactly scripts/jax/requirements.txt from PyPI on the
# first run (idempotent: a venv whose pins match is reused). Needs Python 3.11 (PYTHON
# overrides it) with the venv module. Run it on an idle machine: it is a benchmark.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cinder="${1:-$root/target/release/cinder}"
rounds="${2:-3}"
venv="$root/.venv-jax"
req="$root/scripts/jax/requirements.txt"
stamp="$venv/.requirements.sha256"

say() { echo "bench_jax: $*" >&2; }
fail() { say "$*"; exit 1; }

[ -x "$cinder" ] || fail "$cinder is not an executable (build with cargo build --release, or pass the binary)"
want="$(sha256sum "$req" | cut -d' ' -f1)"
if ! { [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; }; then
    py="${PYTHON:-$(command -v python3.11 || command -v python3 || true)}"
    [ -n "$py" ] || fail "no python3 found; install Python 3.11 (or set PYTHON) and rerun"
    ver="$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    [ "$ver" = "3.11" ] || fail "$py is Python $ver; the pins in $req are for 3.11 (set PYTHON)"
    rm -rf "$venv"
    "$py" -m venv "$venv" || fail "could not create $venv (Debian: apt-get install python3-venv)"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --only-binary=:all: \
        -r "$req" || fail "pip could not install $req into $venv"
    echo "$want" > "$stamp"
fi

# One thread for XLA's CPU client, as cinder's learner is single-threaded.
export XLA_FLAGS="${XLA_FLAGS:-} --xla_cpu_multi_thread_eigen=false"
for i in $(seq "$rounds"); do
    c="$("$cinder" bench learner --rounds 20 | awk '/minibatch-64 update/ {print $(NF-1)}')"
    j="$("$venv/bin/python" "$root/scripts/jax/ppo_update.py" --rounds 20 | awk '/minibatch-64 update/ {print $(NF-1)}')"
    echo "round $i: cinder $c µs, jax $j µs, cinder / jax = $(awk -v c="$c" -v j="$j" 'BEGIN {printf "%.2f", c / j}')"
done
