#!/usr/bin/env bash
# The gSDE results of docs/results.md, on 5 seeds each (`cinder sweep`, one run at a time):
# configs/ppo_mountaincarcontinuous.toml with gSDE and with it off (`nn.sde = false`),
# rl-baselines3-zoo's gSDE setting for Pendulum-v1 (configs/ppo_pendulum_rlzoo.toml), and
# configs/ppo_pendulum.toml and configs/a2c_pendulum.toml (gSDE) against the same without it
# (configs/ppo_pendulum_no_sde.toml, configs/a2c_pendulum_no_sde.toml); each `cinder report`
# table, the Pendulum runs' regret against optimal control on the fixed set
# (data/pendulum_yardstick.json), and a learning-curve plot per env into docs/sde/.
# Resumable: finished runs are kept.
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
sweep mcc_sde ppo_mountaincarcontinuous
sweep mcc_no_sde ppo_mountaincarcontinuous --set nn.sde=false
sweep pendulum_sde ppo_pendulum_rlzoo
sweep pendulum_shipped ppo_pendulum_no_sde
sweep pendulum_tuned ppo_pendulum
sweep a2c_pendulum a2c_pendulum_no_sde
sweep a2c_pendulum_tuned a2c_pendulum
for name in mcc_sde mcc_no_sde pendulum_sde pendulum_shipped pendulum_tuned a2c_pendulum \
    a2c_pendulum_tuned; do
    echo "## $name"
    "$cinder" report "$out/$name"
done
for name in pendulum_sde pendulum_shipped pendulum_tuned a2c_pendulum a2c_pendulum_tuned; do
    echo "## $name: mean regret per seed on the fixed set (final policies)"
    for run in "$out/$name"/base/s*; do
        "$cinder" eval --checkpoint "$run/last" --seed 777 --episodes 100 \
            --yardstick data/pendulum_yardstick.json --json |
            python3 -c "import json, sys; print('$(basename "$run")', round(json.load(sys.stdin)['regret_mean'], 2))"
    done
done
mkdir -p docs/sde
"$cinder" plot --group "gSDE=$out/mcc_sde/base" --group "no gSDE=$out/mcc_no_sde/base" \
    --out docs/sde/mountaincarcontinuous.svg \
    --title "MountainCarContinuous-v0: PPO, rl-zoo's settings, 20k steps, 5 seeds"
"$cinder" plot --group "gSDE (tuned)=$out/pendulum_tuned/base" \
    --group "no gSDE (shipped)=$out/pendulum_shipped/base" --group "rl-zoo gSDE=$out/pendulum_sde/base" \
    --out docs/sde/pendulum.svg --title "Pendulum-v1: PPO with and without gSDE, 5 seeds"
