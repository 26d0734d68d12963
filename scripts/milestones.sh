#!/usr/bin/env bash
# Re-evaluates every milestone snapshot (RUN/checkpoints/step_N) of the given runs with
# `cinder eval` (the run's own 20 evaluation episodes) and prints a Markdown table: one row
# per run, one column per milestone, and the mean over the runs. `CINDER` picks the binary.
#
#   scripts/milestones.sh runs/walker_3m_kl/base/s0 runs/walker_3m_kl/base/s1 ...
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
[ $# -gt 0 ] || { echo "usage: scripts/milestones.sh RUN..." >&2; exit 2; }
mapfile -t steps < <(ls "$1/checkpoints" | sed -n 's/^step_//p' | sort -n)
[ ${#steps[@]} -gt 0 ] || { echo "milestones.sh: $1/checkpoints holds no step_N" >&2; exit 2; }
label() { awk -v s="$1" 'BEGIN { printf (s >= 1e6 ? "%gM" : "%gk"), (s >= 1e6 ? s / 1e6 : s / 1e3) }'; }
printf "| run |"; for s in "${steps[@]}"; do printf " %s |" "$(label "$s")"; done; echo
printf "|---|"; for _ in "${steps[@]}"; do printf -- "---:|"; done; echo
declare -A sum
for run in "$@"; do
    printf "| %s |" "$run"
    for s in "${steps[@]}"; do
        ckpt="$run/checkpoints/step_$s"
        [ -d "$ckpt" ] || { echo "milestones.sh: $ckpt is missing" >&2; exit 2; }
        r=$("$cinder" eval --checkpoint "$ckpt" --json | sed -n 's/.*"return_mean":\([^,]*\),.*/\1/p')
        sum[$s]=$(awk -v a="${sum[$s]:-0}" -v b="$r" 'BEGIN { print a + b }')
        printf " %.1f |" "$r"
    done
    echo
done
printf "| **mean of %d** |" $#
for s in "${steps[@]}"; do awk -v a="${sum[$s]}" -v n=$# 'BEGIN { printf " **%.1f** |", a / n }'; done
echo
