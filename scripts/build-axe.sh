#!/usr/bin/env bash
# Copy the browser tests' accessibility checker, tests/browser/vendor/axe.min.js, out of the
# pinned npm package in tests/browser/axe-vendor/ (exact version in package.json, integrity in
# package-lock.json). The output is committed: the tests need neither npm nor the network. Only
# the tests load it (tests/browser/test_accessibility.py injects it); the page never does.
#   scripts/build-axe.sh          install exactly the lockfile (npm ci) and copy
#   scripts/build-axe.sh --check  also fail if the committed copy differs from the pinned one
set -euo pipefail
cd "$(dirname "$0")/.."

SRC=tests/browser/axe-vendor
OUT=tests/browser/vendor/axe.min.js

command -v npm >/dev/null 2>&1 || { echo "build-axe: npm (Node 18 or newer) is needed" >&2; exit 1; }
(cd "$SRC" && npm ci --no-audit --no-fund --ignore-scripts)

built="$SRC/node_modules/axe-core/axe.min.js"
if [ "${1:-}" = "--check" ] && ! cmp -s "$built" "$OUT"; then
  echo "build-axe: $OUT is not what the pinned axe-core ships; run scripts/build-axe.sh" >&2
  exit 1
fi
mkdir -p "$(dirname "$OUT")"
cp "$built" "$OUT"
echo "build-axe: wrote $OUT ($(wc -c <"$OUT") bytes, axe-core $(node -p "require('./$SRC/node_modules/axe-core/package.json').version"))"
