#!/usr/bin/env bash
# fabricdrape set-up, idempotent: ./setup.sh [demo|test|nightly|bench]
#
#   ./setup.sh          installs what is missing and builds; nothing else
#   ./setup.sh demo     ... then runs the main job (the example drape)
#   ./setup.sh test     ... then runs every test: C++ (ctest), Python (pytest), nightly
#   ./setup.sh bench    ... then runs the benchmarks in bench/
#
# On a fresh Debian 12 machine it installs (as root, or through sudo) the Debian packages,
# creates .venv/ from python3, installs the Python dependencies into it and builds and
# installs fabricdrape (editable: Python edits apply at once; C++ edits rebuild on the next
# run). Each step is skipped when already done, so a second run takes seconds.
set -euo pipefail
cd "$(dirname "$0")"
ROOT=$(pwd)

say() { printf '[setup] %s\n' "$*"; }

DEBS=(build-essential cmake ninja-build git pkg-config python3 python3-dev python3-venv
      libsimbody-dev libeigen3-dev libsundials-dev libcgal-dev libassimp-dev libgmp-dev
      libmpfr-dev libboost-dev libgtest-dev
      libopenblas0-pthread  # an optimised BLAS behind Simbody's LAPACK
      libegl1 libgl1-mesa-dri libosmesa6)  # headless rendering: Mesa EGL, OSMesa fallback
PY_DEPS=("pybind11>=3,<4" "numpy>=1.26" "pytest>=7" "scikit-build-core>=0.10"
         "vtk>=9.4,<10" "pillow>=10"
         "scikit-image>=0.22")  # marching cubes of the mannequin generator

# --- Debian packages --------------------------------------------------------------------------
missing=()
for p in "${DEBS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  say "installing Debian packages: ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
    SUDO=sudo
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  say "Debian packages present"
fi

# --- Python virtual environment ---------------------------------------------------------------
if [ ! -x .venv/bin/python ]; then
  say "creating .venv from $(command -v python3) ($(python3 --version))"
  python3 -m venv .venv
fi
PY="$ROOT/.venv/bin/python"
if ! "$PY" - "${PY_DEPS[@]}" <<'PYEOF'
import sys
from importlib.metadata import version, PackageNotFoundError
import re
def ok(spec):
    name, *cons = re.split(r"(?=[<>=!])", spec, maxsplit=1)
    try:
        v = tuple(int(x) for x in re.findall(r"\d+", version(name))[:3])
    except PackageNotFoundError:
        return False
    for c in (cons[0].split(",") if cons else []):
        op, want = re.match(r"([<>=!]+)(.*)", c).groups()
        w = tuple(int(x) for x in re.findall(r"\d+", want)[:3])
        if not {">=": v >= w, "<": v < w, ">": v > w, "<=": v <= w, "==": v[:len(w)] == w}[op]:
            return False
    return True
sys.exit(0 if all(ok(s) for s in sys.argv[1:]) else 1)
PYEOF
then
  say "installing Python dependencies into .venv"
  "$PY" -m pip install -q --upgrade pip
  "$PY" -m pip install -q "${PY_DEPS[@]}"
else
  say "Python dependencies present"
fi

# --- Build and install fabricdrape ------------------------------------------------------------
# The stamp is a hash of everything the native build reads; an unchanged tree skips the build.
stamp_now=$( (find CMakeLists.txt pyproject.toml cpp bindings tests/cpp -type f -print0 \
              | sort -z | xargs -0 sha1sum; "$PY" --version) | sha1sum | cut -d' ' -f1)
stamp_file=build/python/.fabricdrape-stamp
if [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$stamp_now" ] \
   && "$PY" -c "import fabricdrape._core" 2>/dev/null; then
  say "fabricdrape build up to date"
else
  say "building fabricdrape (C++ core, bindings, C++ tests) into .venv"
  export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}
  "$PY" -m pip install -q --no-build-isolation --no-deps -e . \
    -Ccmake.define.pybind11_DIR="$("$PY" -m pybind11 --cmakedir)"
  mkdir -p build/python && echo "$stamp_now" > "$stamp_file"
fi

# --- What to run ------------------------------------------------------------------------------
run_nightly() {  # skipped (not an empty pytest run) while no test is marked nightly
  # (collect into a variable: with pipefail, `pytest | grep -q` fails when grep exits early)
  local collected
  collected=$("$PY" -m pytest -q --co -m nightly 2>/dev/null || true)
  if [[ "$collected" == *"::"* ]]; then
    "$PY" -m pytest -m nightly "$@"
  else
    say "no tests are marked nightly"
  fi
}
case "${1:-}" in
  "") ;;
  demo)
    say "running the demo"
    "$PY" -m fabricdrape fabric show cotton
    "$PY" -m fabricdrape doctor
    "$PY" py/sphere.py --nodes 21 --size 0.4 --radius 0.1 --time 1.0 --frames 20 \
      --out out/demo-sphere
    say "wrote out/demo-sphere/ (final.png, anim.gif, metrics.json, ...)"
    ;;
  test)
    say "C++ tests (ctest)"
    ctest --test-dir build/python --output-on-failure -j"$(nproc)"
    say "Python tests (pytest, default suite)"
    "$PY" -m pytest -m "not nightly"
    say "nightly accuracy tests (pytest -m nightly)"
    run_nightly
    ;;
  nightly)
    run_nightly
    ;;
  bench)
    for b in bench/*.py; do say "$b"; "$PY" "$b"; done
    ;;
  *)
    echo "usage: ./setup.sh [demo|test|nightly|bench]" >&2; exit 2 ;;
esac
