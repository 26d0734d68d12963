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
