#!/usr/bin/env bash
# A tuning study of docs/results.md for PPO on a MuJoCo v4 env (a name of scripts/suite.sh:
# hopper, walker, ...): 30 trials of 300k env steps over twelve keys with rl-zoo's ranges
# (rl-baselines3-zoo, hyperparams_opt.py, sample_ppo_params), from a base config (default: the
# env's shipped one, configs/ppo_<env>.toml), each trial on the study's own seeds 200 and 201
# (disjoint from the reported ones), 2 at a time, median pruning, scored by the final
# evaluation; then the best trial's config and the base config each trained for 1M steps on
# the reported seeds (0-4; Walker2d 0-9) with the shipped evaluation, their report (IQM
# intervals; add --baseline KEY=VALUE, a key the two differ in, for the probability of
# improvement), and the study's plots and the two configs' curves in docs/tune/<env>_*.svg.
# Resumable: run it again after an interruption.
#
# --full-schedule: each trial's runs keep the 1M-step schedule (the learning rate annealed
# over 1M) and stop at 300k (`cinder tune --stop-after-steps`), scored by their evaluation
# there, instead of 300k-step runs annealed to zero; the study goes to runs/tune-<env>-full
# and its plots to docs/tune/<env>_full_*.svg.
#
#   scripts/tune_mujoco.sh hopper configs/ppo_hopper_paper.toml
#   scripts/tune_mujoco.sh walker
#   scripts/tune_mujoco.sh --full-schedule walker
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/suite_envs.sh
source scripts/suite_envs.sh
# shellcheck source=scripts/tune_space.sh
source scripts/tune_space.sh
budget=(--total-steps 300000)
name_suffix=""
if [ "${1:-}" = "--full-schedule" ]; then
    budget=(--total-steps 1000000 --stop-after-steps 300000)
    name_suffix="-full"
    shift
fi
env="${1:?usage: scripts/tune_mujoco.sh [--full-schedule] ENV [BASE_CONFIG] (ENV: hopper, walker, ...: see scripts/suite.sh)}"
config="${2:-configs/ppo_$env.toml}"
[ -f "$config" ] || { echo "tune_mujoco.sh: no $config" >&2; exit 2; }
cinder="${CINDER:-target/release/cinder}"
out="runs/tune-$env$name_suffix"
plots="docs/tune/${env}${name_suffix//-/_}"
"$cinder" tune --config "$config" \
    "${rollout_space[@]}" "${minibatch_space[@]}" "${update_space[@]}" \
    --set env.threads=1 --set eval.every=25000 --set eval.episodes=5 --startup-trials 6 \
    "${budget[@]}" --seeds 200,201 --trials 30 --jobs 2 --pruner median --objective final \
    --out "$out"
seeds="$(best_seeds "$env")"
"$cinder" sweep --config "$out/best.toml" --total-steps 1000000 --set env.threads=1 \
    --set eval.every=50000 --set eval.episodes=20 --seeds "$seeds" --jobs 2 --out "$out/validate/tuned"
"$cinder" sweep --config "$config" --seeds "$seeds" --set env.threads=1 --jobs 2 \
    --out "$out/validate/base"
"$cinder" report "$out/validate/tuned" "$out/validate/base"
mkdir -p docs/tune
cp "$out/history.svg" "${plots}_history.svg"
cp "$out/params.svg" "${plots}_params.svg"
"$cinder" plot --group "tuned=$out/validate/tuned/base" --group "base=$out/validate/base/base" \
    --title "PPO on $env: the study's best trial against its base config, seeds $seeds" \
    --out "${plots}_validation.svg"
