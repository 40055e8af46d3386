#!/bin/sh
# docs/samples/ is what scripts/make-archive-samples writes, byte for byte: the shipped synthetic
# archive files can be regenerated (and are regenerated when the simulated sky changes).
# usage: archive_samples_test.sh UVDOSE SOURCE_DIR
set -eu
uvdose=$1 src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
/usr/bin/python3 "$src/scripts/make-archive-samples" "$uvdose" "$out" >/dev/null
cp "$src/docs/samples/README.md" "$out/README.md"   # the one file written by hand
if ! diff -r "$src/docs/samples" "$out" >"$out.diff" 2>&1; then
  head -c 2000 "$out.diff"; rm -f "$out.diff"
  echo "docs/samples/ differs from what scripts/make-archive-samples writes: run" >&2
  echo "  scripts/make-archive-samples build/dev/bin/uvdose   and commit docs/samples/" >&2
  exit 1
fi
rm -f "$out.diff"
echo "docs/samples: as scripts/make-archive-samples writes them"
