#!/usr/bin/env bash
# Build the glTF test files, tests/fixtures/gltf/, with the pinned npm packages in
# scripts/gltf-fixtures/ (glTF Transform, Google's Draco for glTF, meshoptimizer; exact versions
# in package.json, the whole tree in package-lock.json). The output is committed: the tests need
# neither npm nor the network. Rerun this only after changing scripts/gltf-fixtures/, then commit
# the files with it.
#   scripts/make-gltf-fixtures.sh          install exactly the lockfile (npm ci) and build
#   scripts/make-gltf-fixtures.sh --check  also fail if the committed files differ from a build
set -euo pipefail
cd "$(dirname "$0")/.."

SRC=scripts/gltf-fixtures
OUT=tests/fixtures/gltf

command -v npm >/dev/null 2>&1 || { echo "make-gltf-fixtures: npm (Node 18 or newer) is needed" >&2; exit 1; }
(cd "$SRC" && npm ci --no-audit --no-fund --ignore-scripts)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
node "$SRC/make.mjs" "$tmp" >/dev/null

if [ "${1:-}" = "--check" ]; then
  if ! diff -rq "$tmp" "$OUT"; then
    echo "make-gltf-fixtures: $OUT is not what the pinned packages build; run $0" >&2
    exit 1
  fi
  echo "make-gltf-fixtures: $OUT matches a fresh build"
  exit 0
fi
rm -rf "$OUT"
mkdir -p "$OUT"
cp "$tmp"/* "$OUT"/
echo "make-gltf-fixtures: wrote $(ls "$OUT" | wc -l) files into $OUT ($(du -sk "$OUT" | cut -f1) KiB)"
