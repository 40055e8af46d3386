#!/usr/bin/env bash
# `cmake --install` into a staging root (DESTDIR): programs, systemd unit and sysusers file,
# default configuration and profiles, dashboard, examples and docs in the standard places; the
# unit names the installed paths and verifies; the installed daemon accepts the installed config.
set -euo pipefail
build=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
DESTDIR=$tmp cmake --install "$build" >"$tmp/install.log"
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
root=$tmp$prefix
fail() { echo "install: $*"; exit 1; }
for exe in uvdosed uvdose; do [ -x "$root/bin/$exe" ] || fail "no executable $prefix/bin/$exe"; done
unit=$root/lib/systemd/system/uvdosed.service
[ -f "$unit" ] || fail "no unit at $prefix/lib/systemd/system/uvdosed.service"
[ -f "$root/lib/sysusers.d/uvdose.conf" ] || fail "no sysusers file at $prefix/lib/sysusers.d/uvdose.conf"
grep -q "^ExecStart=$prefix/bin/uvdosed --config " "$unit" || fail "unit does not start $prefix/bin/uvdosed: $(grep ExecStart= "$unit")"
config=$(sed -n 's/^ExecStart=.* --config \([^ ]*\).*/\1/p' "$unit")
# The system configuration directory: /etc for the prefix /usr, <prefix>/etc otherwise.
if [ "$prefix" = /usr ]; then want=/etc/uvdose/uvdosed.toml; else want=$prefix/etc/uvdose/uvdosed.toml; fi
[ "$config" = "$want" ] || fail "unit reads $config, expected $want"
[ -f "$tmp$config" ] || fail "no default configuration at $config"
for p in construction_worker gardener office_lunch_break beach_leisure mountain_guide_snow; do
  [ -f "$tmp$(dirname "$config")/profiles/$p.toml" ] || fail "no profile $p.toml beside $config"
done
for f in index.html dashboard.js dashboard.css; do [ -f "$root/share/uvdose/web/$f" ] || fail "no dashboard file $f"; done
for f in modbus-tcp modbus-rtu serial-logger payerne; do [ -f "$root/share/uvdose/examples/$f.toml" ] || fail "no example $f.toml"; done
for f in README.md profiles.md instruments.md performance.md; do [ -f "$root/share/doc/uvdose/$f" ] || fail "no doc $f"; done
# The installed unit verifies once its paths point into the staging root.
sed "s|$prefix/bin/uvdosed|$root/bin/uvdosed|" "$unit" >"$tmp/uvdosed.service"
out=$(systemd-analyze verify "$tmp/uvdosed.service" 2>&1) || { echo "$out"; exit 1; }
[ -z "$out" ] || fail "systemd-analyze verify warned: $out"
# The installed daemon with the installed configuration and profiles (relative to it).
"$root/bin/uvdosed" --check-config "$tmp$config" >"$tmp/check.log" 2>&1 || { cat "$tmp/check.log"; fail "check-config refused $config"; }
echo "installed under $prefix: programs, unit, sysusers, configuration, profiles, dashboard, examples, docs"
