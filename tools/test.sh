#!/usr/bin/env bash
# The test command: installs missing packages, builds build/ in Release, runs ctest, then pytest.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"
"$repo/tools/setup.sh"

ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 900

if [ -d "$repo/tests/python" ] && ls "$build_dir"/python/batchnav/_batchnav*.so >/dev/null 2>&1; then
  PYTHONPATH="$build_dir/python" /usr/bin/python3 -m pytest -q "$repo/tests/python"
fi
