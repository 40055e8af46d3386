#!/usr/bin/env bash
# systemd-analyze verify on the shipped unit (ExecStart pointed at the built binary, since
# verify checks that it exists), plus the hardening options the project promises.
set -euo pipefail
unit_dir=$1
bin=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed "s|/usr/bin/uvdosed|$bin|" "$unit_dir/uvdosed.service" > "$tmp/uvdosed.service"
out=$(systemd-analyze verify "$tmp/uvdosed.service" 2>&1) || { echo "$out"; exit 1; }
if [ -n "$out" ]; then echo "systemd-analyze verify warned:"; echo "$out"; exit 1; fi
for opt in Type=notify WatchdogSec= Restart=on-failure StateDirectory=uvdose SupplementaryGroups=dialout \
           DeviceAllow= ProtectSystem=strict NoNewPrivileges=yes RestrictAddressFamilies=; do
  grep -q "^$opt" "$unit_dir/uvdosed.service" || { echo "missing $opt"; exit 1; }
done
grep -q '^u uvdose ' "$unit_dir/uvdose.sysusers"
echo "uvdosed.service verifies"
