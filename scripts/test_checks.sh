# Sourced by the tests that are scripts (scripts/postgres_tune_test.sh,
# scripts/slurm_sweep_test.sh): `say`, `check` and `die`, counting into `passed` and `failed`.
# The sourcing script sets `test_name` first; its EXIT trap prints the counts.
passed=0 failed=0

say() { echo "$test_name: $*" >&2; }
check() { # check DESCRIPTION COMMAND...: runs COMMAND, counts and reports the result
    local what=$1
    shift
    if "$@"; then
        passed=$((passed + 1))
    else
        failed=$((failed + 1))
        say "FAILED: $what"
    fi
}
die() {
    say "FAILED: $*"
    failed=$((failed + 1))
    exit 1
}
