#!/usr/bin/env bash
# The GPU check, one short script for a machine with a GPU: list the EGL devices,
# render every preset on the first one that is not llvmpipe, and compare each with its llvmpipe
# golden at the regression tolerance (tests/golden/README.md). What it writes, under the folder
# given (default: $OUT/gpu-check, else ./gpu-check):
#   devices.txt, devices.json   every EGL device, its renderer, version and limits
#   regress.txt                 the regression table as printed (status, % of pixels differing)
#   gpu-vs-llvmpipe.json        per preset: status, fraction differing, max channel difference
#   report/                     actual and diff images of the presets that differ past tolerance
# Differences are the finding, not a failure: the script exits 0 once the comparison ran, 1
# only when there is no GPU to compare. It needs the project's environment already built
# (./run.sh test does it); a machine that reaches no package index gets it carried along.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-${OUT:-.}/gpu-check}
py=${TOONLAB_PYTHON:-.venv/bin/python}
mkdir -p "$out"
export PYTHONPATH=$PWD

"$py" -m server.cli gl --json "$out/devices.json" | tee "$out/devices.txt"
device=$(grep -v -i 'llvmpipe\|softpipe' "$out/devices.txt" | sed -n 's/^device \([0-9]*\):.*/\1/p' | head -n 1)
if [ -z "$device" ]; then
  echo "gpu-check: no EGL device other than a software rasteriser; nothing to compare" >&2
  exit 1
fi
echo "gpu-check: rendering on EGL device $device"

TOONLAB_EGL_DEVICE=$device "$py" -m server.cli regress \
  --report "$out/report" --json "$out/gpu-vs-llvmpipe.json" --junit "$out/junit.xml" \
  | tee "$out/regress.txt"
echo "gpu-check: per-preset differences in $out/gpu-vs-llvmpipe.json"
exit 0
