#!/usr/bin/env bash
# Install Debian's SLURM and munge packages for the local test cluster (root, Debian/Ubuntu).
#   tests/slurm/install_slurm.sh
# The packages' init scripts do not start the daemons here (no systemd, policy-rc.d);
# start_cluster.sh starts them with its own configuration.
set -euo pipefail
[ "$(id -u)" -eq 0 ] || { echo "install_slurm.sh: must run as root" >&2; exit 1; }
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq slurm-wlm munge
