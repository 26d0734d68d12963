#!/usr/bin/env bash
# The MuJoCo suite tables and figures of docs/results.md, from the runs scripts/suite.sh made in
# runs/suite/: per env a `cinder report` table (Markdown, to stdout) and its learning curves in
# docs/suite/<env>.svg and .png. Envs whose runs are missing are skipped with a note.
#
#   scripts/suite_report.sh > /tmp/suite_tables.md
#   scripts/suite_report.sh hopper ant     # only these envs
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
figs=docs/suite
mkdir -p "$figs"
envs=("$@")
[ ${#envs[@]} -gt 0 ] || envs=(invertedpendulum reacher inverteddoublependulum swimmer hopper \
    halfcheetah ant humanoid)
for env in "${envs[@]}"; do
    dir="runs/suite/$env"
    [ -d "$dir" ] || { echo "_(runs missing: $dir)_"; echo; continue; }
    id=$(sed -n 's/^id = "\(.*\)"/\1/p' "configs/ppo_$env.toml")
    echo "### $id"
    echo
    echo '```'
    echo "cinder report $dir"
    echo '```'
    echo
    "$cinder" report "$dir"
    echo
    for ext in svg png; do
        "$cinder" plot "$dir" --out "$figs/$env.$ext" --title "$id: PPO, configs/ppo_$env.toml" \
            >/dev/null
    done
    echo "![$id: PPO](suite/$env.svg)"
    echo
done
