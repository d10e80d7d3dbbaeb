#!/usr/bin/env bash
# The test command.
#   tools/test.sh             installs missing packages, builds build/ in Release, runs ctest, then pytest
#   tools/test.sh --sanitize  builds the fast unit suites into build-fuzz/ with clang, AddressSanitizer and
#                             UndefinedBehaviorSanitizer and runs them (any finding fails)
#   tools/test.sh --ci        what .ci/run runs: the default, then --sanitize, then tools/fuzz.sh $FUZZ_SECONDS
#                             (default 20 s per target), each step timed
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"
mode="${1:-}"

# The suites the sanitizer step runs: every unit suite that finishes in seconds (the evaluator and policy suites
# that run whole episodes are left to the Release step; the fuzz targets cover their parsers).
sanitize_suites=(core_tests data_tests kernels_tests llm_unit_tests llm_client_tests eval_config_tests scene_tests
                 nav_tests sim_tests sim_step_tests sim_scheduler_tests render_tests perception_tests stats_tests
                 instructnav_kernel_tests instructnav_memory_tests instructnav_panorama_tests)

release_tests() {
  "$repo/tools/setup.sh"
  ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 900
  if [ -d "$repo/tests/python" ] && ls "$build_dir"/python/batchnav/_batchnav*.so >/dev/null 2>&1; then
    PYTHONPATH="$build_dir/python" /usr/bin/python3 -m pytest -q "$repo/tests/python"
  fi
}

sanitize_tests() {
  local build="${FUZZ_BUILD_DIR:-$repo/build-fuzz}"
  FUZZ_BUILD_DIR="$build" "$repo/tools/setup.sh" --fuzz
  cmake --build "$build" -j "$(nproc)" --target "${sanitize_suites[@]}"
  # Each suite in one process (faster than one process per test); two at a time.
  printf '%s\n' "${sanitize_suites[@]}" | ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    xargs -P "$(nproc)" -I{} bash -c '"$0/bin/$1" --gtest_brief=1 > "$0/sanitize-$1.log" 2>&1 \
      && echo "sanitize $1: ok" || { echo "sanitize $1: FAILED (log: $0/sanitize-$1.log)"
        grep -m1 -A24 -E "ERROR: (Address|Leak)Sanitizer|runtime error:" "$0/sanitize-$1.log" \
          || grep -E "^\[  FAILED  \]|Failure" "$0/sanitize-$1.log" | head -40; exit 1; }' "$build" {}
}

timed() {
  local name=$1 start=$SECONDS
  shift
  "$@"
  echo "tools/test.sh: $name took $((SECONDS - start)) s"
}

case "$mode" in
  "") release_tests ;;
  --sanitize) sanitize_tests ;;
  --ci)
    timed "release build and tests" release_tests
    timed "sanitizer build and fast suites" sanitize_tests
    timed "fuzzing" "$repo/tools/fuzz.sh" "${FUZZ_SECONDS:-20}"
    ;;
  *) echo "usage: tools/test.sh [--sanitize | --ci]" >&2; exit 2 ;;
esac
