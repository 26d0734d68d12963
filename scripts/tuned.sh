#!/usr/bin/env bash
# The tuned-config results of docs/results.md: PPO with each configs/ppo_<env>_tuned.toml on
# seeds 0-4 (1M env steps each, as the configs say), JOBS runs at a time (default 1, so that the
# wall times are a single run's), then each env's `cinder report` table and learning-curve plot
# against the PPO paper's setting where runs/suite/<env> holds its runs (docs/tuned/<env>.svg).
# Resumable: run it again after an interruption (finished runs are kept).
#
#   scripts/tuned.sh                        # every tuned config
#   SEEDS=0-9 JOBS=2 scripts/tuned.sh reacher  # these envs, these seeds, two runs at a time
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
seeds="${SEEDS:-0-4}"
jobs="${JOBS:-1}"
envs=("$@")
if [ ${#envs[@]} -eq 0 ]; then
    for config in configs/ppo_*_tuned.toml; do
        name="${config#configs/ppo_}"
        envs+=("${name%_tuned.toml}")
    done
fi
for env in "${envs[@]}"; do
    config="configs/ppo_${env}_tuned.toml"
    [ -f "$config" ] || { echo "tuned.sh: no $config" >&2; exit 2; }
    "$cinder" sweep --config "$config" --seeds "$seeds" --set env.threads=1 --jobs "$jobs" \
        --out "runs/tuned/$env"
done
mkdir -p docs/tuned
for env in "${envs[@]}"; do
    echo "## $env"
    "$cinder" report "runs/tuned/$env"
    groups=(--group "tuned=runs/tuned/$env/base")
    [ -d "runs/suite/$env/base" ] && groups+=(--group "PPO paper's setting=runs/suite/$env/base")
    "$cinder" plot "${groups[@]}" --out "docs/tuned/$env.svg" --title "PPO on $env: tuned config, seeds $seeds"
done
