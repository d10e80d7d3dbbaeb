#!/usr/bin/env bash
# Installs the Debian packages batchnav needs (only the missing ones) and builds build/ in Release.
# Run by tools/test.sh, tools/demo.sh and tools/fuzz.sh; BUILD_DIR and BATCHNAV_NATIVE may be overridden.
# --packages-only: install the packages and stop.
# --fuzz: install the packages and configure (not build) the instrumented build-fuzz/ (FUZZ_BUILD_DIR) that
#         tools/fuzz.sh and tools/test.sh --sanitize share: clang-14, ASan+UBSan, libFuzzer coverage.
# BATCHNAV_SHARED_DIR (the shared test assets, default ../shared) is passed on when set.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"

missing=()
while read -r pkg; do
  [ -z "$pkg" ] && continue
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done < "$repo/tools/packages.txt"
if [ ${#missing[@]} -gt 0 ]; then
  echo "batchnav setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q "${missing[@]}"
fi
[ "${1:-}" = "--packages-only" ] && exit 0
shared_flag=()
[ -n "${BATCHNAV_SHARED_DIR:-}" ] && shared_flag=(-DBATCHNAV_SHARED_DIR="$BATCHNAV_SHARED_DIR")
if [ "${1:-}" = "--fuzz" ]; then
  fuzz_dir="${FUZZ_BUILD_DIR:-$repo/build-fuzz}"
  CC=clang-14 CXX=clang++-14 cmake -S "$repo" -B "$fuzz_dir" -DCMAKE_BUILD_TYPE=Release -DBATCHNAV_NATIVE=OFF \
    -DBATCHNAV_SANITIZE=address,undefined -DBATCHNAV_FUZZ=ON -DBATCHNAV_KERNEL_CHECKS=ON -DBATCHNAV_BUILD_PYTHON=OFF \
    -DBATCHNAV_BUILD_BENCH=OFF "${shared_flag[@]}" > "$fuzz_dir.configure.log" 2>&1 || { cat "$fuzz_dir.configure.log"; exit 1; }
  exit 0
fi

cmake -S "$repo" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
  -DBATCHNAV_NATIVE="${BATCHNAV_NATIVE:-ON}" -DPython_EXECUTABLE=/usr/bin/python3 "${shared_flag[@]}" \
  > "$build_dir.configure.log" 2>&1 \
  || { cat "$build_dir.configure.log"; exit 1; }
cmake --build "$build_dir" -j "$(nproc)"
