#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the tests and for trying the scripts:
#   scripts/slurm/local-cluster.sh start   # install (if missing), configure, start
#   scripts/slurm/local-cluster.sh status  # sinfo of the running cluster
#   scripts/slurm/local-cluster.sh stop    # stop slurmd, slurmctld and munged
# Then `export SLURM_CONF=${AIRIS_SLURM_DIR:-/tmp/airis-slurm}/slurm.conf` and use
# sbatch, squeue, scontrol as on any cluster.
#
# It runs munged, slurmctld and slurmd as root on localhost with this machine's CPUs
# and memory (`slurmd -C`), one partition `local`. The configuration works inside a
# container or VM without cgroups: process tracking by /proc (`proctrack/linuxproc`),
# no task binding (`task/none`), accounting by /proc (`jobacct_gather/linux`), jobs'
# completions in a text file (`jobcomp/filetxt`). Debian's slurm-wlm 22.05 and munge
# are installed with apt-get when missing (root only). Every file it writes is under
# AIRIS_SLURM_DIR (default /tmp/airis-slurm), and `stop` leaves them for reading.
# Any failure to start exits non-zero with the daemon's log, never silently.
set -euo pipefail
dir=${AIRIS_SLURM_DIR:-/tmp/airis-slurm}
conf="$dir/slurm.conf"
export SLURM_CONF="$conf"

fail() {
    echo "local-cluster: $*" >&2
    for log in "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/munged.log; do
        [ -f "$log" ] && { echo "--- $log (last lines)" >&2; tail -n 20 "$log" >&2; }
    done
    exit 1
}

install() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; then
        return 0
    fi
    [ "$(id -u)" = 0 ] || fail "slurm-wlm and munge are missing, and installing them needs root"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || fail "apt-get update failed"
    apt-get install -y -qq slurm-wlm munge >/dev/null || fail "apt-get install slurm-wlm munge failed"
}

configure() {
    mkdir -p "$dir/spool" "$dir/state" "$dir/munge"
    local host node
    host=$(hostname -s)
    # The node line as slurmd sees this machine (CPUs, sockets, memory).
    node=$(slurmd -C | head -n 1) || fail "slurmd -C could not read this machine"
    cat > "$conf" <<CONF
ClusterName=airis-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/jobcomp.txt
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2,bf_interval=2
MpiDefault=none
KillWait=10
$node State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
}

start_munge() {
    if munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
        return 0
    fi
    [ -f /etc/munge/munge.key ] || /usr/sbin/mungekey --create >/dev/null 2>&1 || fail "no munge key"
    mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
    if id munge >/dev/null 2>&1 && command -v runuser >/dev/null; then
        runuser -u munge -- /usr/sbin/munged --log-file="$dir/munged.log" 2>/dev/null \
            || /usr/sbin/munged --force --log-file="$dir/munged.log" || fail "munged did not start"
    else
        /usr/sbin/munged --force --log-file="$dir/munged.log" || fail "munged did not start"
    fi
    for _ in $(seq 50); do
        munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && return 0
        sleep 0.1
    done
    fail "munged started but does not answer"
}

start() {
    install
    mkdir -p "$dir"
    stop_daemons quiet
    configure
    start_munge
    slurmctld -f "$conf" || fail "slurmctld did not start"
    slurmd -f "$conf" || fail "slurmd did not start"
    local host
    host=$(hostname -s)
    for _ in $(seq 100); do
        state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
        case "$state" in
            idle*|mixed*|allocated*) echo "local-cluster: up (node $host $state; SLURM_CONF=$conf)"; return 0 ;;
        esac
        sleep 0.2
    done
    fail "the node never came up (state: ${state:-none})"
}

stop_daemons() {
    local file pid
    for file in "$dir/slurmd.pid" "$dir/slurmctld.pid"; do
        pid=$(cat "$file" 2>/dev/null || true)
        if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        fi
        rm -f "$file"
    done
    [ "${1:-}" = quiet ] || echo "local-cluster: stopped (files kept in $dir)"
}

case "${1:-}" in
    start) start ;;
    stop) stop_daemons ;;
    status) sinfo ;;
    *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
