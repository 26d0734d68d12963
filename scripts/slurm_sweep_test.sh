#!/usr/bin/env bash
# `cinder sweep --emit slurm` on a real Slurm: starts the local one-node cluster
# (scripts/slurm_cluster.sh), emits a tiny CartPole-v1 sweep (A2C with discrete actions,
# 2 learning rates x 2 seeds, 6000 steps each) as a job array, submits it with sbatch, waits for it to leave the queue (timeout
# CINDER_SLURM_SWEEP_TIMEOUT, default 120 s), then runs the same sweep with the local pool and
# checks that every task completed, that `--status` and `report` read the Slurm sweep, and that
# every run's eval.csv is byte for byte the local pool's; then emits a tiny tuning study as a job
# array of 2 workers (`cinder tune --emit slurm`), submits it and checks that both workers
# completed and the study has its 4 trials. Stops the cluster through a trap, even
# on failure, unless it was running before (then it is left running). Prints `N passed, M failed`
# last and exits nonzero if anything failed.
# The binary is CINDER (default: $CARGO_TARGET_DIR or ./target, release/cinder), copied into the
# test folder first so that a build running meanwhile cannot swap it under the jobs.
# Run as root, after `cargo build --release`: scripts/slurm_sweep_test.sh
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
cluster="$here/slurm_cluster.sh"
timeout="${CINDER_SLURM_SWEEP_TIMEOUT:-120}"
bin="${CINDER:-${CARGO_TARGET_DIR:-$root/target}/release/cinder}"
test_name=slurm_sweep_test
# shellcheck source=scripts/test_checks.sh
source "$here/test_checks.sh"

[ -x "$bin" ] || die "no cinder binary at $bin (run cargo build --release, or set CINDER)"
was_running=0
bash "$cluster" status >/dev/null 2>&1 && was_running=1
work=""
cleanup() {
    local rc=$?
    if [ "$was_running" = 0 ]; then
        bash "$cluster" stop || { say "could not stop the cluster"; failed=$((failed + 1)); }
    fi
    if [ "$failed" = 0 ] && [ -n "$work" ]; then rm -rf "$work"; elif [ -n "$work" ]; then say "kept $work"; fi
    echo "$passed passed, $failed failed"
    [ "$failed" = 0 ] && [ "$rc" = 0 ] || exit 1
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# run_array SCRIPT TASKS OUTPUT_PREFIX: submits the job array SCRIPT, waits (up to $timeout s)
# for it to leave the queue, and checks that each of its TASKS tasks completed with exit code 0
# (its output in OUTPUT_PREFIX_<i>.out).
run_array() {
    local script=$1 tasks=$2 output=$3 t0=$SECONDS job records rec i
    job="$(sbatch --parsable "$script")" || die "sbatch refused $script"
    job="${job%%;*}"
    say "submitted job array $job ($script)"
    while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
        [ $((SECONDS - t0)) -lt "$timeout" ] || die "job array $job still queued or running after $timeout s"
        sleep 0.5
    done
    say "job array $job ran in $((SECONDS - t0)) s"
    records="$(scontrol show job -o "$job")" || die "scontrol show job $job failed"
    for ((i = 0; i < tasks; i++)); do
        rec="$(grep -E "ArrayJobId=$job ArrayTaskId=$i( |$)" <<<"$records" || true)"
        check "$script: task $i completed with exit code 0 (see ${output}_$i.out)" \
            grep -q 'JobState=COMPLETED.* ExitCode=0:0' <<<"$rec"
    done
}

conf_line="$(bash "$cluster" start)" || die "the cluster did not start (see above)"
case "$conf_line" in
    "export SLURM_CONF="*) export SLURM_CONF="${conf_line#export SLURM_CONF=}" ;;
    *) die "slurm_cluster.sh start printed no 'export SLURM_CONF=' line" ;;
esac

work="$(mktemp -d /tmp/cinder-slurm-sweep.XXXXXX)"
chmod 755 "$work"
cp "$bin" "$work/cinder"
cd "$work"
spec=(--config "$root/configs/a2c_cartpole.toml" --grid agent.lr=1e-3,3e-4 --seeds 0-1
    --total-steps 6000 --set eval.every=2000 --set eval.episodes=2 --jobs 2)

./cinder sweep "${spec[@]}" --out "$work/slurm" --emit slurm --time 00:05:00 >/dev/null \
    || die "cinder sweep --emit slurm failed"
check "the array is 4 tasks, 2 at once" grep -qx '#SBATCH --array=0-3%2' slurm/sweep.sbatch
run_array slurm/sweep.sbatch 4 slurm/slurm/task
check "--status reads the Slurm sweep as done" \
    bash -c "./cinder sweep --status slurm | tail -n1 | grep -qx '4 runs: 4 done'"
check "report reads the Slurm sweep" bash -c "./cinder report slurm | grep -q '^| a2c | CartPole-v1 | 0.0003 | 2 |'"

./cinder sweep "${spec[@]}" --out "$work/local" >/dev/null 2>&1 || die "the local sweep failed"
runs=0
while IFS= read -r csv; do
    runs=$((runs + 1))
    check "${csv#local/}: the Slurm run equals the local one" cmp -s "$csv" "slurm/${csv#local/}"
done < <(find local -name eval.csv | sort)
check "the local sweep has 4 runs" [ "$runs" = 4 ]

# A tuning study as a job array of 2 workers sharing one SQLite study (one node: SQLite's locks
# hold on a local disk): 4 trials of a tiny A2C CartPole-v1 search.
tune=(--config "$root/configs/a2c_cartpole.toml" --space agent.lr=loguniform:1e-4:3e-3
    --space agent.gamma=choice:0.98,0.99 --set eval.every=2000 --set eval.episodes=2
    --total-steps 6000 --trials 4 --pruner none --out "$work/tune")
./cinder tune "${tune[@]}" --emit slurm --jobs 2 --time 00:05:00 >/dev/null \
    || die "cinder tune --emit slurm failed"
check "the tuning array is 2 worker tasks" grep -qx '#SBATCH --array=0-1' tune/tune.sbatch
check "--emit slurm made the study (4 trials, none run)" \
    bash -c "./cinder tune --status tune | grep -q '0 trials (study of 4)'"
run_array tune/tune.sbatch 2 tune/slurm/worker
check "--status reads the Slurm study as done" \
    bash -c "./cinder tune --status tune | grep -q '^.*tune: 4 trials (study of 4): 4 complete, 0 pruned, 0 failed'"
check "the study's best config is written" grep -q '^\[agent\]' tune/best.toml
