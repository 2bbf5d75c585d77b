#!/usr/bin/env bash
# Installs pdrd as a systemd service, from this source tree. Idempotent: run it again after a
# `git pull` to upgrade (the binary is replaced and the service restarted; an existing
# /etc/pdrd/pdrd.conf is kept). Needs root, or sudo.
#
#   bash deploy/install.sh            # PREFIX=/usr/local by default
#
# Installs (`cmake --install`, CMakeLists.txt's install rules): PREFIX/bin/pdrd and pdr,
# PREFIX/share/pdrd/modes-default.json, the README and protocol docs under PREFIX/share/doc/pdrd;
# then /etc/pdrd/pdrd.conf (data in /var/lib/pdrd), the system user pdrd,
# and /etc/systemd/system/pdrd.service (enabled and started when systemd runs).
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=${PREFIX:-/usr/local}

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo > /dev/null; then
    sudo="sudo"
  else
    echo "install.sh: must run as root (or with sudo installed): nothing was changed" >&2
    exit 1
  fi
fi

# Build as the calling user (the tree stays theirs); the browser test's chromium is not needed.
deploy/install-deps.sh --no-test-browser
cmake --preset release > /dev/null
cmake --build --preset release -j "$(nproc)"

if ! getent passwd pdrd > /dev/null; then
  $sudo useradd --system --user-group --home-dir /var/lib/pdrd --no-create-home \
    --shell /usr/sbin/nologin --comment "pdrd daemon" pdrd
  echo "created system user pdrd"
fi

# systemd's StateDirectory= makes it too; this is for running pdrd by hand without systemd.
$sudo install -d -m 0750 -o pdrd -g pdrd /var/lib/pdrd
$sudo cmake --install build/release --prefix "$prefix"

# The shipped defaults, with this installation's paths. The live file is the operator's: keep
# it, and leave the new defaults beside it to compare.
config=$(mktemp)
trap 'rm -f "$config"' EXIT
sed -e "s|^data-dir = .*|data-dir = /var/lib/pdrd|" \
    -e "s|^mode-model = .*|mode-model = $prefix/share/pdrd/modes-default.json|" deploy/pdrd.conf > "$config"
if [ -e /etc/pdrd/pdrd.conf ]; then
  $sudo install -D -m 0640 -g pdrd "$config" /etc/pdrd/pdrd.conf.default
  echo "kept /etc/pdrd/pdrd.conf (the new defaults are in /etc/pdrd/pdrd.conf.default)"
else
  $sudo install -D -m 0640 -g pdrd "$config" /etc/pdrd/pdrd.conf
  echo "installed /etc/pdrd/pdrd.conf"
fi
# Refuse to install a configuration the daemon would reject at start.
$sudo "$prefix/bin/pdrd" --config /etc/pdrd/pdrd.conf --print-config > /dev/null

sed -e "s|/usr/local/|$prefix/|g" deploy/pdrd.service > "$config"
$sudo install -D -m 0644 "$config" /etc/systemd/system/pdrd.service

if [ -d /run/systemd/system ]; then
  $sudo systemctl daemon-reload
  $sudo systemctl enable pdrd.service
  $sudo systemctl restart pdrd.service
  echo "pdrd is running: systemctl status pdrd, journalctl -u pdrd"
else
  echo "systemd is not running here: installed but not started (start: $prefix/bin/pdrd --config /etc/pdrd/pdrd.conf)"
fi
port=$(sed -n 's/^port = *//p' /etc/pdrd/pdrd.conf)
echo "dashboard: http://localhost:${port:-8780}/ (add ?token=DASHBOARD_TOKEN once tokens are set)"
