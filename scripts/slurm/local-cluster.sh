#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the tests and for trying the scripts:
#   scripts/slurm/local-cluster.sh start   # install (if missing), configure, start
#   scripts/slurm/local-cluster.sh status  # sinfo of the running cluster
#   scripts/slurm/local-cluster.sh stop    # stop slurmd, slurmctld, slurmdbd and MariaDB (munged,
#                                          # the host's authentication daemon, is left running)
# Then `export SLURM_CONF=${AIRIS_SLURM_DIR:-/tmp/airis-slurm}/slurm.conf` and use
# sbatch, squeue, scontrol as on any cluster.
#
# It runs munged, a MariaDB server, slurmdbd, slurmctld and slurmd as root on
# localhost with this machine's CPUs and memory (`slurmd -C`), one partition `local`.
# The configuration works inside a container or VM without cgroups: process tracking
# by /proc (`proctrack/linuxproc`), no task binding (`task/none`), per-task usage
# (MaxRSS, CPU time) sampled from /proc every second (`jobacct_gather/linux`) and
# stored by slurmdbd in MariaDB (`accounting_storage/slurmdbd`), so `sacct` works.
# Debian's slurm-wlm 22.05, slurmdbd, munge and mariadb-server are installed with
# apt-get when missing (root only). Every file it writes, the database included, is
# under AIRIS_SLURM_DIR (default /tmp/airis-slurm), and `stop` leaves them for
# reading. The database listens on 127.0.0.1 only, on AIRIS_SLURM_DB_PORT (default
# 6833). Any failure to start exits non-zero with the daemons' logs, never silently.
set -euo pipefail
dir=${AIRIS_SLURM_DIR:-/tmp/airis-slurm}
conf="$dir/slurm.conf"
db_port=${AIRIS_SLURM_DB_PORT:-6833}
export SLURM_CONF="$conf"

fail() {
    echo "local-cluster: $*" >&2
    for log in "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/slurmdbd.log "$dir"/mariadb.log "$dir"/munged.log; do
        [ -f "$log" ] && { echo "--- $log (last lines)" >&2; tail -n 20 "$log" >&2; }
    done
    exit 1
}

install() {
    local tool missing=
    for tool in slurmctld slurmd slurmdbd munged mariadbd mariadb-install-db; do
        command -v "$tool" >/dev/null || [ -x "/usr/sbin/$tool" ] || missing="$missing $tool"
    done
    [ -z "$missing" ] && return 0
    [ "$(id -u)" = 0 ] || fail "slurm-wlm, slurmdbd, munge or mariadb-server is missing, and installing them needs root (missing:$missing)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || fail "apt-get update failed"
    apt-get install -y -qq slurm-wlm slurmdbd munge mariadb-server >/dev/null \
        || fail "apt-get install slurm-wlm slurmdbd munge mariadb-server failed"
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
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
AccountingStoragePort=6819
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
    # slurmdbd reads slurmdbd.conf beside SLURM_CONF, and refuses one others can read.
    cat > "$dir/slurmdbd.conf" <<CONF
AuthType=auth/munge
DbdHost=localhost
DbdPort=6819
SlurmUser=root
LogFile=$dir/slurmdbd.log
PidFile=$dir/slurmdbd.pid
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$db_port
StorageUser=root
StorageLoc=slurm_acct_db
CONF
    chmod 600 "$dir/slurmdbd.conf"
}

# MariaDB with its data, socket and log under $dir, on 127.0.0.1:$db_port, root
# without a password (reachable from this machine only).
start_db() {
    local db="$dir/mariadb"
    if [ ! -d "$db/mysql" ]; then
        rm -rf "$db"
        mariadb-install-db --no-defaults --datadir="$db" --user=root --auth-root-authentication-method=normal \
            --skip-test-db > "$dir/mariadb-install.log" 2>&1 || { cat "$dir/mariadb-install.log" >&2; fail "mariadb-install-db failed"; }
    fi
    mariadbd --no-defaults --datadir="$db" --user=root --bind-address=127.0.0.1 --port="$db_port" \
        --socket="$dir/mariadb.sock" --pid-file="$dir/mariadb.pid" --log-error="$dir/mariadb.log" \
        --innodb-buffer-pool-size=64M > /dev/null 2>&1 &
    for _ in $(seq 150); do
        mariadb --no-defaults -S "$dir/mariadb.sock" -u root -e 'select 1' >/dev/null 2>&1 && return 0
        sleep 0.2
    done
    fail "mariadbd did not answer on $dir/mariadb.sock"
}

start_slurmdbd() {
    slurmdbd || fail "slurmdbd did not start"
    for _ in $(seq 150); do
        sacctmgr -n list cluster >/dev/null 2>&1 && break
        sleep 0.2
    done
    sacctmgr -n list cluster >/dev/null 2>&1 || fail "slurmdbd does not answer"
    if ! sacctmgr -n -P list cluster format=cluster | grep -qx airis-local; then
        sacctmgr -i add cluster airis-local >/dev/null || fail "sacctmgr could not add the cluster"
    fi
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
    start_db
    start_slurmdbd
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
    for file in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/slurmdbd.pid" "$dir/mariadb.pid"; do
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
