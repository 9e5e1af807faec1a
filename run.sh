#!/usr/bin/env bash
# Set-up and entry point for toonlab, on a fresh Debian machine or an existing checkout:
#   ./run.sh serve [toonlab serve options]   set up, then serve http://127.0.0.1:8000
#   ./run.sh test  [pytest options]          set up (with test tools), then run the whole suite
# Each step is skipped when already done; system packages come from apt (as root or via sudo).
set -euo pipefail
cd "$(dirname "$0")"

VENV=.venv
EGL_PACKAGES=(libegl1 libegl-mesa0 libgl1-mesa-dri)
BROWSER_PACKAGES=(chromium)

say() { printf 'toonlab: %s\n' "$*" >&2; }

as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"
  elif command -v sudo >/dev/null 2>&1; then sudo "$@"
  else return 1
  fi
}

APT_UPDATED=0
apt_install() {
  command -v apt-get >/dev/null 2>&1 || return 1
  if [ "$APT_UPDATED" = 0 ]; then
    as_root apt-get update -qq || return 1
    APT_UPDATED=1
  fi
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@"
}

has_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }

# Mesa's EGL and its software rasteriser (llvmpipe), needed with or without a GPU.
missing_egl() {
  local missing=()
  has_lib 'libEGL.so.1 ' || missing+=(libegl1)
  has_lib 'libEGL_mesa.so.0 ' || missing+=(libegl-mesa0)
  compgen -G '/usr/lib/*/dri/swrast_dri.so' >/dev/null ||
    compgen -G '/usr/lib/dri/swrast_dri.so' >/dev/null || missing+=(libgl1-mesa-dri)
  printf '%s\n' "${missing[@]}"
}

ensure_egl() {
  local missing
  missing=$(missing_egl)
  [ -z "$missing" ] && return 0
  say "installing Mesa EGL packages: $missing"
  # shellcheck disable=SC2086
  if ! apt_install $missing; then
    say "missing system packages: $missing"
    say "install them with: sudo apt-get install ${EGL_PACKAGES[*]}"
    exit 1
  fi
}

find_python() {
  for py in python3.13 python3.12 python3.11 python3; do
    if command -v "$py" >/dev/null 2>&1 &&
       "$py" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
      echo "$py"; return 0
    fi
  done
  return 1
}

ensure_venv() {
  local extras=$1 py stamp want
  if ! py=$(find_python); then
    say "installing python3 (3.11 or newer is needed)"
    apt_install python3 python3-venv || { say "install Python 3.11 or newer"; exit 1; }
    py=$(find_python) || { say "Python 3.11 or newer is needed"; exit 1; }
  fi
  if [ ! -x "$VENV/bin/python" ]; then
    if ! "$py" -m venv "$VENV" 2>/dev/null; then
      rm -rf "$VENV"
      apt_install python3-venv || { say "install python3-venv"; exit 1; }
      "$py" -m venv "$VENV"
    fi
  fi
  stamp="$VENV/.toonlab-installed"
  want="$(sha256sum pyproject.toml | cut -c1-16)-$extras"
  if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    say "installing Python dependencies into $VENV"
    "$VENV/bin/python" -m pip install -q --upgrade pip
    if [ "$extras" = test ]; then
      "$VENV/bin/python" -m pip install -q -e ".[test,ray]"
    else
      "$VENV/bin/python" -m pip install -q -e .
    fi
    echo "$want" > "$stamp"
  fi
}

ensure_browser() {
  [ -x /usr/bin/chromium ] && return 0
  say "installing Chromium for the browser tests"
  apt_install "${BROWSER_PACKAGES[@]}" || { say "install chromium (apt-get install chromium)"; exit 1; }
}

# Our modules' bytecode, written now: where PYTHONDONTWRITEBYTECODE is set (as on this project's
# build machines) every start would compile them again (~60 ms of the server's start, and as
# much for each process the tests launch); compileall writes only what changed.
compile_sources() {
  "$VENV/bin/python" -m compileall -q server >/dev/null || true
}

cmd=${1:-}
shift || true
case "$cmd" in
  serve)
    ensure_egl
    ensure_venv base
    compile_sources
    exec "$VENV/bin/toonlab" serve "$@"
    ;;
  test)
    ensure_egl
    ensure_browser
    ensure_venv test
    compile_sources
    "$VENV/bin/ruff" check server tests bench
    # One test process per core (2 to 4): most tests wait on a browser, a worker or a socket, so
    # two processes on two cores take the suite from ~10.5 to ~7 minutes (bench/README.md).
    # A test file stays in one process (--dist loadfile: its module fixtures are made once).
    # TOONLAB_TEST_PROCESSES=0 runs it in this process alone.
    # Arguments that choose for themselves (-n, no xdist, a debugger) are left alone.
    workers=${TOONLAB_TEST_PROCESSES:-$(nproc)}
    case "$workers" in
      ''|*[!0-9]*) say "TOONLAB_TEST_PROCESSES must be a number (0: one process)"; exit 2 ;;
    esac
    for arg in "$@"; do
      case "$arg" in
        -n|-n*|--numprocesses*|no:xdist|--pdb|--trace) workers=0 ;;
      esac
    done
    if [ "$workers" -gt 0 ]; then
      [ "$workers" -lt 2 ] && workers=2
      [ "$workers" -gt 4 ] && workers=4
      set -- -n "$workers" --dist loadfile "$@"
    fi
    # pytest exits 5 when it collected no test: that is a failure here, as is any other non-zero.
    exec "$VENV/bin/python" -m pytest "$@"
    ;;
  *)
    echo "usage: ./run.sh serve [--host H --port P] | ./run.sh test [pytest args]" >&2
    exit 2
    ;;
esac
