#!/usr/bin/env bash
# The gSDE results of docs/results.md: rl-baselines3-zoo's gSDE settings for MountainCarContinuous-v0
# and Pendulum-v1 on 5 seeds each (`cinder sweep`, one run at a time), MountainCarContinuous also
# with gSDE off (the same config with `nn.sde = false`), each `cinder report` table, Pendulum's
# regret against optimal control on the fixed set (data/pendulum_yardstick.json), and a
# learning-curve plot per env into docs/sde/. Resumable: finished runs are kept.
#
#   scripts/sde.sh              # seeds 0-4
#   SEEDS=0-1 scripts/sde.sh    # other seeds
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
seeds="${SEEDS:-0-4}"
out=runs/sde
sweep() { # NAME CONFIG [--set ...]
    local name=$1 config=$2
    shift 2
    "$cinder" sweep --config "configs/$config.toml" --seeds "$seeds" --set env.threads=1 "$@" \
        --jobs 1 --out "$out/$name"
}
sweep mcc_sde ppo_mountaincarcontinuous_sde
sweep mcc_no_sde ppo_mountaincarcontinuous_sde --set nn.sde=false
sweep pendulum_sde ppo_pendulum_sde
for name in mcc_sde mcc_no_sde pendulum_sde; do
    echo "## $name"
    "$cinder" report "$out/$name"
done
echo "## pendulum_sde: regret on the fixed set (final policies)"
for run in "$out"/pendulum_sde/base/s*; do
    regret="$("$cinder" eval --checkpoint "$run/last" --seed 777 --episodes 100 \
        --yardstick data/pendulum_yardstick.json --json | jq -r '.regret_mean')"
    echo "$(basename "$run"): mean regret $regret"
done
mkdir -p docs/sde
"$cinder" plot --group "gSDE=$out/mcc_sde/base" --group "no gSDE=$out/mcc_no_sde/base" \
    --out docs/sde/mountaincarcontinuous.svg \
    --title "MountainCarContinuous-v0: PPO, rl-zoo's settings, 20k steps, 5 seeds"
"$cinder" plot --group "gSDE=$out/pendulum_sde/base" --out docs/sde/pendulum.svg \
    --title "Pendulum-v1: PPO with gSDE, rl-zoo's settings, 100k steps, 5 seeds"
