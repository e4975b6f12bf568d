#!/usr/bin/env bash
# Stop the test cluster started by start_cluster.sh and remove its STATE_DIR.
#
#   tests/slurm/stop_cluster.sh [STATE_DIR]     (default: /tmp/hybridbalance-slurm)
#   KEEP_STATE=1 tests/slurm/stop_cluster.sh    (keep the logs for inspection)
#
# Only the processes named in STATE_DIR/run/*.pid are signalled (TERM, then KILL after
# STOP_TIMEOUT seconds, default 20). Safe to run twice or after a failed start.
set -uo pipefail

STATE_DIR=${1:-${SLURM_TEST_STATE_DIR:-/tmp/hybridbalance-slurm}}
STOP_TIMEOUT=${STOP_TIMEOUT:-20}
[ -d "$STATE_DIR" ] || { echo "stop_cluster.sh: no $STATE_DIR, nothing to stop"; exit 0; }

if [ -f "$STATE_DIR/slurm.conf" ]; then
    export SLURM_CONF="$STATE_DIR/slurm.conf"
    # Cancel leftover jobs first, so their processes do not outlive slurmd.
    timeout 10 scancel --full --quiet --user=root >/dev/null 2>&1 || true
fi

stop_pid() {
    local name=$1 pidfile="$STATE_DIR/run/$1.pid" pid
    [ -s "$pidfile" ] || return 0
    pid=$(cat "$pidfile")
    kill -0 "$pid" 2>/dev/null || { rm -f "$pidfile"; return 0; }
    kill -TERM "$pid" 2>/dev/null
    local deadline=$((SECONDS + STOP_TIMEOUT))
    while kill -0 "$pid" 2>/dev/null; do
        if [ "$SECONDS" -ge "$deadline" ]; then
            echo "stop_cluster.sh: $name ($pid) ignored TERM for ${STOP_TIMEOUT}s; killing" >&2
            kill -KILL "$pid" 2>/dev/null
            break
        fi
        sleep 0.2
    done
    rm -f "$pidfile"
}

# Compute daemon first, controller next, authentication last.
stop_pid slurmd
stop_pid slurmctld
stop_pid munged

# Remove the /etc/slurm symlinks only if they point into this STATE_DIR.
STATE_ABS=$(cd "$STATE_DIR" && pwd)
for name in slurm.conf cgroup.conf; do
    link=/etc/slurm/$name
    if [ -L "$link" ] && [ "$(readlink "$link")" = "$STATE_ABS/$name" ]; then
        rm -f "$link"
    fi
done

if [ "${KEEP_STATE:-0}" = 1 ]; then
    echo "stop_cluster.sh: cluster stopped; state kept in $STATE_DIR"
else
    rm -rf "$STATE_DIR"
    echo "stop_cluster.sh: cluster stopped; $STATE_DIR removed"
fi
