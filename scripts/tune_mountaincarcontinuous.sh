#!/usr/bin/env bash
# A tuning study for PPO with gSDE on MountainCarContinuous-v0 (docs/results.md): 30 trials
# of 20k env steps over ten keys around rl-zoo's tuned setting
# (configs/ppo_mountaincarcontinuous.toml), each trial on the screening seeds 100-104
# (objective: the final evaluation, mean over the seeds), one trial at a time, no pruning (a run
# finds the flag late or not at all, so its early evaluations say little); then the best
# trial's config and the shipped one on the reported seeds 0-4, and their report. Resumable:
# run it again after an interruption.
#
#   scripts/tune_mountaincarcontinuous.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
out=runs/tune-mountaincarcontinuous
"$cinder" tune --config configs/ppo_mountaincarcontinuous.toml \
    --space agent.lr=loguniform:1e-5:1e-3 \
    --space agent.n_epochs=choice:5,10,20 \
    --space agent.gamma=choice:0.99,0.999,0.9999 \
    --space agent.gae_lambda=choice:0.8,0.9,0.95,0.98 \
    --space agent.clip_range=choice:0.1,0.2,0.3 \
    --space agent.ent_coef=loguniform:1e-5:1e-1 \
    --space agent.vf_coef=uniform:0.1:1 \
    --space agent.anneal_lr=choice:true,false \
    --space nn.log_std_init=uniform:-4:-1 \
    --space nn.sde_sample_freq=choice:-1,2,4 \
    --set env.threads=1 --seeds 100-104 --trials 30 --jobs 1 --pruner none --objective final \
    --out "$out"
"$cinder" sweep --config "$out/best.toml" --seeds 0-4 --set env.threads=1 --jobs 1 \
    --out "$out/validate/tuned"
"$cinder" sweep --config configs/ppo_mountaincarcontinuous.toml --seeds 0-4 --set env.threads=1 \
    --jobs 1 --out "$out/validate/shipped"
"$cinder" report "$out/validate/tuned" "$out/validate/shipped" --target 90
