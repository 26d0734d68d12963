#!/usr/bin/env bash
# The MuJoCo suite tables and figures of docs/results.md, from the runs scripts/suite.sh made in
# runs/suite/: per env a `cinder report` table (Markdown, to stdout) and its learning curves in
# docs/suite/<env>.svg and .png. Envs whose runs are missing are skipped with a note.
#
#   scripts/suite_report.sh > /tmp/suite_tables.md
#   scripts/suite_report.sh v5 > /tmp/suite_v5_tables.md   # the v5 envs (scripts/suite.sh v5)
#   scripts/suite_report.sh best > /tmp/best_tables.md     # scripts/suite.sh best's runs in
#                                                          # runs/best/, figures in docs/best/
#   scripts/suite_report.sh hopper ant     # only these envs
# First comes one table of every env given (a row per env), then each env's own.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/suite_envs.sh
source scripts/suite_envs.sh
cinder="${CINDER:-target/release/cinder}"
suite_args "$@"
figs=docs/suite
[ "$mode" != best ] || figs=docs/best
mkdir -p "$figs"
dirs=()
for env in "${envs[@]}"; do [ -d "$runs/$env" ] && dirs+=("$runs/$env"); done

# The goals of the best configs, and the best published PPO figure at 1M steps each is measured
# against, with that figure's own metric: Tianshou's tables give the best mean evaluation over
# training (compared with each seed's best evaluation, averaged), rl-zoo's one trained agent's
# final evaluation on many episodes (compared with the final evaluation, averaged over seeds).
# Fields: goal on the final evaluation | on the best | lowest seed allowed | published | source |
# metric.
declare -A goal=(
    [invertedpendulum]="1000|||1000 ± 0|Tianshou|best"
    [reacher]="-4.1|||-4.1 ± 0.3|Tianshou|best"
    [inverteddoublependulum]="9000|9231||9231 ± 270|Tianshou|best"
    [swimmer]="282|||282 ± 10|rl-zoo (v3)|final"
    [hopper]="3000|||2609 ± 701|Tianshou|best"
    [halfcheetah]="5819|||5819 ± 664|rl-zoo (v3)|final"
    [ant]="3258|||3258 ± 1079|Tianshou|best"
    [humanoid]="787|||787 ± 194|Tianshou|best"
    [walker]="4500||3000|3589 ± 757|Tianshou|best"
)
if [ "$mode" = best ]; then
    echo "### Goals"
    echo
    echo "Final: the last evaluation (20 episodes) at 1M, mean over seeds [lowest seed]; best:"
    echo "each seed's best evaluation during training, mean over seeds."
    echo
    printf '%s\n' "| env | seeds | final | best | goal | published (its metric) \
| ours on that metric | goal met? |"
    echo "|---|---:|---:|---:|---|---|---:|---|"
    for env in "${envs[@]}"; do
        [ -n "${goal[$env]:-}" ] && [ -d "$runs/$env" ] || continue
        IFS='|' read -r final_goal best_goal lowest published source metric <<<"${goal[$env]}"
        id=$(sed -n 's/^id = "\(.*\)"/\1/p' "$(config_of "$env")")
        # One eval.csv per seed: its last row is the final evaluation, its largest the best.
        awk -F, -v id="$id" -v fg="$final_goal" -v bg="$best_goal" -v lowest="$lowest" \
            -v published="$published, $source $metric" -v metric="$metric" '
            function seed_done() { fin += last; bsum += best; if (n == 1 || last < low) low = last }
            FNR == 1 { if (n) seed_done(); n++; best = ""; next }
            { last = $2; if (best == "" || $2 > best) best = $2 }
            END {
                seed_done(); f = fin / n; b = bsum / n
                want = "≥ " fg " final"; short = ""
                if (f < fg) short = sprintf("final %.1f short", fg - f)
                if (bg != "") {
                    want = want ", ≥ " bg " best"
                    if (b < bg) short = short (short ? "; " : "") sprintf("best %.1f short", bg - b)
                }
                if (lowest != "") {
                    want = want ", no seed < " lowest
                    if (low < lowest)
                        short = short (short ? "; " : "") sprintf("a seed at %.1f", low)
                }
                printf "| %s | %d | %.1f [%.1f] | %.1f | %s | %s | %.1f | %s |\n", id, n, f, low, b,
                    want, published, (metric == "best") ? b : f, short ? "no: " short : "yes"
            }' "$runs/$env"/*/s*/eval.csv
    done
    echo
fi
if [ ${#dirs[@]} -gt 1 ]; then
    echo "### Every env"
    echo
    echo '```'
    echo "cinder report ${dirs[*]}"
    echo '```'
    echo
    # The envs' targets differ, so this table has none; each env's own table has its own.
    "$cinder" report "${dirs[@]}"
    echo
fi
for env in "${envs[@]}"; do
    dir="$runs/$env"
    config="$(config_of "$env")"
    [ -d "$dir" ] || { echo "_(runs missing: $dir)_"; echo; continue; }
    id=$(sed -n 's/^id = "\(.*\)"/\1/p' "$config")
    echo "### $id"
    echo
    echo '```'
    echo "cinder report $dir"
    echo '```'
    echo
    "$cinder" report "$dir"
    echo
    for ext in svg png; do
        "$cinder" plot "$dir" --out "$figs/$env.$ext" --title "$id: PPO, $config" \
            >/dev/null
    done
    echo "![$id: PPO](${figs#docs/}/$env.svg)"
    echo
done

# The 1M-step training time per env: mean over the seeds of summary.json's wall time and its
# breakdown (two runs side by side on the two cores, one env thread each).
echo "### Training time per env (1M env steps, mean over seeds, seconds)"
echo
echo "| env | runs | wall | env stepping | inference | updates | evaluation |"
echo "|---|---:|---:|---:|---:|---:|---:|"
for env in "${envs[@]}"; do
    files=("$runs/$env"/*/s*/summary.json)
    [ -f "${files[0]}" ] || continue
    awk -v env="$env" '
        /"env":/ { gsub(/[",]/, "", $2); id = $2 }
        /"wall_s":/ { w += $2; n++ } /"env_s":/ { e += $2 } /"inference_s":/ { i += $2 }
        /"update_s":/ { u += $2 } /"eval_s":/ { v += $2 }
        END { printf "| %s | %d | %.0f | %.0f | %.0f | %.0f | %.0f |\n", id, n, w/n, e/n, i/n, u/n, v/n }
    ' "${files[@]}"
done
echo
