#!/usr/bin/env bash
# Wall time of the LLM policies relative to FPE on the same episodes (issue 5's benchmark): a local
# `batchnav serve-llm --latency-ms L` stands in for the API, every policy runs the first N episodes of the
# dataset with the same batch and threads, rounds alternate the policies so load drifts hit all of them.
# --concurrent runs the policies of a round at the same time instead (use --threads 1 each), which makes the
# ratio immune to the load bursts of a shared machine.
#   bench/llm_wall_time.sh [--episodes 200] [--batch 32] [--threads 2] [--latency-ms 300] [--rounds 1]
#                          [--policies "fpe shf instructnav_gt"] [--dataset data/proc-val] [--out results/bench-llm]
#                          [--concurrent]
# Prints one JSON line per run and the ratio of each policy's mean wall time to FPE's.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
episodes=200 batch=32 threads=2 latency=300 rounds=1 policies="fpe shf instructnav_gt" dataset=data/proc-val
out=results/bench-llm bin=build/bin/batchnav concurrent=0
bench_parse_options "--episodes=episodes --batch=batch --threads=threads --latency-ms=latency --rounds=rounds
  --policies=policies --dataset=dataset --out=out --bin=bin --concurrent=concurrent!" "$@"
bench_need_bin
bench_need_dataset
mkdir -p "$out"

# The server picks a free port and prints it.
"$bin" serve-llm --port 0 --latency-ms "$latency" > "$out/server.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
port=""
for _ in $(seq 100); do
  port=$(grep -o "\"port\":[0-9]*" "$out/server.log" | head -1 | cut -d: -f2 || true)
  [[ -n $port ]] && break
  sleep 0.1
done
[[ -n $port ]] || { echo "llm_wall_time.sh: serve-llm did not start: $(cat "$out/server.log")" >&2; exit 1; }

# One evaluation; prints its JSON line.
run_one() {
  local policy=$1 round=$2 dir="$out/$1-r$2"
  # The shell's `time` gives the run's user + system CPU seconds (other jobs on a shared machine stretch the
  # wall time far more than the CPU time), so both are reported.
  local TIMEFORMAT='%U %S'
  { time "$bin" eval --config "configs/$policy.yaml" --set "dataset.path=$dataset" \
      --set "llm.base_url=http://127.0.0.1:$port/v1" --episodes "$episodes" --batch "$batch" --threads "$threads" \
      --profile --quiet --out "$dir" > "$dir.log" 2>&1 ; } 2> "$dir.cpu" ||
    { echo "llm_wall_time.sh: $policy failed, see $dir.log" >&2; return 1; }
  python3 - "$dir/summary.json" "$policy" "$round" "$latency" "$dir.cpu" "$concurrent" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
p = s.get("profile", {})
user, system = (float(x) for x in open(sys.argv[5]).read().split()[-2:])
print(json.dumps({"policy": sys.argv[2], "round": int(sys.argv[3]), "latency_ms": float(sys.argv[4]),
                  "concurrent": sys.argv[6] == "1", "episodes": s["episodes"], "wall_s": round(s["wall_s"], 2),
                  "cpu_s": round(user + system, 2), "success_rate": s["success_rate"],
                  "agent_steps": s["agent_steps"], "api_calls": s["api_calls"],
                  "llm_wait_all_frozen_s": round(p.get("llm_wait_s", 0), 2),
                  "agent_steps_per_s": round(s["steps_per_s"], 1)}))
EOF
}

for round in $(seq "$rounds"); do
  if [[ $concurrent == 1 ]]; then
    # All policies at once, so every burst of outside load hits them alike; give each --threads 1 on 2 cores.
    pids=()
    for policy in $policies; do
      run_one "$policy" "$round" > "$out/$policy-r$round.json" & pids+=($!)
    done
    for pid in "${pids[@]}"; do wait "$pid" || exit 1; done
    for policy in $policies; do cat "$out/$policy-r$round.json"; done
  else
    for policy in $policies; do run_one "$policy" "$round" || exit 1; done
  fi
done | tee "$out/runs.jsonl"

python3 - "$out/runs.jsonl" <<'EOF'
import collections, json, statistics, sys
runs = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    r = json.loads(line)
    runs[r["policy"]][r["round"]] = r
if "fpe" in runs:
    base = runs["fpe"]
    mean = lambda key, rs: sum(r[key] for r in rs) / len(rs)
    for policy, rounds in runs.items():
        same = [k for k in rounds if k in base]
        wall = mean("wall_s", rounds.values())
        # Per-round ratios pair each run with the FPE run of its round (next to it in time, so roughly the
        # same machine load).
        print(json.dumps({"policy": policy, "mean_wall_s": round(wall, 2),
                          "wall_time_vs_fpe": round(wall / mean("wall_s", base.values()), 3),
                          "median_round_wall_ratio":
                              round(statistics.median(rounds[k]["wall_s"] / base[k]["wall_s"] for k in same), 3),
                          "median_round_cpu_ratio":
                              round(statistics.median(rounds[k]["cpu_s"] / base[k]["cpu_s"] for k in same), 3),
                          "agent_steps_vs_fpe":
                              round(mean("agent_steps", rounds.values()) / mean("agent_steps", base.values()), 3)}))
EOF
