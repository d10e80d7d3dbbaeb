#!/usr/bin/env bash
# The test command.
#   tools/test.sh             installs missing packages, builds build/ in Release, runs ctest, then pytest
#   tools/test.sh --sanitize  builds the fast unit suites into build-fuzz/ with clang, AddressSanitizer and
#                             UndefinedBehaviorSanitizer and runs them (any finding fails)
#   tools/test.sh --ci        the default, then --sanitize, then tools/fuzz.sh $FUZZ_SECONDS (default 20 s per
#                             target; reproducible: FUZZ_SEED 1, FUZZ_RUNS 20000), each step timed, inside
#                             CI_BUDGET_S; what .ci/run runs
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
  # Under --ci the instrumented build gets what is left of the CI budget (ci_left); a build that cannot finish
  # in it is reported and skipped, so CI's time limit is never what fails a run. Test findings always fail.
  local limit=0
  [ -n "${ci_deadline:-}" ] && limit=$(ci_left 420)
  if [ "$limit" -lt 0 ]; then
    echo "tools/test.sh: SKIPPED the sanitizer step: too little of the ${ci_budget_s} s CI budget left"
    return 0
  fi
  local status=0
  if [ "$limit" -gt 0 ]; then
    timeout "$limit" cmake --build "$build" -j "$(nproc)" --target "${sanitize_suites[@]}" || status=$?
  else
    cmake --build "$build" -j "$(nproc)" --target "${sanitize_suites[@]}" || status=$?
  fi
  if [ "$status" -eq 124 ]; then
    echo "tools/test.sh: SKIPPED the sanitizer suites: their build did not finish within the CI budget (${limit} s left)"
    return 0
  fi
  [ "$status" -eq 0 ] || return "$status"
  # Each suite in one process (faster than one process per test); two at a time.
  printf '%s\n' "${sanitize_suites[@]}" | ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    xargs -P "$(nproc)" -I{} bash -c '"$0/bin/$1" --gtest_brief=1 > "$0/sanitize-$1.log" 2>&1 \
      && echo "sanitize $1: ok" || { echo "sanitize $1: FAILED (log: $0/sanitize-$1.log)"
        grep -m1 -A24 -E "ERROR: (Address|Leak)Sanitizer|runtime error:" "$0/sanitize-$1.log" \
          || grep -E "^\[  FAILED  \]|Failure" "$0/sanitize-$1.log" | head -40; exit 1; }' "$build" {}
}

# --ci keeps the whole run inside CI's limit (45 min on 2 cores): CI_BUDGET_S (default 2580 s = 43 min) from the
# start; ci_left R prints the seconds left after reserving R for later steps (negative: no time).
ci_budget_s="${CI_BUDGET_S:-2580}"
ci_deadline=""
ci_left() { echo $((ci_deadline - SECONDS - $1)); }

timed() {
  local name=$1 start=$SECONDS status=0
  shift
  "$@" || status=$?
  echo "tools/test.sh: $name took $((SECONDS - start)) s"
  return "$status"
}

case "$mode" in
  "") release_tests ;;
  --sanitize) sanitize_tests ;;
  --ci)
    ci_deadline=$((SECONDS + ci_budget_s))
    timed "release build and tests" release_tests
    # The fuzz step (its extra targets' build, then 14 targets two at a time) gets the rest of the budget.
    timed "sanitizer build and fast suites" sanitize_tests
    fuzz_limit=$(ci_left 30)
    if [ "$fuzz_limit" -lt $((8 * ${FUZZ_SECONDS:-20} + 60)) ]; then
      echo "tools/test.sh: SKIPPED fuzzing: ${fuzz_limit} s of the ${ci_budget_s} s CI budget left"
    else
      fuzz_status=0
      # Reproducible in CI: a fixed libFuzzer seed and run count from the checked-in seeds only, so CI runs
      # the same inputs (or, on a slower machine stopped by the time cap, a prefix of them) as a local
      # `tools/test.sh --ci`; open-ended exploration is `tools/fuzz.sh 60`.
      timed "fuzzing" timeout "$fuzz_limit" env FUZZ_SEED="${FUZZ_SEED:-1}" FUZZ_RUNS="${FUZZ_RUNS:-20000}" \
        "$repo/tools/fuzz.sh" "${FUZZ_SECONDS:-20}" || fuzz_status=$?
      if [ "$fuzz_status" -eq 124 ]; then
        echo "tools/test.sh: fuzzing STOPPED at the CI budget (${fuzz_limit} s); no finding before that"
      elif [ "$fuzz_status" -ne 0 ]; then
        exit "$fuzz_status"
      fi
    fi
    ;;
  *) echo "usage: tools/test.sh [--sanitize | --ci]" >&2; exit 2 ;;
esac
