#!/usr/bin/env bash
# The MuJoCo suite results of docs/results.md: PPO with each env's shipped config, 1M env steps,
# two runs at a time (one per core). Resumable: run it again after an interruption.
#
#   scripts/suite.sh                       # every env, seeds 0-2
#   SEEDS=0-4 scripts/suite.sh hopper ant  # these envs, these seeds
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
seeds="${SEEDS:-0-2}"
envs=("$@")
[ ${#envs[@]} -gt 0 ] || envs=(invertedpendulum reacher inverteddoublependulum swimmer hopper \
    halfcheetah ant humanoid)
for env in "${envs[@]}"; do
    config="configs/ppo_$env.toml"
    [ -f "$config" ] || { echo "suite.sh: no $config" >&2; exit 2; }
    "$cinder" sweep --config "$config" --seeds "$seeds" --set env.threads=1 --jobs 2 \
        --out "runs/suite/$env"
done
