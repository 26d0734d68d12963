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

# The PPO Walker2d baseline (ε 0.2, no entropy bonus), seeds 0-4: the reference point of every
# one-axis comparison, whose every point has the same seeds.
base=("$s"/ppo_walker/base/s*)

# Per setting: the mean approximate KL, clip fraction and explained variance over every update of
# its finished runs (those with a summary.json), and the policy entropy at their end (mean over
# runs), from train.csv. Arguments: LABEL RUN_DIR... -- LABEL RUN_DIR... --
diagnostics() {
    echo "| setting | runs | mean approx KL | mean clip fraction | mean explained variance | final entropy |"
    echo "|---|---:|---:|---:|---:|---:|"
    while [ $# -gt 0 ]; do
        local label="$1" files=()
        shift
        while [ $# -gt 0 ] && [ "$1" != -- ]; do
            [ -f "$1/summary.json" ] && files+=("$1/train.csv")
            shift
        done
        shift || true
        [ ${#files[@]} -gt 0 ] || continue
        awk -F, -v label="$label" -v n="${#files[@]}" '
            FNR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; if (NR > 1) ent += last; next }
            { kl += $col["approx_kl"]; cf += $col["clip_fraction"]; ev += $col["explained_variance"]
              rows++; last = $col["entropy"] }
            END { ent += last
                  printf "| %s | %d | %.4f | %.3f | %.3f | %.2f |\n", label, n, kl / rows, cf / rows, ev / rows, ent / n }
        ' "${files[@]}"
    done
    echo
}

have() { for d in "$@"; do [ -e "$d" ] || { echo "_(runs missing: $d)_"; echo; return 1; }; done; }

# A part's table (`cinder report`, with every setting's probability of improving on BASELINE,
# a `--baseline` selector) and its figure.
section() { # TITLE FIGURE_STEM PLOT_TITLE BASELINE [report/plot args...]
    local title="$1" stem="$2" plot_title="$3" baseline="$4"
    shift 4
    echo "### $title"
    echo
    echo '```'
    echo "cinder report $* --baseline $baseline"
    echo '```'
    echo
    "$cinder" report "$@" --baseline "$baseline"
    echo
    for ext in svg png; do
        "$cinder" plot "$@" --out "$figs/$stem.$ext" --title "$plot_title" >/dev/null
    done
    echo "![$plot_title](study/$stem.svg)"
    echo
}

if have $s/a2c_pendulum $s/ppo_pendulum; then
    section "A2C and PPO on Pendulum-v1" a2c_ppo_pendulum "Pendulum-v1: A2C and PPO, 5 seeds" \
        agent.algo=a2c $s/a2c_pendulum $s/ppo_pendulum
fi
if have $s/ppo_walker $s/a2c_walker; then
    section "A2C and PPO on Walker2d-v4" a2c_ppo_walker "Walker2d-v4: A2C and PPO, 5 seeds" \
        agent.algo=a2c $s/a2c_walker $s/ppo_walker
fi
if have $s/clip "${base[@]}"; then
    section "Clip range ε on Walker2d-v4" clip_range "Walker2d-v4: PPO clip range ε, 5 seeds" \
        agent.clip_range=0.2 --group-by agent.clip_range $s/clip "${base[@]}"
    echo '```'
    echo "scripts/study_report.sh (diagnostics: train.csv of the same runs)"
    echo '```'
    echo
    clip() { echo "$s/clip/agent.clip_range=$1"/s*; }
    # shellcheck disable=SC2046
    diagnostics "ε 0.05" $(clip 0.05) -- "ε 0.1" $(clip 0.1) -- "ε 0.2" "${base[@]}" -- \
        "ε 0.3" $(clip 0.3) -- "ε 0.5" $(clip 0.5) -- "no clipping" $(clip inf) --
    # No clipping against ε = 0.2 alone: its return and its KL, which dwarfs every ε's.
    inf_and_base=("$s/clip/agent.clip_range=inf" "${base[@]}")
    for ext in svg png; do
        "$cinder" plot --group-by agent.clip_range "${inf_and_base[@]}" --out "$figs/no_clipping.$ext" \
            --title "Walker2d-v4: PPO without clipping and with ε 0.2, 5 seeds" >/dev/null
        "$cinder" plot --group-by agent.clip_range "${inf_and_base[@]}" --metric approx_kl \
            --window 20 --out "$figs/no_clipping_kl.$ext" \
            --title "Walker2d-v4: approx KL per update, no clipping and ε 0.2" >/dev/null
    done
fi
if have $s/ent "${base[@]}"; then
    section "Entropy coefficient on Walker2d-v4" ent_coef \
        "Walker2d-v4: PPO entropy coefficient, 5 seeds" agent.ent_coef=0.0 \
        --group-by agent.ent_coef $s/ent "${base[@]}"
    ent() { echo "$s/ent/agent.ent_coef=$1"/s*; }
    # shellcheck disable=SC2046
    diagnostics "ent_coef 0" "${base[@]}" -- "ent_coef 0.001" $(ent 0.001) -- \
        "ent_coef 0.01" $(ent 0.01) -- "ent_coef 0.05" $(ent 0.05) --
fi
if have $s/no_adv_norm $s/no_obs_norm "${base[@]}"; then
    section "Advantage and observation normalisation off" normalisation \
        "Walker2d-v4: PPO without advantage or observation normalisation, 5 seeds" \
        agent.normalize_advantage=true,train.normalize_obs=true \
        $s/no_adv_norm $s/no_obs_norm "${base[@]}"
    diagnostics "both on" "${base[@]}" -- "advantage normalisation off" $s/no_adv_norm/base/s* -- \
        "observation normalisation off" $s/no_obs_norm/base/s* --
fi
if have $s/lambda "${base[@]}"; then
    section "GAE λ on Walker2d-v4" gae_lambda "Walker2d-v4: PPO GAE λ, 5 seeds" \
        agent.gae_lambda=0.95 --group-by agent.gae_lambda $s/lambda "${base[@]}"
    lambda() { echo "$s/lambda/agent.gae_lambda=$1"/s*; }
    # shellcheck disable=SC2046
    diagnostics "λ 0.9" $(lambda 0.9) -- "λ 0.95" "${base[@]}" -- "λ 0.99" $(lambda 0.99) -- \
        "λ 1.0" $(lambda 1.0) --
fi
