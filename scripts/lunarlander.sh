#!/usr/bin/env bash
# The LunarLander results of docs/results.md: PPO on LunarLander-v3 (Discrete) and with
# `continuous = true` (Box), stepped by Gymnasium in Python (configs/ppo_lunarlander*.toml), on
# seeds 0-2 (`cinder sweep`, one run at a time with both cores for its env copies), then each
# config's `cinder report` table and a learning-curve plot into docs/lunarlander/. Needs the
# pinned venv (scripts/reference/venv.sh, made here if missing). Resumable: finished runs are
# kept; an interrupted LunarLander run restarts (its env cannot be snapshotted).
#
#   scripts/lunarlander.sh                               # both configs, seeds 0-2
#   SEEDS=0-4 scripts/lunarlander.sh ppo_lunarlander     # this config, these seeds
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
seeds="${SEEDS:-0-2}"
threads="${THREADS:-2}"
configs=("$@")
[ ${#configs[@]} -gt 0 ] || configs=(ppo_lunarlander ppo_lunarlander_continuous)
bash scripts/reference/venv.sh >/dev/null
for name in "${configs[@]}"; do
    [ -f "configs/$name.toml" ] || { echo "lunarlander.sh: no configs/$name.toml" >&2; exit 2; }
    "$cinder" sweep --config "configs/$name.toml" --seeds "$seeds" --set env.threads="$threads" \
        --jobs 1 --out "runs/lunarlander/$name"
done
mkdir -p docs/lunarlander
for name in "${configs[@]}"; do
    echo "## $name"
    "$cinder" report "runs/lunarlander/$name" --target 200
    "$cinder" plot --group "ppo=runs/lunarlander/$name/base" --target 200 \
        --out "docs/lunarlander/$name.svg" --title "$name: PPO on seeds $seeds, Gymnasium's env in Python"
done
