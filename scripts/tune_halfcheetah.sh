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
cinder="${CINDER:-target/release/cinder}"
out=runs/tune-halfcheetah
"$cinder" tune --config configs/ppo_halfcheetah_paper.toml \
    --space agent.lr=loguniform:1e-5:1e-3 \
    --space agent.n_steps=choice:512,1024,2048 \
    --space agent.n_epochs=choice:5,10,20 \
    --space agent.gamma=choice:0.98,0.99,0.995 \
    --space agent.gae_lambda=choice:0.9,0.92,0.95,0.98 \
    --space agent.clip_range=choice:0.1,0.2,0.3 \
    --space agent.ent_coef=loguniform:1e-8:1e-2 \
    --space 'nn.actor_hidden=choice:[64,64],[256,256]' \
    --space 'nn.critic_hidden=choice:[64,64],[256,256]' \
    --space 'nn.activation=choice:"tanh","relu"' \
    --space nn.log_std_init=uniform:-2:0 \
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
