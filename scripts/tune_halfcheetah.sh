#!/usr/bin/env bash
# The tuning study of docs/results.md: PPO on HalfCheetah-v4, 40 trials of 200k env steps
# (seed 0, 2 at a time, median pruning) over eleven keys with rl-zoo's ranges
# (rl-baselines3-zoo, hyperparams_opt.py, sample_ppo_params), then the best trial's config
# and the PPO paper's setting (configs/ppo_halfcheetah_paper.toml) each trained for 1M steps
# on 5 fresh seeds (100-104), then their report with IQM intervals and the probability of improvement, and the
# study's plots copied into docs/tune/. Resumable: run it again after an interruption (the
# study continues to its 40 trials; finished validation runs are kept).
#
#   scripts/tune_halfcheetah.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/tune_space.sh
source scripts/tune_space.sh
cinder="${CINDER:-target/release/cinder}"
out=runs/tune-halfcheetah
"$cinder" tune --config configs/ppo_halfcheetah_paper.toml \
    "${rollout_space[@]}" "${update_space[@]}" \
    --set eval.every=25000 --set eval.episodes=5 --startup-trials 6 \
    --total-steps 200000 --seeds 0 --trials 40 --jobs 2 --pruner median --objective final \
    --out "$out"
# 1M steps on fresh seeds: the best trial's config (its header names the trial) against the
# shipped one, with the shipped evaluation (every 50k steps, 20 episodes).
"$cinder" sweep --config "$out/best.toml" --total-steps 1000000 \
    --set eval.every=50000 --set eval.episodes=20 --seeds 100-104 --jobs 2 --out "$out/validate/tuned"
"$cinder" sweep --config configs/ppo_halfcheetah_paper.toml --seeds 100-104 --jobs 2 \
    --out "$out/validate/shipped"
"$cinder" report "$out/validate" --group-by agent.n_steps \
    --compare agent.n_steps=512 agent.n_steps=2048
mkdir -p docs/tune
cp "$out/history.svg" "$out/params.svg" docs/tune/
"$cinder" plot --group "tuned=$out/validate/tuned/base" --group "shipped=$out/validate/shipped/base" \
    --title "HalfCheetah-v4: tuned against shipped PPO, seeds 100-104" --target 5819 \
    --out docs/tune/halfcheetah_validation.svg
