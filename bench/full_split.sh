#!/usr/bin/env bash
# The headline number: one whole `batchnav eval` of a split under /usr/bin/time (wall, user + system CPU
# seconds, peak RSS), printed as one JSON line together with the run's agent steps, SR and the machine's
# load average before and after (the VM is shared: quote cpu_s and cpu_ms_per_step, which load moves little).
#   bench/full_split.sh [--config configs/fpe.yaml] [--dataset data/proc-val] [--episodes N] [--threads 2]
#                       [--batch 32] [--set k=v]... [--out DIR] [--bin build/bin/batchnav]
# --episodes N times only the first N episodes (a shorter check; the line says how many ran). The run's
# results go to a fresh folder (default results/full-split/<config>-<UTC time>); the JSON line is printed
# and appended to <out>/../full_split.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
config=configs/fpe.yaml dataset=data/proc-val episodes="" threads=2 batch=32 out="" bin=build/bin/batchnav
sets=()
bench_parse_options "--config=config --dataset=dataset --episodes=episodes --threads=threads --batch=batch
  --set=sets+ --out=out --bin=bin --help=2,9" "$@"
bench_need_bin
[[ -x /usr/bin/time ]] || { echo "full_split.sh: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
[[ -f $config ]] || { echo "full_split.sh: config $config not found" >&2; exit 2; }
bench_need_dataset
name=$(basename "$config" .yaml)
[[ -n $out ]] || out=results/full-split/$name-$(date -u +%Y%m%dT%H%M%SZ)
[[ ! -e $out ]] || { echo "full_split.sh: $out already exists (pass another --out)" >&2; exit 2; }
mkdir -p "$(dirname "$out")"
time_file=$(mktemp)
trap 'rm -f "$time_file"' EXIT

args=(eval --config "$config" --set "dataset.path=$dataset" --threads "$threads" --batch "$batch" --quiet --out "$out")
[[ -n $episodes ]] && args+=(--episodes "$episodes")
args+=("${sets[@]+"${sets[@]}"}")
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
head=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
# %e wall s, %U user s, %S system s, %M peak RSS KiB, %x exit status.
if ! /usr/bin/time -o "$time_file" -f '%e %U %S %M %x' "$bin" "${args[@]}" > "$out.log" 2>&1; then
  echo "full_split.sh: the run failed, see $out.log" >&2
  tail -n 5 "$out.log" >&2
  exit 1
fi
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

line=$(python3 - "$out/summary.json" "$time_file" "$name" "$dataset" "$threads" "$batch" "$load_before" "$load_after" \
  "$started" "$(nproc)" "$out" "$head" <<'EOF'
import json, sys
(summary, time_file, name, dataset, threads, batch, load_before, load_after, started, cpus, out,
 head) = sys.argv[1:]
s = json.load(open(summary))
wall, user, system, rss_kib, _ = open(time_file).read().split()[-5:]
cpu = float(user) + float(system)
steps = s["agent_steps"]
print(json.dumps({
    "bench": "full_split", "config": name, "dataset": dataset, "episodes": s["episodes"], "threads": int(threads),
    "batch": int(batch), "wall_s": float(wall), "cpu_s": round(cpu, 2), "user_s": float(user),
    "system_s": float(system), "peak_rss_mib": round(int(rss_kib) / 1024, 1), "agent_steps": steps,
    "cpu_ms_per_step": round(1000 * cpu / steps, 3) if steps else None,
    "agent_steps_per_cpu_s": round(steps / cpu, 1) if cpu else None,
    "success_rate": s["success_rate"], "spl": s.get("spl"), "errors": s.get("errors", 0),
    "loadavg_before": [float(x) for x in load_before.split()], "loadavg_after": [float(x) for x in load_after.split()],
    # git_revision: the binary's (stamped at build time, -dirty with local edits); head: the work tree's at the start.
    "cpus": int(cpus), "git_revision": s.get("git_revision"), "head": head, "started_utc": started, "out": out}))
EOF
)
echo "$line"
echo "$line" >> "$(dirname "$out")/full_split.jsonl"
