#!/usr/bin/env bash
# The project's test command: installs MuJoCo, and what `cinder render`'s tests need (Mesa's
# software EGL, ffmpeg), if needed; runs every test in release mode (one build profile for
# everything; the learning code is too slow unoptimised); then the tests that are scripts:
# a crate outside the repository built on cinder with and without MuJoCo
# (scripts/downstream_test.sh), a tuning study on a real PostgreSQL server that the script
# starts and stops (scripts/postgres_tune_test.sh), and a sweep and a tuning study run as job
# arrays on a real one-node Slurm that the script starts and stops (scripts/slurm_sweep_test.sh).
# The last two need root, as the servers do: without root the run fails at once, since a test
# that did not run has not passed.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" != 0 ]; then
    echo "test.sh: the Slurm test (scripts/slurm_sweep_test.sh) needs root to start munged," \
        "slurmctld and slurmd, and the PostgreSQL test (scripts/postgres_tune_test.sh) to run" \
        "the server as the postgres user; a test that cannot run fails the run (checked first):" \
        "rerun as root" >&2
    exit 1
fi
bash scripts/setup_mujoco.sh
bash scripts/setup_render.sh
cargo test --release "$@"
bash scripts/downstream_test.sh
bash scripts/postgres_tune_test.sh
bash scripts/slurm_sweep_test.sh
