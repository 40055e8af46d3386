#!/usr/bin/env bash
# `uvdose mannequin` writes a PLY with zones and a zone CSV; `uvdose viewfactors` reads it back
# (and takes --posture), printing one CSV row per vertex with view factors in [0, 1].
set -euo pipefail
uvdose=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$uvdose" mannequin --posture sitting --resolution coarse -o "$tmp/body.ply" >"$tmp/summary.txt"
grep -q "^ply" "$tmp/body.ply" || fail "no PLY header"
grep -aq "property ushort zone" "$tmp/body.ply" || fail "no zone property"
grep -q "palms" "$tmp/summary.txt" || fail "summary lacks zones"
vertices=$(( $(wc -l <"$tmp/body.zones.csv") - 1 ))
[[ $vertices -gt 1500 && $vertices -lt 2500 ]] || fail "coarse mannequin has $vertices vertices"

"$uvdose" viewfactors --mesh "$tmp/body.ply" --zones "$tmp/body.zones.csv" --directions 64 --threads 1 --csv >"$tmp/vf.csv"
head -1 "$tmp/vf.csv" | grep -qx "x,y,z,nx,ny,nz,zone,f_sky,f_gnd" || fail "bad header"
rows=$(( $(wc -l <"$tmp/vf.csv") - 1 ))
[[ $rows -eq $vertices ]] || fail "$rows rows for $vertices vertices"
awk -F, 'NR > 1 && ($8 < 0 || $8 > 1 || $9 < 0 || $9 > 1 || $8 + $9 > 1.000001) { bad = 1 } END { exit bad }' "$tmp/vf.csv" \
  || fail "view factor outside [0, 1]"
awk -F, 'NR > 1 && $7 == "head_top" && $6 > 0.95 && $8 < 0.9 { bad = 1 } END { exit bad }' "$tmp/vf.csv" \
  || fail "head top does not see the sky"

"$uvdose" viewfactors --posture standing --resolution coarse --directions 32 --csv >"$tmp/vf2.csv"
[[ $(wc -l <"$tmp/vf2.csv") -gt 1500 ]] || fail "--posture run printed too few rows"
if "$uvdose" viewfactors --mesh "$tmp/missing.ply" --csv 2>"$tmp/err.txt"; then fail "missing mesh accepted"; fi
grep -q "missing.ply" "$tmp/err.txt" || fail "error does not name the file"
if "$uvdose" mannequin --posture handstand -o "$tmp/x.ply" 2>"$tmp/err2.txt"; then fail "bad posture accepted"; fi
grep -q "handstand" "$tmp/err2.txt" || fail "error does not name the posture"
echo OK
