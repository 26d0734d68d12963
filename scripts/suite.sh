#!/usr/bin/env bash
# The MuJoCo suite results of docs/results.md: PPO at 1M env steps, two runs at a time (one per
# core). Resumable: run it again after an interruption.
#
#   scripts/suite.sh                       # every v4 env with the PPO paper's setting
#                                          # (configs/ppo_<env>_paper.toml where the env's best
#                                          # config is another), seeds 0-2, into runs/suite/
#   scripts/suite.sh v5                    # every v5 env (configs/ppo_*_v5.toml), seeds 0-2
#   scripts/suite.sh best                  # every v4 env and Walker2d-v4 with its best config
#                                          # (configs/ppo_<env>.toml), seeds 0-4 (Walker2d:
#                                          # 0-9), into runs/best/
#   SEEDS=0-4 scripts/suite.sh hopper ant  # these envs, these seeds (hopper_v5: Hopper-v5)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/suite_envs.sh
source scripts/suite_envs.sh
cinder="${CINDER:-target/release/cinder}"
suite_args "$@"
for env in "${envs[@]}"; do
    config="$(config_of "$env")"
    [ -f "$config" ] || { echo "suite.sh: no $config" >&2; exit 2; }
    seeds="${SEEDS:-0-2}"
    if [ "$mode" = best ]; then
        seeds="${SEEDS:-$(best_seeds "$env")}"
    fi
    "$cinder" sweep --config "$config" --seeds "$seeds" --set env.threads=1 --jobs 2 \
        --out "$runs/$env"
done
