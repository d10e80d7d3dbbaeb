#!/usr/bin/env bash
# Fuzzes every parser that takes outside bytes: builds the libFuzzer targets of tests/fuzz/ with clang-14,
# AddressSanitizer and UndefinedBehaviorSanitizer into build-fuzz/ and runs each for SECONDS (default 60),
# NPROC targets at a time. Any crash, leak, timeout or out-of-memory fails the script; the reproducer is kept in
# build-fuzz/fuzz-artifacts/<target>/ (CI keeps that folder). To turn one into a regression test, copy it into
# tests/fuzz/regressions/<name>/ and fix the bug: the ordinary build's ctest replays those folders.
#
#   tools/fuzz.sh [SECONDS] [TARGET...]      e.g. tools/fuzz.sh 60   or   tools/fuzz.sh 30 navmesh ply
#
# Seeds: tests/fuzz/corpus/<name>/ (small hand-made inputs), the third-party examples in ../shared/data and
# files the project itself generates (a house dataset made with this build's `batchnav gen-houses`); what each
# run finds is kept in build-fuzz/fuzz-corpus/<name>/ for the next run. FUZZ_BUILD_DIR, FUZZ_JOBS override.
# Reproducible runs (tools/test.sh --ci): FUZZ_SEED=S fixes libFuzzer's seed and leaves out the kept corpus (what
# is found goes to a fresh folder), FUZZ_RUNS=N stops each target after N inputs (SECONDS stays the cap).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
build="${FUZZ_BUILD_DIR:-$repo/build-fuzz}"
jobs="${FUZZ_JOBS:-$(nproc)}"
shared="$(cd "$repo/.." && pwd)/shared/data/third_party"
[ -d "$shared" ] || shared="/work/shared/data/third_party"

# Configures and builds build-fuzz/ (shared with tools/test.sh --sanitize: one instrumented build for both).
FUZZ_BUILD_DIR="$build" "$repo/tools/setup.sh" --fuzz
cmake --build "$build" -j "$(nproc)" --target fuzz_targets batchnav

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$repo"/tests/fuzz/fuzz_*.cpp; do n="$(basename "$f" .cpp)"; targets+=("${n#fuzz_}"); done
fi

# Seeds the project generates: one small house (glb, semantics, navmesh, episodes) from this build.
gen="$build/fuzz-seeds/house"
if [ ! -e "$gen/episodes/val/val.json.gz" ]; then
  rm -rf "$gen"
  ASAN_OPTIONS=detect_leaks=0 "$build/bin/batchnav" gen-houses --out "$gen" --scenes 1 --episodes-per-scene 3 --seed 5 \
    > "$build/fuzz-seeds.log" 2>&1 || { cat "$build/fuzz-seeds.log"; exit 1; }
fi
seeds_for() {  # prints the seed files of target $1 that are not checked in
  case "$1" in
    episode_file) find "$gen/episodes" "$shared/habitat-challenge" -name '*.json.gz' 2>/dev/null ;;
    config_yaml) ls "$repo"/configs/*.yaml ;;
    semantic_txt) find "$gen/scenes" -name '*.semantic.txt' ;;
    ply) find "$shared/habitat-sim" -name '*.ply' 2>/dev/null ;;
    navmesh) find "$gen/scenes" -name '*.navmesh' ;;
    *) ;;
  esac
}

mkdir -p "$build/fuzz-corpus" "$build/fuzz-artifacts"
run_one() {
  local name=$1 work="$build/fuzz-corpus/$1" art="$build/fuzz-artifacts/$1" seeds="$build/fuzz-seeds/$1"
  local fixed=()
  if [ -n "${FUZZ_SEED:-}" ]; then
    work="$build/fuzz-corpus-seed$FUZZ_SEED/$1"
    rm -rf "$work"
    fixed+=(-seed="$FUZZ_SEED")
  fi
  [ -n "${FUZZ_RUNS:-}" ] && fixed+=(-runs="$FUZZ_RUNS")
  mkdir -p "$work" "$art" "$seeds"
  local f
  while read -r f; do [ -n "$f" ] && cp -f "$f" "$seeds/"; done < <(seeds_for "$name")
  if [ "$name" = gltf ]; then  # the glTF checks read the header and JSON chunk: seed with those, kind byte first
    for f in "$gen"/scenes/*/*.glb "$shared"/habitat-sim/scenes/*.glb; do
      [ -e "$f" ] && { printf '\0'; head -c 65536 "$f"; } > "$seeds/$(basename "$f").bin"
    done
    for f in "$shared"/habitat-sim/scenes/*.json; do [ -e "$f" ] && { printf '\1'; cat "$f"; } > "$seeds/$(basename "$f").txt"; done
  fi
  local regress="$repo/tests/fuzz/regressions/$name"
  local corpus="$repo/tests/fuzz/corpus/$name"
  local dirs=("$work" "$seeds")  # libFuzzer stops on a folder that does not exist: add only those that do
  [ -d "$corpus" ] && dirs+=("$corpus")
  [ -d "$regress" ] && dirs+=("$regress")
  local log="$build/fuzz-$name.log"
  if ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1" UBSAN_OPTIONS="print_stacktrace=1" \
     "$build/bin/fuzz_$name" -max_total_time="$seconds" "${fixed[@]}" -timeout=20 -rss_limit_mb=2048 -max_len=262144 \
       -artifact_prefix="$art/" -print_final_stats=1 "${dirs[@]}" > "$log" 2>&1; then
    echo "fuzz $name: ok ($(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?') runs in ${seconds} s)"
  else
    echo "fuzz $name: FAILED — reproducer(s) in $art/:"
    ls "$art" | sed 's/^/  /'
    grep -m1 -E "ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)|runtime error:|SUMMARY" "$log" | sed 's/^/  /' || true
    echo "  log: $log"
    return 1
  fi
}
export -f run_one seeds_for
export build seconds repo gen shared

status=0
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {} || status=1
if [ $status -ne 0 ]; then
  echo "tools/fuzz.sh: a fuzz target failed (see above); copy its reproducer into tests/fuzz/regressions/<name>/"
  exit 1
fi
echo "tools/fuzz.sh: ${#targets[@]} targets, ${seconds} s each${FUZZ_RUNS:+ (at most $FUZZ_RUNS inputs)}${FUZZ_SEED:+, seed $FUZZ_SEED}, nothing found"
