#!/usr/bin/env bash
# Throughput of `cinder sweep` with 2 jobs against 1 (docs/benchmarks.md): the same 4-run PPO
# Pendulum sweep, one run at a time and two at a time, alternating for ROUNDS rounds, each into
# a fresh folder. Prints the load average before each sweep, the wall times and the ratio.
#
#   scripts/bench_sweep_jobs.sh [ROUNDS] [STEPS]     # defaults: 3 rounds, 40960 env steps per run
set -euo pipefail
cd "$(dirname "$0")/.."
cinder="${CINDER:-target/release/cinder}"
rounds="${1:-3}"
steps="${2:-40960}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

timed_sweep() { # JOBS OUT -> prints seconds
    local start end
    start=$(date +%s.%N)
    "$cinder" sweep --config configs/ppo_pendulum_no_sde.toml --grid agent.clip_range=0.1,0.2 \
        --seeds 0-1 --total-steps "$steps" --set env.threads=1 --jobs "$1" --out "$2" >/dev/null 2>&1
    end=$(date +%s.%N)
    echo "$end - $start" | bc
}

echo "round  load(1 job)  1 job s  load(2 jobs)  2 jobs s  ratio"
for r in $(seq 1 "$rounds"); do
    l1=$(cut -d' ' -f1 /proc/loadavg)
    t1=$(timed_sweep 1 "$tmp/j1-$r")
    l2=$(cut -d' ' -f1 /proc/loadavg)
    t2=$(timed_sweep 2 "$tmp/j2-$r")
    printf "%5d  %11s  %7.1f  %12s  %8.1f  %5.2f\n" "$r" "$l1" "$t1" "$l2" "$t2" \
        "$(echo "$t1 / $t2" | bc -l)"
done
