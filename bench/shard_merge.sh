#!/usr/bin/env bash
# Sharding overhead (issue 16's benchmark): the same selection run as 1, 2 and 4 shards at once on this machine
# (threads split between them, as SLURM tasks on one node would), then `batchnav merge` timed on the result.
# Every N's merge is checked against N=1's (same rows minus wall_s).
#   bench/shard_merge.sh [--config configs/random.yaml] [--dataset data/proc-val] [--episodes 2000]
#                        [--shards "1 2 4"] [--threads 2] [--merge-repeats 5] [--out results/bench-shard]
# Prints one JSON line per shard count: wall and CPU seconds of the shards, the merge's median wall and CPU
# seconds and peak RSS (from /usr/bin/time), and the same for a batchnav process that does nothing (`merge
# --help`: loading the shared libraries), which is most of the merge's cost.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
config=configs/random.yaml dataset=data/proc-val episodes=2000 shard_counts="1 2 4" threads=2 repeats=5
out=results/bench-shard bin=build/bin/batchnav
bench_parse_options "--config=config --dataset=dataset --episodes=episodes --shards=shard_counts --threads=threads
  --merge-repeats=repeats --out=out --bin=bin" "$@"
bench_need_bin
bench_need_dataset
[[ -x /usr/bin/time ]] || { echo "shard_merge.sh: needs /usr/bin/time (apt-get install time)" >&2; exit 2; }
mkdir -p "$out"

# "wall_s cpu_s max_rss_kb" of a command, from GNU time.
timed() {
  local log=$1
  shift
  /usr/bin/time -f "%e %U %S %M" -o "$log.time" "$@" > "$log" 2>&1
  awk '{ printf "%s %.2f %s\n", $1, $2 + $3, $4 }' "$log.time"
}

# What any batchnav process costs before it does anything (loading its shared libraries): `merge --help`.
for ((r = 0; r < repeats; r++)); do timed "$out/startup.log" "$bin" merge --help; done > "$out/startup.stats"
read -r startup_wall startup_cpu startup_rss < <(sort -n "$out/startup.stats" | awk -v m=$(( (repeats + 1) / 2 )) 'NR == m')

for n in $shard_counts; do
  run="$out/shards-$n"
  rm -rf "$run"
  per_shard=$(( threads / n > 0 ? threads / n : 1 ))
  start=$(date +%s.%N)
  pids=()
  for ((i = 0; i < n; i++)); do
    timed "$run-$i.log" "$bin" eval --config "$config" --set "dataset.path=$dataset" --episodes "$episodes" \
      --shard "$i/$n" --threads "$per_shard" --out "$run" --quiet > "$run-$i.stats" &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid"; done
  shards_wall=$(echo "$(date +%s.%N) - $start" | bc)
  shards_cpu=$(cat "$run"-*.stats | awk '{ s += $2 } END { printf "%.1f", s }')
  # The merge, repeated; it gives the same bytes every time.
  for ((r = 0; r < repeats; r++)); do timed "$run-merge.log" "$bin" merge "$run" --quiet; done > "$run-merge.stats"
  read -r merge_wall merge_cpu merge_rss < <(sort -n "$run-merge.stats" | awk -v m=$(( (repeats + 1) / 2 )) 'NR == m')
  rows=$(wc -l < "$run/episodes.jsonl")
  if [[ $n != "$(echo $shard_counts | cut -d' ' -f1)" ]]; then
    python3 - "$out/shards-$(echo $shard_counts | cut -d' ' -f1)" "$run" << 'EOF'
import json, sys
def rows(d):
    return sorted(json.dumps({k: v for k, v in json.loads(l).items() if k != "wall_s"}, sort_keys=True)
                  for l in open(d + "/episodes.jsonl"))
sys.exit(0 if rows(sys.argv[1]) == rows(sys.argv[2]) else f"{sys.argv[2]}: rows differ from {sys.argv[1]}")
EOF
  fi
  printf '{"bench":"shard_merge","config":"%s","shards":%d,"threads_per_shard":%d,"rows":%d,"shards_wall_s":%.1f,"shards_cpu_s":%s,"merge_wall_s":%s,"merge_cpu_s":%s,"merge_max_rss_kb":%s,"startup_wall_s":%s,"startup_cpu_s":%s,"startup_max_rss_kb":%s,"merge_cpu_fraction":%.5f}\n' \
    "$config" "$n" "$per_shard" "$rows" "$shards_wall" "$shards_cpu" "$merge_wall" "$merge_cpu" "$merge_rss" \
    "$startup_wall" "$startup_cpu" "$startup_rss" "$(echo "$merge_cpu / $shards_cpu" | bc -l)"
done
