#!/usr/bin/env bash
# `cinder tune --storage postgres://...` against a real PostgreSQL server: installs Debian's
# postgresql if it is missing, makes a cluster in a fresh folder (owned by the postgres user, as
# the server refuses to run as root), starts it on 127.0.0.1 at a free port, creates a database,
# then runs a tiny PPO Pendulum study of 6 trials with two worker processes (the command and one
# `cinder tune --worker DIR`), kills the second with SIGKILL once two trials are complete and it
# has claimed one, and checks in the database itself (psql) and through `--status` that every
# trial finished, that both processes ran trials, and that the killed worker's trial in flight
# (if any) was marked interrupted and replaced. Stops the server and removes the folder through a trap, even on
# failure (the folder is kept if a check failed). Prints `N passed, M failed` last.
# The binary is CINDER (default: $CARGO_TARGET_DIR or ./target, release/cinder).
# Run as root, after `cargo build --release`: scripts/postgres_tune_test.sh
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
bin="${CINDER:-${CARGO_TARGET_DIR:-$root/target}/release/cinder}"
test_name=postgres_tune_test
# shellcheck source=scripts/test_checks.sh
source "$here/test_checks.sh"

[ "$(id -u)" = 0 ] || die "run as root: the server runs as the postgres user, made by the package"
[ -x "$bin" ] || die "no cinder binary at $bin (run cargo build --release, or set CINDER)"
if ! ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1; then
    say "installing Debian's postgresql with apt-get"
    log="$(mktemp /tmp/cinder-postgres-apt.XXXXXX.log)"
    if ! command -v apt-get >/dev/null 2>&1 || ! apt-get update -q >"$log" 2>&1 \
        || ! DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            postgresql >>"$log" 2>&1; then
        tail -n 5 "$log" >&2 2>/dev/null || true
        die "cannot install postgresql with apt-get (see $log); install it by hand (Debian/Ubuntu: apt-get install postgresql)"
    fi
fi
pgbin="$(dirname "$(ls /usr/lib/postgresql/*/bin/initdb | sort -V | tail -n1)")"
id postgres >/dev/null 2>&1 || die "no postgres user (the postgresql package makes it)"
as_pg() { runuser -u postgres -- "$@"; }

work="$(mktemp -d /tmp/cinder-postgres-tune.XXXXXX)"
chmod 755 "$work"
data="$work/pgdata"
started=0
cleanup() {
    local rc=$?
    if [ "$started" = 1 ]; then
        as_pg "$pgbin/pg_ctl" -D "$data" -m immediate -w stop >/dev/null \
            || { say "could not stop the server"; failed=$((failed + 1)); }
    fi
    if [ "$failed" = 0 ] && [ "$rc" = 0 ]; then rm -rf "$work"; else say "kept $work"; fi
    echo "$passed passed, $failed failed"
    [ "$failed" = 0 ] && [ "$rc" = 0 ] || exit 1
}
trap cleanup EXIT
trap 'exit 130' INT TERM

mkdir "$data"
chown postgres "$data"
as_pg "$pgbin/initdb" -D "$data" -A trust -U postgres >"$work/initdb.log" 2>&1 \
    || die "initdb failed (see $work/initdb.log)"
port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
as_pg "$pgbin/pg_ctl" -D "$data" -l "$data/server.log" -w \
    -o "-p $port -k $data -c listen_addresses=127.0.0.1" start >/dev/null \
    || die "the server did not start (see $data/server.log)"
started=1
psql_at() { "$pgbin/psql" -h 127.0.0.1 -p "$port" -U postgres -d study -Atc "$1"; }
"$pgbin/createdb" -h 127.0.0.1 -p "$port" -U postgres study || die "createdb failed"
url="postgres://postgres@127.0.0.1:$port/study"
say "server on 127.0.0.1:$port"

cp "$bin" "$work/cinder"
cd "$work"
study=(--config "$root/configs/ppo_pendulum_no_sde.toml" --space agent.lr=loguniform:1e-4:3e-3
    --space 'nn.actor_hidden=choice:[16],[32,32]' --set env.n_envs=2 --set env.threads=1
    --set agent.n_epochs=2 --set eval.every=1024 --set eval.episodes=2 --seeds 0
    --total-steps 8192 --jobs 1 --trials 6 --pruner none --out "$work/study" --storage "$url")

./cinder tune "${study[@]}" >"$work/first.log" 2>&1 &
first=$!
t0=$SECONDS
until [ -f study/storage ] && [ "$(psql_at "SELECT COUNT(*) FROM trials" 2>/dev/null || echo 0)" -ge 1 ]; do
    [ $((SECONDS - t0)) -lt 60 ] || die "the study did not start (see $work/first.log)"
    sleep 0.2
done
check "DIR/storage names the database" grep -qx "$url" study/storage
./cinder tune --worker study --jobs 1 >"$work/second.log" 2>&1 &
second=$!
until [ "$(psql_at "SELECT COUNT(*) FROM trials WHERE state = 'complete'")" -ge 2 ] \
    && [ "$(psql_at "SELECT COUNT(*) FROM trials WHERE worker LIKE '%:$second:%'")" -ge 1 ]; do
    [ $((SECONDS - t0)) -lt 120 ] || die "no 2 complete trials, one by the second worker, after 120 s"
    sleep 0.2
done
kill -KILL "$second"
wait "$second" 2>/dev/null || true
wait "$first" || die "the first worker failed (see $work/first.log)"
# The killed worker's trials in flight are counted once the study is over, not at the kill: a
# claim it sent just before dying may still be in the server's socket buffer then, and the server
# commits it after the kill.
in_flight="$(psql_at "SELECT COUNT(*) FROM trials WHERE state <> 'complete' AND worker LIKE '%:$second:%'")"
say "killed the second worker (pid $second) with $in_flight trial(s) in flight"

check "6 trials complete in the database" \
    [ "$(psql_at "SELECT COUNT(*) FROM trials WHERE state = 'complete'")" = 6 ]
check "nothing is left running" [ "$(psql_at "SELECT COUNT(*) FROM trials WHERE state = 'running'")" = 0 ]
check "the killed worker's trial in flight is marked interrupted" \
    [ "$(psql_at "SELECT COUNT(*) FROM trials WHERE interrupted AND error LIKE '%worker is gone%'
        AND worker LIKE '%:$second:%'")" = "$in_flight" ]
check "no other trial is marked interrupted" \
    [ "$(psql_at "SELECT COUNT(*) FROM trials WHERE interrupted")" = "$in_flight" ]
check "both processes ran trials" \
    [ "$(psql_at "SELECT COUNT(DISTINCT split_part(worker, ':', 2)) FROM trials")" = 2 ]
check "every complete trial has its parameters and evaluations" \
    [ "$(psql_at "SELECT COUNT(*) FROM trials t WHERE state = 'complete' AND
        (SELECT COUNT(*) FROM params p WHERE p.trial = t.number) = 2 AND
        (SELECT COUNT(*) FROM intermediate_values v WHERE v.trial = t.number) = 9")" = 6 ]
status="$(./cinder tune --status study)" || die "cinder tune --status failed"
check "--status reads the study from PostgreSQL" \
    grep -q "$((6 + in_flight)) trials (study of 6): 6 complete, 0 pruned, $in_flight failed" <<<"$status"
best_lr="$(psql_at "SELECT p.value FROM trials t JOIN params p ON p.trial = t.number
    WHERE p.key = 'agent.lr' ORDER BY t.value DESC NULLS LAST LIMIT 1")"
check "best.toml holds the best trial's learning rate" grep -qx "lr = $best_lr" study/best.toml
check "the plots are written" [ -s study/history.svg ] && [ -s study/params.png ]
check "--status --storage reads the study without its folder" \
    bash -c "./cinder tune --status elsewhere --storage '$url' | grep -q '(study of 6): 6 complete'"
