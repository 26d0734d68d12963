#!/usr/bin/env bash
# A real one-node Slurm cluster on localhost, for testing `cinder sweep --emit slurm` scripts
# with the real sbatch/squeue/scontrol (Debian's slurm-wlm and munge), not a mock:
#   scripts/slurm_cluster.sh start    install slurm-wlm + munge if missing, write the config, start
#                                     munged, slurmctld and slurmd as root, wait until the node is idle
#   scripts/slurm_cluster.sh status   sinfo (and squeue) of this cluster; exit 1 if it is not up
#   scripts/slurm_cluster.sh stop     cancel its jobs, stop the daemons it started (by pid file)
# Every command is idempotent. Everything lives in one state folder, CINDER_SLURM_DIR (default
# /tmp/cinder-slurm): slurm.conf, a private munge key and socket, spool, pid and log files. Nothing
# in /etc is written or read by the daemons (a system munged or slurmd, if any, is left alone), and
# the cluster listens on its own ports (CINDER_SLURM_PORT, default 16817, and the next one), so it
# cannot clash with a real Slurm on the same machine. Clients need
#   export SLURM_CONF=$CINDER_SLURM_DIR/slurm.conf
# which `start` prints. Why this is minimal: no accounting database (slurmdbd/MariaDB) is needed for
# sbatch/squeue/scontrol, so accounting is off and `sacct` does not work; finished jobs are listed in
# log/jobcomp.log instead (jobcomp/filetxt) and stay in `scontrol show job` for MinJobAge (5 min).
# No cgroups (proctrack/linuxproc, task/none), so it runs in containers and VMs without a cgroup
# tree or systemd. Must run as root (the daemons run as root, SlurmUser=root).
set -euo pipefail

dir="${CINDER_SLURM_DIR:-/tmp/cinder-slurm}"
case "$dir" in /*) ;; *) dir="$PWD/$dir" ;; esac # slurm.conf needs absolute paths
ctld_port="${CINDER_SLURM_PORT:-16817}"
d_port=$((ctld_port + 1))
conf="$dir/slurm.conf"
export SLURM_CONF="$conf"

say() { echo "slurm_cluster: $*" >&2; }
die() { say "error: $*"; exit 1; }

# Pid from pid file $1 if that process is alive and its name is $2, else nothing.
live_pid() {
    local pid
    [ -f "$1" ] || return 0
    pid="$(tr -dc 0-9 <"$1")"
    [ -n "$pid" ] && [ -r "/proc/$pid/comm" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ] \
        && echo "$pid"
    return 0
}
munged_pid() { live_pid "$dir/munge/munged.pid" munged; }
ctld_pid() { live_pid "$dir/run/slurmctld.pid" slurmctld; }
slurmd_pid() { live_pid "$dir/run/slurmd.pid" slurmd; }

node_state() { sinfo -h -N -o %t 2>/dev/null | head -n1 || true; }

# All three daemons alive and the node usable (idle, or running jobs).
cluster_up() {
    [ -n "$(munged_pid)" ] && [ -n "$(ctld_pid)" ] && [ -n "$(slurmd_pid)" ] || return 1
    case "$(node_state)" in idle | mix | alloc | comp) return 0 ;; *) return 1 ;; esac
}

last_logs() {
    local f
    for f in "$dir"/munge/munged.log "$dir"/log/slurmctld.log "$dir"/log/slurmd.log "$dir"/log/*.stderr; do
        [ -s "$f" ] || continue
        say "--- last lines of $f:"
        tail -n 15 "$f" >&2
    done
}

install_if_missing() {
    local missing=0 b
    for b in munged mungekey munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
        command -v "$b" >/dev/null 2>&1 || missing=1
    done
    [ "$missing" = 0 ] && return 0
    say "installing slurm-wlm and munge with apt-get"
    if ! command -v apt-get >/dev/null 2>&1 \
        || ! apt-get update -q >"$dir/log/apt.log" 2>&1 \
        || ! DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            slurm-wlm munge >>"$dir/log/apt.log" 2>&1; then
        tail -n 5 "$dir/log/apt.log" >&2 2>/dev/null || true
        die "cannot install slurm-wlm and munge with apt-get (see $dir/log/apt.log); install them by hand (Debian/Ubuntu: apt-get install slurm-wlm munge)"
    fi
}

write_config() {
    local host hw
    host="$(hostname -s)"
    [ -n "$host" ] || die "hostname -s printed nothing"
    # The node's real hardware as slurmd sees it (CPUs, sockets, cores, threads, RealMemory), so
    # slurmd never finds it smaller than configured (which would drain the node). Run without a
    # config: it must not read one from /etc.
    hw="$(env -u SLURM_CONF slurmd -C 2>/dev/null | head -n1 | tr ' ' '\n' \
        | grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' | tr '\n' ' ')"
    case "$hw" in
        *CPUs=*RealMemory=*) ;;
        *) hw="CPUs=$(nproc) RealMemory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024))" ;;
    esac
    : >"$dir/plugstack.conf"
    cat >"$conf.new" <<EOF
# Written by scripts/slurm_cluster.sh: a one-node cluster on localhost. Edits are overwritten.
ClusterName=cinder
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket.2
StateSaveLocation=$dir/spool/ctld
SlurmdSpoolDir=$dir/spool/d
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
PlugStackConfig=$dir/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.log
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
MinJobAge=300
KillWait=5
InactiveLimit=0
SlurmdTimeout=300
NodeName=$host NodeHostname=$host NodeAddr=127.0.0.1 ${hw}State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    mv "$conf.new" "$conf"
}

start() {
    [ "$(id -u)" = 0 ] || die "must run as root (the daemons run as root)"
    mkdir -p "$dir/log" "$dir/run" "$dir/spool/ctld" "$dir/spool/d" "$dir/munge"
    # munged refuses a socket whose folder is not reachable by all, or a key folder writable by
    # others: the state folder and munge/ are root's and 0755, the key 0600.
    chmod 755 "$dir" "$dir/munge"
    export PATH="$PATH:/usr/sbin:/sbin"
    install_if_missing

    if cluster_up; then
        say "already running ($(slurmd -V))"
        echo "export SLURM_CONF=$conf"
        return 0
    fi
    # A partly running cluster (one daemon died) is restarted whole, from a fresh config.
    stop_daemons quiet

    write_config
    if [ ! -s "$dir/munge/munge.key" ]; then
        mungekey --create --keyfile="$dir/munge/munge.key" >/dev/null 2>&1 \
            || dd if=/dev/urandom of="$dir/munge/munge.key" bs=1 count=1024 status=none
    fi
    chown root:root "$dir/munge/munge.key"
    chmod 600 "$dir/munge/munge.key"

    munged --force --socket="$dir/munge/munge.socket.2" --key-file="$dir/munge/munge.key" \
        --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" \
        --log-file="$dir/munge/munged.log" 2>"$dir/log/munged.stderr" \
        || { last_logs; die "munged did not start"; }
    munge -S "$dir/munge/munge.socket.2" -n | unmunge -S "$dir/munge/munge.socket.2" >/dev/null 2>&1 \
        || { last_logs; die "munge does not work on $dir/munge/munge.socket.2"; }

    # -c: start from a clean state (no jobs left over from an earlier run).
    slurmctld -c -f "$conf" 2>"$dir/log/slurmctld.stderr" || { last_logs; die "slurmctld did not start"; }
    slurmd -c -f "$conf" -N "$(hostname -s)" 2>"$dir/log/slurmd.stderr" || { last_logs; die "slurmd did not start"; }

    local t0=$SECONDS state=""
    while [ $((SECONDS - t0)) -lt 60 ]; do
        state="$(node_state)"
        [ "$state" = idle ] && break
        # A node that came up drained or down once slurmd registered is told to resume.
        case "$state" in drain* | down*) scontrol update nodename="$(hostname -s)" state=resume >/dev/null 2>&1 || true ;; esac
        [ -n "$(ctld_pid)" ] || { sleep 1; [ -n "$(ctld_pid)" ] || { last_logs; die "slurmctld exited"; }; }
        [ -n "$(slurmd_pid)" ] || { sleep 1; [ -n "$(slurmd_pid)" ] || { last_logs; die "slurmd exited"; }; }
        sleep 0.5
    done
    if [ "$state" != idle ]; then
        sinfo -N -l >&2 2>/dev/null || true
        last_logs
        die "the node did not become idle within 60 s (state: '${state:-no answer from slurmctld}')"
    fi
    say "up in $((SECONDS - t0)) s: $(slurmd -V), node $(hostname -s), partition debug, state folder $dir"
    echo "export SLURM_CONF=$conf"
}

# Sends SIGTERM to pids "$@" at once (each daemon takes ~2 s to exit) and waits up to 10 s for
# them to exit, then kills what is left.
stop_pids() {
    local pid left
    [ "$#" -gt 0 ] || return 0
    kill -TERM "$@" 2>/dev/null || true
    for _ in $(seq 1 40); do
        left=""
        for pid in "$@"; do kill -0 "$pid" 2>/dev/null && left="$left $pid"; done
        [ -z "$left" ] && return 0
        sleep 0.25
    done
    say "killing$left (did not exit on SIGTERM)"
    # shellcheck disable=SC2086 # a list of pids
    kill -KILL $left 2>/dev/null || true
}

# Job step daemons (slurmstepd) this cluster's slurmd started: they carry our SLURM_CONF.
our_stepds() {
    local p
    for p in /proc/[0-9]*; do
        [ "$(cat "$p/comm" 2>/dev/null)" = slurmstepd ] || continue
        { tr '\0' '\n' <"$p/environ"; } 2>/dev/null | grep -qx "SLURM_CONF=$conf" && echo "${p#/proc/}"
    done
    return 0
}

stop_daemons() {
    local mode="${1:-}" any=0
    if [ -n "$(ctld_pid)" ]; then
        # Cancel this cluster's jobs first, so no job is left running after the daemons stop.
        local jobs
        jobs="$(timeout 10 squeue -h -o %A 2>/dev/null | tr '\n' ' ' || true)"
        if [ -n "${jobs// /}" ]; then
            # shellcheck disable=SC2086 # a list of job ids
            scancel --full $jobs 2>/dev/null || true
            for _ in $(seq 1 20); do
                [ -z "$(timeout 10 squeue -h -o %A 2>/dev/null || true)" ] && break
                sleep 0.5
            done
        fi
    fi
    # shellcheck disable=SC2046 # word splitting of the pid lists is meant
    set -- $(slurmd_pid) $(ctld_pid) $(our_stepds) $(munged_pid)
    [ "$#" -gt 0 ] && any=1
    stop_pids "$@"
    rm -f "$dir/run/slurmctld.pid" "$dir/run/slurmd.pid" "$dir/munge/munged.pid"
    if [ "$mode" != quiet ]; then
        if [ "$any" = 1 ]; then say "stopped (logs kept in $dir/log)"; else say "not running"; fi
    fi
}

status() {
    if [ -z "$(ctld_pid)" ]; then
        say "not running (no slurmctld for $conf)"
        return 1
    fi
    echo "export SLURM_CONF=$conf"
    sinfo
    squeue
}

case "${1:-}" in
    start) start ;;
    stop) if [ -d "$dir" ]; then stop_daemons; else say "not running"; fi ;;
    status) status ;;
    *) echo "usage: $0 start|stop|status   (state folder: \$CINDER_SLURM_DIR, default /tmp/cinder-slurm)" >&2; exit 2 ;;
esac
