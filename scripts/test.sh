#!/usr/bin/env bash
# The project's test command: installs MuJoCo, and what `cinder render`'s tests need (Mesa's
# software EGL, ffmpeg), if needed, then runs every test in release mode (one build profile for
# everything; the learning code is too slow unoptimised).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_mujoco.sh
bash scripts/setup_render.sh
cargo test --release "$@"
