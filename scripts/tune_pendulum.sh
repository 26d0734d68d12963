#!/usr/bin/env bash
# A tuning study for PPO with gSDE on Pendulum-v1 (docs/results.md): 40 trials of 200k env
# steps over ten keys in ranges around the shipped config's values (configs/ppo_pendulum.toml;
# a first study over wider ranges scored its first 8 trials at -179 to -911, against -146 for
# the shipped config, and was stopped), each trial on the screening seeds 100-104, scored by
# its final evaluation of 100 episodes (mean over the seeds; every trial evaluates the same
# start states, so trials compare on equal terms), one trial at a time, no pruning; then the
# best trial's config on the reported seeds 0-4, with each run's fixed-set regret against
# optimal control (data/pendulum_yardstick.json). Resumable: run it again after an
# interruption.
#
#   scripts/tune_pendulum.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
out=runs/tune-pendulum
"$cinder" tune --config configs/ppo_pendulum.toml \
    --space agent.lr=loguniform:3e-4:3e-3 \
    --space agent.n_epochs=choice:5,10,20 \
    --space agent.n_steps=choice:128,256,512 \
    --space agent.minibatch_size=choice:128,256,512 \
    --space agent.gamma=choice:0.98,0.99,0.995 \
    --space agent.gae_lambda=choice:0.85,0.9,0.95 \
    --space agent.clip_range=choice:0.1,0.2,0.3 \
    --space nn.log_std_init=uniform:-1.5:0 \
    --space nn.sde_sample_freq=choice:4,8,16 \
    --space agent.max_grad_norm=choice:0.5,1.0 \
    --set env.threads=1 --set eval.episodes=100 --set eval.every=100000 \
    --seeds 100-104 --trials 40 --jobs 1 --pruner none --objective final --out "$out"
"$cinder" sweep --config "$out/best.toml" --seeds 0-4 --set env.threads=1 --jobs 1 \
    --out "$out/validate/tuned"
for run in "$out"/validate/tuned/base/s*; do
    "$cinder" eval --checkpoint "$run/last" --seed 777 --episodes 100 \
        --yardstick data/pendulum_yardstick.json
done
