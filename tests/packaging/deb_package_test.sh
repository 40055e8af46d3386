#!/usr/bin/env bash
# The .deb of the tree under test (CPack DEB, packaging/): lintian without errors, then installed
# by dpkg into a throwaway root with its own admindir (no container; maintainer scripts run
# chrootless with DPKG_ROOT): the user made by sysusers, an existing database left as it was, the
# conffiles declared, every document, example, monitoring file, manual page and completion in
# place, and the installed uvdosed accepting the installed configuration and every example.
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "deb: $*"; exit 1; }
SECONDS=0
step() { printf 'deb: %-32s at %3d s\n' "$1" "$SECONDS"; }

# gzip (CPack 3.25's default for DEB, said here so a later default such as xz does not slow the test).
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/out" -D CPACK_DEBIAN_COMPRESSION_TYPE=gzip \
  >"$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log"; fail "cpack failed"; }
deb=$(ls "$tmp"/out/*.deb)
step "cpack $(basename "$deb")"

# Errors fail the test; warnings are printed for the reader.
lintian --fail-on error --tag-display-limit 0 --allow-root "$deb" >"$tmp/lintian.log" 2>&1 || {
  cat "$tmp/lintian.log"; fail "lintian reported errors"; }
sed 's/^/lintian: /' "$tmp/lintian.log"
step lintian

fields=$(dpkg-deb -f "$deb" Depends)
for dep in libjs-three systemd libsqlite3-0 libembree3-3 libmodbus5 libserialport0 libc6; do
  grep -Eq "(^|, )$dep( |,|$)" <<<"$fields" || fail "Depends lacks $dep: $fields"
done
for script in postinst postrm conffiles; do
  dpkg-deb --info "$deb" "$script" >/dev/null 2>&1 || fail "no $script in the control archive"
done

# A throwaway root with an empty dpkg database, and a station database from "before".
root=$tmp/root
mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates" "$root/var/lib/uvdose" "$root/etc"
touch "$root/var/lib/dpkg/status"
printf 'not a real database: postinst must not touch it\n' >"$root/var/lib/uvdose/uvdose.db"
before=$(sha256sum <"$root/var/lib/uvdose/uvdose.db")
dpkg_root=(dpkg --root="$root" --admindir="$root/var/lib/dpkg" --force-script-chrootless --force-depends
           --log=/dev/null)
[ "$(id -u)" -eq 0 ] || dpkg_root+=(--force-not-root)
"${dpkg_root[@]}" -i "$deb" >"$tmp/dpkg.log" 2>&1 || { cat "$tmp/dpkg.log"; fail "dpkg -i into the root failed"; }
step "dpkg --root -i"
grep -q '^uvdose:' "$root/etc/passwd" || fail "postinst made no uvdose user (sysusers)"
grep -Eq '^dialout:.*uvdose' "$root/etc/group" || fail "uvdose is not in dialout"
[ "$(sha256sum <"$root/var/lib/uvdose/uvdose.db")" = "$before" ] || fail "postinst changed the existing database"
conffiles=$("${dpkg_root[@]}" -s uvdose | sed -n '/^Conffiles:/,/^[A-Z]/p')
for f in /etc/uvdose/uvdosed.toml /etc/uvdose/profiles/gardener.toml; do
  grep -q " $f " <<<"$conffiles" || fail "$f is not a conffile"
done

share=$root/usr/share
for f in "$src"/README.md "$src"/docs/*.md; do
  [ -f "$share/doc/uvdose/$(basename "$f")" ] || fail "document $(basename "$f") not installed"
done
for f in copyright changelog.Debian.gz; do [ -f "$share/doc/uvdose/$f" ] || fail "no $f"; done
# The synthetic archive samples the documents' commands read, beside the documents.
samples=$(cd "$src/docs" && find samples -type f)
[ -n "$samples" ] || fail "no docs/samples in the source tree"
for f in $samples; do  # the samples' names have no spaces
  cmp -s "$src/docs/$f" "$share/doc/uvdose/$f" || fail "sample $f not installed as shipped"
done
for f in prometheus/uvdose-stations.yml prometheus/uvdose-rules.yml grafana/uvdose-dashboard.json; do
  [ -f "$share/uvdose/$f" ] || fail "monitoring file $f not installed"
done
for f in man1/uvdose.1.gz man8/uvdosed.8.gz man5/uvdosed.toml.5.gz; do
  [ -f "$share/man/$f" ] || fail "no manual page $f"
done
for f in uvdose uvdosed; do [ -f "$share/bash-completion/completions/$f" ] || fail "no bash completion for $f"; done
for f in lib/systemd/system/uvdosed.service lib/sysusers.d/uvdose.conf lib/tmpfiles.d/uvdose.conf; do
  [ -f "$root/usr/$f" ] || fail "no /usr/$f"
done
# The installed files name installed places, not the source tree's.
if grep -rnE '(^|[ (`])(config|docs)/[a-z]' "$root/etc/uvdose" "$share/uvdose/examples"; then
  fail "installed configuration names source-tree paths (above)"
fi

# The installed daemon accepts the installed configuration and every installed example there.
uvdosed=$root/usr/bin/uvdosed
"$uvdosed" --check-config "$root/etc/uvdose/uvdosed.toml" || fail "check-config refused /etc/uvdose/uvdosed.toml"
n=0
for example in "$share"/uvdose/examples/*.toml; do
  "$uvdosed" --check-config "$example" || fail "check-config refused the installed $(basename "$example")"
  n=$((n + 1))
done
[ "$n" -ge 5 ] || fail "only $n examples installed"
step "check-config ($n examples)"

# Again over itself (an upgrade's path), then removed and purged: the database stays.
"${dpkg_root[@]}" -i "$deb" >"$tmp/dpkg2.log" 2>&1 || { cat "$tmp/dpkg2.log"; fail "reinstall failed"; }
"${dpkg_root[@]}" --purge uvdose >"$tmp/dpkg3.log" 2>&1 || { cat "$tmp/dpkg3.log"; fail "purge failed"; }
[ ! -e "$root/usr/bin/uvdosed" ] || fail "purge left /usr/bin/uvdosed"
[ "$(sha256sum <"$root/var/lib/uvdose/uvdose.db")" = "$before" ] || fail "remove or purge touched the database"
step "reinstall, purge"
echo "deb: $(basename "$deb") $(du -h "$deb" | cut -f1): lintian clean of errors, installed, configuration and $n examples checked"
