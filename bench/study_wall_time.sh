#!/usr/bin/env bash
# `batchnav study` vs the same cells as separate `batchnav eval` processes (issue 14): a study runs its cells
# in one process that loads each scene (mesh, BVH, navmesh) once; separate evals load every scene per run.
# The grid: arms fpe, oracle, random x perception {gt, glee_like}, the first --per-scene episodes of each
# scene. Rounds alternate study / separate so load drifts on a shared machine hit both; each run reports
# wall seconds and CPU seconds (user + sys of the process and its children).
#   bench/study_wall_time.sh [--per-scene 2] [--threads 2] [--rounds 2] [--dataset data/proc-val]
#                            [--out results/bench-study]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
per_scene=2 threads=2 rounds=2 dataset=data/proc-val out=results/bench-study bin=build/bin/batchnav
bench_parse_options "--per-scene=per_scene --threads=threads --rounds=rounds --dataset=dataset --out=out --bin=bin" "$@"
bench_need_bin
bench_need_dataset
rm -rf "$out"
mkdir -p "$out"
repo=$(pwd)
spec="$out/grid.yaml"
cat > "$spec" <<EOF
name: bench_grid
dataset: {episodes_per_scene: $per_scene}
set: [dataset.path=$repo/$dataset]
arms:
  - {name: fpe, config: $repo/configs/fpe.yaml}
  - {name: oracle, config: $repo/configs/oracle.yaml}
  - {name: random, config: $repo/configs/random.yaml}
factors:
  perception: [gt, glee_like]
baseline: fpe
EOF

# One cell as a config file of its own: the arm's config with the level's preset as bases.
for arm in fpe oracle random; do
  for level in gt glee_like; do
    printf 'base: [%s, %s]\n' "$repo/configs/$arm.yaml" "$repo/configs/perception/$level.yaml" > "$out/${arm}__${level}.yaml"
  done
done

# Runs "$@", prints "wall_s cpu_s" (GNU time: elapsed, user + sys including children).
timed() {
  /usr/bin/time -f "%e %U %S" -o "$out/time.txt" "$@" > /dev/null
  awk '{printf "%.2f %.2f\n", $1, $2 + $3}' "$out/time.txt"
}

for round in $(seq "$rounds"); do
  read -r sw sc < <(timed "$bin" study --spec "$spec" --out "$out/study-$round" --threads "$threads" --quiet)
  echo "{\"round\": $round, \"mode\": \"study\", \"cells\": 6, \"wall_s\": $sw, \"cpu_s\": $sc}"
  total_w=0 total_c=0
  for cell in fpe__gt fpe__glee_like oracle__gt oracle__glee_like random__gt random__glee_like; do
    read -r w c < <(timed "$bin" eval --config "$out/$cell.yaml" --set "dataset.path=$repo/$dataset" \
                      --set "dataset.episodes_per_scene=$per_scene" --threads "$threads" --quiet \
                      --out "$out/separate-$round/$cell")
    total_w=$(awk -v a="$total_w" -v b="$w" 'BEGIN {printf "%.2f", a + b}')
    total_c=$(awk -v a="$total_c" -v b="$c" 'BEGIN {printf "%.2f", a + b}')
  done
  echo "{\"round\": $round, \"mode\": \"separate\", \"cells\": 6, \"wall_s\": $total_w, \"cpu_s\": $total_c}"
  awk -v sw="$sw" -v tw="$total_w" -v sc="$sc" -v tc="$total_c" -v r="$round" \
    'BEGIN {printf "{\"round\": %d, \"study_over_separate_wall\": %.3f, \"study_over_separate_cpu\": %.3f}\n", r, sw / tw, sc / tc}'
  # Same episodes, same rows: the study's cells equal the separate runs (minus timing).
  for cell in fpe__gt fpe__glee_like oracle__gt random__glee_like; do
    a=$(sed -E 's/"(wall_s|llm_wait_s)":[^,}]*//g' "$out/study-$round/cells/$cell/episodes.jsonl" | sort | md5sum)
    b=$(sed -E 's/"(wall_s|llm_wait_s)":[^,}]*//g' "$out/separate-$round/$cell/episodes.jsonl" | sort | md5sum)
    [[ "$a" == "$b" ]] || { echo "study_wall_time.sh: cell $cell differs between the study and its separate eval" >&2; exit 1; }
  done
done
