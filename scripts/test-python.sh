#!/usr/bin/env bash
# Builds the Python module into a virtual environment and runs its pytest
# tests (python/tests). Run by scripts/test.sh after the C++ suite, so the CLI
# the tests compare against (build/cli/dragonfire) exists.
#
#   bash scripts/test-python.sh [PYTEST_ARGS...]
#
# The venv is build-python/venv (never the system Python); pip fetches the
# build requirements (scikit-build-core, nanobind) and numpy, pytest and
# matplotlib, and Dask for the farm's tests, from the package index the first time. The CMake build folder is
# kept (build-python/wheel) so a rerun recompiles only what changed.
# DRAGONFIRE_BUILD_DIR names the folder of the CLI (default build);
# DRAGONFIRE_PYTHON the interpreter (default: Debian's /usr/bin/python3).
set -euo pipefail
cd "$(dirname "$0")/.."
python="${DRAGONFIRE_PYTHON:-/usr/bin/python3}"
command -v "$python" >/dev/null || python=python3
venv="$PWD/build-python/venv"
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
export CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}"
"$venv/bin/python" -m pip install --quiet \
  --config-settings=build-dir=build-python/wheel ".[test,farm]"
export DRAGONFIRE_CLI="${DRAGONFIRE_CLI:-$PWD/${DRAGONFIRE_BUILD_DIR:-build}/cli/dragonfire}"
# Run from outside the source tree, so `import dragonfire` is the installed
# package, not python/dragonfire (which has no compiled module).
# Nothing is written into the source tree (no __pycache__, no .pytest_cache).
cd build-python
export PYTHONDONTWRITEBYTECODE=1
status=0
"$venv/bin/python" -m pytest -rs -c ../pyproject.toml --rootdir .. -o cache_dir=build-python/pytest_cache \
  ../python/tests "$@" || status=$?
if [ "$status" -eq 5 ]; then
  echo "test-python: error: pytest collected no tests (expected python/tests/test_*.py)" >&2
  exit 1
fi
exit "$status"
