#!/usr/bin/env bash
# Means of train.csv's diagnostics over windows of env steps, pooled over the given runs' updates:
# learning rate at the window's end, approximate KL, clip fraction, entropy, explained variance and
# epochs per update, as a Markdown table. The numbers behind docs/results.md's 3M diagnosis.
#
#   scripts/train_windows.sh 250000 runs/walker_3m/base/s0 runs/walker_3m/base/s1
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: scripts/train_windows.sh WINDOW_STEPS RUN..." >&2; exit 2; }
window=$1
shift
files=()
for run in "$@"; do files+=("$run/train.csv"); done
awk -F, -v w="$window" '
    FNR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    {
        b = int(($1 - 1) / w); n[b]++; if (b > last) last = b
        lr[b] = $col["lr"]; kl[b] += $col["approx_kl"]; cf[b] += $col["clip_fraction"]
        ent[b] += $col["entropy"]; ev[b] += $col["explained_variance"]; ep[b] += $col["epochs"]
    }
    END {
        print "| env steps | lr at the end | approx KL | clip fraction | entropy | explained variance | epochs |"
        print "|---|---:|---:|---:|---:|---:|---:|"
        for (b = 0; b <= last; b++) if (n[b])
            printf "| %g–%gM | %.2e | %.4f | %.3f | %.2f | %.3f | %.1f |\n", b * w / 1e6, (b + 1) * w / 1e6,
                lr[b], kl[b] / n[b], cf[b] / n[b], ent[b] / n[b], ev[b] / n[b], ep[b] / n[b]
    }
' "${files[@]}"
