#!/usr/bin/env bash
# The MuJoCo suite results of docs/results.md: PPO with each env's shipped config, 1M env steps,
# two runs at a time (one per core). Resumable: run it again after an interruption.
#
#   scripts/suite.sh                       # every v4 env, seeds 0-2
#   scripts/suite.sh v5                    # every v5 env (configs/ppo_*_v5.toml), seeds 0-2
#   SEEDS=0-4 scripts/suite.sh hopper ant  # these envs, these seeds (hopper_v5: Hopper-v5)
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
seeds="${SEEDS:-0-2}"
envs=("$@")
[ ${#envs[@]} -gt 0 ] || envs=(invertedpendulum reacher inverteddoublependulum swimmer hopper \
    halfcheetah ant humanoid)
[ "${envs[*]}" != v5 ] || envs=(invertedpendulum_v5 reacher_v5 inverteddoublependulum_v5 \
    swimmer_v5 hopper_v5 walker_v5 halfcheetah_v5 pusher_v5 ant_v5 humanoid_v5 humanoidstandup_v5)
for env in "${envs[@]}"; do
    config="configs/ppo_$env.toml"
    [ -f "$config" ] || { echo "suite.sh: no $config" >&2; exit 2; }
    "$cinder" sweep --config "$config" --seeds "$seeds" --set env.threads=1 --jobs 2 \
        --out "runs/suite/$env"
done
