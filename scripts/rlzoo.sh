#!/usr/bin/env bash
# rl-baselines3-zoo's published PPO settings on the MuJoCo v4 suite, as docs/results.md records
# them: each configs/ppo_<env>_rlzoo.toml on seeds 0-4 (1M env steps), JOBS runs at a time
# (default 1, so that the wall times are a single run's), then each env's `cinder report` table
# and a learning-curve plot against the PPO paper's setting where runs/suite/<env> holds its
# runs (docs/rlzoo/<env>.svg). Resumable: finished runs are kept.
#
#   scripts/rlzoo.sh                           # every configs/ppo_*_rlzoo.toml
#   SEEDS=0-9 JOBS=2 scripts/rlzoo.sh reacher  # these envs, these seeds, two runs at a time
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
seeds="${SEEDS:-0-4}"
jobs="${JOBS:-1}"
envs=("$@")
if [ ${#envs[@]} -eq 0 ]; then
    for config in configs/ppo_*_rlzoo.toml; do
        name="${config#configs/ppo_}"
        envs+=("${name%_rlzoo.toml}")
    done
fi
for env in "${envs[@]}"; do
    config="configs/ppo_${env}_rlzoo.toml"
    [ -f "$config" ] || { echo "rlzoo.sh: no $config" >&2; exit 2; }
    "$cinder" sweep --config "$config" --seeds "$seeds" --set env.threads=1 --jobs "$jobs" \
        --out "runs/rlzoo/$env"
done
mkdir -p docs/rlzoo
for env in "${envs[@]}"; do
    echo "## $env"
    "$cinder" report "runs/rlzoo/$env"
    groups=(--group "rl-zoo's setting=runs/rlzoo/$env/base")
    [ -d "runs/suite/$env/base" ] && groups+=(--group "PPO paper's setting=runs/suite/$env/base")
    "$cinder" plot "${groups[@]}" --out "docs/rlzoo/$env.svg" \
        --title "PPO on $env: rl-zoo's setting, seeds $seeds"
done
