#!/usr/bin/env bash
# The tables and figures of docs/study.md, from the runs scripts/study.sh made in runs/study/.
# Tables go to stdout as Markdown (one section per part of the study); figures to docs/study/,
# each as SVG and PNG. Parts whose runs are missing are skipped with a note.
#
#   scripts/study_report.sh > /tmp/study_tables.md
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
s=runs/study
figs=docs/study
mkdir -p "$figs"

# The PPO Walker2d baseline (ε 0.2, no entropy bonus), seeds 0-2: the reference point of every
# one-axis comparison, so that each point of a comparison has the same seeds.
base3=("$s/ppo_walker/base/s0" "$s/ppo_walker/base/s1" "$s/ppo_walker/base/s2")

have() { for d in "$@"; do [ -e "$d" ] || { echo "_(runs missing: $d)_"; echo; return 1; }; done; }

section() { # TITLE FIGURE_STEM PLOT_TITLE [report/plot args...]
    local title="$1" stem="$2" plot_title="$3"
    shift 3
    echo "### $title"
    echo
    echo '```'
    echo "cinder report $*"
    echo '```'
    echo
    "$cinder" report "$@"
    echo
    for ext in svg png; do
        "$cinder" plot "$@" --out "$figs/$stem.$ext" --title "$plot_title" >/dev/null
    done
    echo "![$plot_title](study/$stem.svg)"
    echo
}

if have $s/a2c_pendulum $s/ppo_pendulum; then
    section "A2C and PPO on Pendulum-v1" a2c_ppo_pendulum "Pendulum-v1: A2C and PPO, 5 seeds" \
        $s/a2c_pendulum $s/ppo_pendulum
fi
if have $s/ppo_walker $s/a2c_walker; then
    section "A2C and PPO on Walker2d-v4" a2c_ppo_walker "Walker2d-v4: A2C and PPO" \
        $s/a2c_walker $s/ppo_walker
fi
if have $s/clip "${base3[@]}"; then
    section "Clip range ε on Walker2d-v4" clip_range "Walker2d-v4: PPO clip range ε, 3 seeds" \
        --group-by agent.clip_range $s/clip "${base3[@]}"
fi
if have $s/ent "${base3[@]}"; then
    section "Entropy coefficient on Walker2d-v4" ent_coef \
        "Walker2d-v4: PPO entropy coefficient, 3 seeds" --group-by agent.ent_coef $s/ent "${base3[@]}"
fi
if have $s/no_adv_norm $s/no_obs_norm "${base3[@]}"; then
    section "Advantage and observation normalisation off" normalisation \
        "Walker2d-v4: PPO without advantage or observation normalisation, 3 seeds" \
        $s/no_adv_norm $s/no_obs_norm "${base3[@]}"
fi
if have $s/lambda "${base3[@]}"; then
    section "GAE λ on Walker2d-v4" gae_lambda "Walker2d-v4: PPO GAE λ, 3 seeds" \
        --group-by agent.gae_lambda $s/lambda "${base3[@]}"
fi
