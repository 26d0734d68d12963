#!/usr/bin/env bash
# Smoke test of the local one-node Slurm cluster (scripts/slurm_cluster.sh) with the real Slurm
# tools, the way `cinder sweep --emit slurm` scripts are run: starts the cluster (installing
# slurm-wlm and munge if missing), submits a job array of 4 tasks throttled to 2 at a time
# (--array=0-3%2, one CPU each) as an sbatch script, waits for it to leave the queue (timeout
# CINDER_SLURM_SMOKE_TIMEOUT, default 60 s), and checks that every task wrote its own output, that
# Slurm records each task COMPLETED with exit code 0, and that no more than 2 tasks ran at once.
# Stops the cluster through a trap, even on failure, unless it was already running before the
# test (then it is left as it was). Exits nonzero with a message saying what failed.
# No accounting database is involved: task states come from `scontrol show job`, not sacct.
# Run as root: scripts/slurm_smoke_test.sh   (state folder: CINDER_SLURM_DIR, default /tmp/cinder-slurm)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cluster="$here/slurm_cluster.sh"
timeout="${CINDER_SLURM_SMOKE_TIMEOUT:-60}"
t_start=$SECONDS

say() { echo "slurm_smoke_test: $*" >&2; }
fail() {
    if [ -n "${SLURM_CONF:-}" ]; then
        squeue >&2 2>/dev/null || true
        if [ -n "${job:-}" ]; then scontrol show job -o "$job" >&2 2>/dev/null || true; fi
        local d f
        d="$(dirname "$SLURM_CONF")/log"
        for f in "$d/slurmctld.log" "$d/slurmd.log"; do
            [ -s "$f" ] && { say "--- last lines of $f:"; tail -n 15 "$f" >&2; }
        done
    fi
    [ -n "${out:-}" ] && say "task outputs kept in $out"
    say "FAILED: $*"
    exit 1
}

was_running=0
bash "$cluster" status >/dev/null 2>&1 && was_running=1
cleanup() {
    local rc=$?
    if [ "$was_running" = 0 ]; then
        bash "$cluster" stop || { say "FAILED: could not stop the cluster"; rc=1; }
    else
        say "the cluster was running before the test: left running"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

t0=$SECONDS
conf_line="$(bash "$cluster" start)" || fail "the cluster did not start (see above)"
case "$conf_line" in
    "export SLURM_CONF="*) export SLURM_CONF="${conf_line#export SLURM_CONF=}" ;;
    *) fail "slurm_cluster.sh start printed no 'export SLURM_CONF=' line" ;;
esac
say "cluster up in $((SECONDS - t0)) s: $(sinfo -h -o '%P %D node(s) %c CPUs %t')"

out="$(mktemp -d /tmp/cinder-slurm-smoke.XXXXXX)"
chmod 755 "$out"
# A batch script like the ones `cinder sweep --emit slurm` writes: one array task per setting.
cat >"$out/smoke.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=cinder-smoke
#SBATCH --array=0-3%2
#SBATCH --cpus-per-task=1
#SBATCH --time=00:05:00
#SBATCH --output=$out/task_%a.out
#SBATCH --error=$out/task_%a.err
set -euo pipefail
echo "start \$(date +%s.%N)"
echo "task \$SLURM_ARRAY_TASK_ID of \$SLURM_ARRAY_TASK_COUNT job \$SLURM_ARRAY_JOB_ID cpus \$SLURM_CPUS_PER_TASK host \$(hostname -s)"
echo "square \$((SLURM_ARRAY_TASK_ID * SLURM_ARRAY_TASK_ID))"
sleep 2
echo "end \$(date +%s.%N)"
EOF

t0=$SECONDS
job="$(sbatch --parsable "$out/smoke.sbatch")" || fail "sbatch refused the job array"
job="${job%%;*}"
say "submitted job array $job (4 tasks, at most 2 at once)"
while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
    [ $((SECONDS - t0)) -lt "$timeout" ] || fail "job array $job still queued or running after $timeout s"
    sleep 0.5
done
wait_s=$((SECONDS - t0))

# Slurm's own record of each task (kept by slurmctld for MinJobAge after the end).
records="$(scontrol show job -o "$job")" || fail "scontrol show job $job failed"
for i in 0 1 2 3; do
    rec="$(grep -E "ArrayJobId=$job ArrayTaskId=$i( |$)" <<<"$records" || true)"
    [ -n "$rec" ] || fail "Slurm has no record of task $i of job $job"
    { grep -q 'JobState=COMPLETED' <<<"$rec" && grep -q ' ExitCode=0:0' <<<"$rec"; } \
        || fail "task $i did not complete with exit code 0: $(grep -oE 'JobState=[^ ]+|ExitCode=[^ ]+' <<<"$rec" | tr '\n' ' ')"
    f="$out/task_$i.out"
    [ -s "$f" ] || fail "task $i wrote no output ($f missing or empty)"
    grep -qx "task $i of 4 job $job cpus 1 host $(hostname -s)" "$f" \
        || fail "task $i output is wrong: $(tr '\n' '|' <"$f")"
    grep -qx "square $((i * i))" "$f" || fail "task $i computed the wrong result: $(tr '\n' '|' <"$f")"
    grep -q '^end ' "$f" || fail "task $i did not run to its end"
    [ ! -s "$out/task_$i.err" ] || fail "task $i wrote to stderr: $(head -c 500 "$out/task_$i.err")"
done

# The %2 throttle: at no time were more than 2 tasks running.
max_par="$(for i in 0 1 2 3; do
    awk '/^start /{print $2, 1} /^end /{print $2, -1}' "$out/task_$i.out"
done | sort -n -k1,1 -k2,2n | awk '{n += $2; if (n > m) m = n} END {print m}')"
[ "$max_par" -le 2 ] || fail "$max_par tasks ran at once despite --array=0-3%2"

rm -rf "$out"
say "OK: 4 of 4 array tasks completed with the right output, at most $max_par at once; array ran in ${wait_s} s, test took $((SECONDS - t_start)) s before stop"
