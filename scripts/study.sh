#!/usr/bin/env bash
# The runs of docs/study.md: every sweep of the study, two runs at a time (one per core).
# Resumable: run it again after an interruption and finished runs are skipped, interrupted ones
# continue from their last/ snapshot. `CINDER` picks the binary (default: the release build).
#
#   scripts/study.sh            # all parts, in the order below
#   scripts/study.sh clip ent   # only these parts
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
out=runs/study
one_thread=(--set env.threads=1 --jobs 2)

sweep() { "$cinder" sweep "${one_thread[@]}" "$@"; }

part() {
    case "$1" in
    pendulum)
        sweep --config configs/a2c_pendulum_no_sde.toml --seeds 0-4 --out $out/a2c_pendulum
        sweep --config configs/ppo_pendulum_no_sde.toml --seeds 0-4 --out $out/ppo_pendulum ;;
    base) sweep --config configs/ppo_walker_paper.toml --seeds 0-4 --out $out/ppo_walker ;;
    clip)
        sweep --config configs/ppo_walker_paper.toml --seeds 0-4 --out $out/clip \
            --grid agent.clip_range=0.05,0.1,0.3,0.5,inf ;;
    ent)
        sweep --config configs/ppo_walker_paper.toml --seeds 0-4 --out $out/ent \
            --grid agent.ent_coef=0.001,0.01,0.05 ;;
    a2c) sweep --config configs/a2c_walker.toml --seeds 0-4 --out $out/a2c_walker ;;
    ablations)
        sweep --config configs/ppo_walker_paper.toml --seeds 0-4 --out $out/no_adv_norm \
            --set agent.normalize_advantage=false
        sweep --config configs/ppo_walker_paper.toml --seeds 0-4 --out $out/no_obs_norm \
            --set train.normalize_obs=false ;;
    lambda)
        sweep --config configs/ppo_walker_paper.toml --seeds 0-4 --out $out/lambda \
            --grid agent.gae_lambda=0.9,0.99,1.0 ;;
    *) echo "study.sh: unknown part '$1' (pendulum, base, clip, ent, a2c, ablations, lambda)" >&2
       exit 2 ;;
    esac
}

parts=("$@")
[ ${#parts[@]} -gt 0 ] || parts=(pendulum base clip ent a2c ablations lambda)
for p in "${parts[@]}"; do part "$p"; done
