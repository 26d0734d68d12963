#!/usr/bin/env bash
# The classic-control results of docs/results.md: each shipped discrete-action config on 5 seeds
# (`cinder sweep`, one run at a time, so that the wall times are a single run's), then each
# config's `cinder report` table and one learning-curve plot per env into docs/classic/.
# Resumable: run it again after an interruption (finished runs are kept).
#
#   scripts/classic.sh                      # every config, seeds 0-4
#   SEEDS=0-1 scripts/classic.sh ppo_acrobot  # these configs, these seeds
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
seeds="${SEEDS:-0-4}"
configs=("$@")
[ ${#configs[@]} -gt 0 ] || configs=(ppo_cartpole a2c_cartpole ppo_acrobot a2c_acrobot ppo_mountaincar)
for name in "${configs[@]}"; do
    [ -f "configs/$name.toml" ] || { echo "classic.sh: no configs/$name.toml" >&2; exit 2; }
    "$cinder" sweep --config "configs/$name.toml" --seeds "$seeds" --set env.threads=1 --jobs 1 \
        --out "runs/classic/$name"
done
mkdir -p docs/classic
for name in "${configs[@]}"; do
    echo "## $name"
    "$cinder" report "runs/classic/$name"
done
plot() { # ENV_FILE TITLE CONFIG...
    local file=$1 title=$2 groups=()
    shift 2
    for name in "$@"; do
        [ -d "runs/classic/$name" ] && groups+=(--group "${name%%_*}=runs/classic/$name/base")
    done
    [ ${#groups[@]} -gt 0 ] && "$cinder" plot "${groups[@]}" --out "docs/classic/$file.svg" --title "$title"
    return 0
}
plot cartpole "CartPole-v1: PPO (100k) and A2C (500k), 5 seeds each" ppo_cartpole a2c_cartpole
plot acrobot "Acrobot-v1: PPO and A2C, 500k, 5 seeds each" ppo_acrobot a2c_acrobot
plot mountaincar "MountainCar-v0: PPO, 1M, 5 seeds" ppo_mountaincar
