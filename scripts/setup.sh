#!/usr/bin/env bash
# Set up cpr_sim on a fresh machine: system libraries for off-screen
# rendering (if missing), a virtual environment in .venv/ at the repository
# root, and the package installed there in editable mode with its test
# extras (setuptools >= 77 first: pyproject.toml's SPDX licence string needs it, and the wheel test
# builds without isolation). Idempotent: a second run only checks.
set -euo pipefail
cd "$(dirname "$0")/.."

PY="${PYTHON:-python3}"

# Off-screen rendering (MuJoCo with MUJOCO_GL=egl) needs Mesa's EGL.
if ! ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1'; then
  if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    echo "setup: installing Mesa EGL for off-screen rendering" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null
  else
    echo "setup: warning: libEGL not found; video rendering will fail (install libegl1 libegl-mesa0)" >&2
  fi
fi

# The validation report is checked in headless Chromium by the tests.
if ! command -v chromium >/dev/null 2>&1; then
  if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    echo "setup: installing Chromium (headless check of the validation report)" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  else
    echo "setup: warning: chromium not found; the report's browser test will be skipped" >&2
  fi
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $("$PY" --version)" >&2
  "$PY" -m venv .venv
fi

stamp=.venv/.cpr_sim_installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing cpr_sim and its dependencies into .venv" >&2
  log=.venv/pip-install.log
  if ! { .venv/bin/python -m pip install --upgrade pip 'setuptools>=77' wheel &&
         .venv/bin/python -m pip install -e '.[test]'; } >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "setup: pip install failed; full log in $log" >&2
    exit 1
  fi
  .venv/bin/python -c "import cpr_sim, mujoco, exudyn, numba" # fail loudly if the install did not work
  touch "$stamp"
fi

# numba compiles the numerical kernels on first use (about a minute on two cores) and caches them in the
# user cache directory (~/.cache/cpr_sim/numba; CPR_SIM_CACHE_DIR or NUMBA_CACHE_DIR override it): do it
# now, once, so that the first command is fast. A second run only checks the cache.
.venv/bin/python -c "from cpr_sim.energy.kernels.cache import main; main()"
