#!/usr/bin/env bash
# `batchnav slurm eval` against a real SLURM: starts a private one-node cluster (munged, slurmctld and slurmd
# from Debian's munge and slurm-wlm, with their own key, socket, free ports, state and logs in a fresh folder, so
# it touches neither the machine's SLURM setup nor another test's cluster), then
#   1. `slurm eval --shards 3 --wait` on a small generated dataset: the merge equals an unsharded run;
#   2. a second submission (held) loses one array task to scancel and another shard is cut short as a kill
#      leaves it; the jobs end without a merge, `batchnav merge` names what is missing, and resubmitting the same
#      run submits only those two shards (one resumes) and merges to the same result as 1;
#   3. `slurm study --shards 2 --wait` on a two-cell study: the tables are written and each merged cell equals an
#      unsharded eval of its arm.
# If the daemons cannot start, the test fails with their logs; it skips (exit 77) only when slurm-wlm or munge
# is not installed. Daemons are stopped by PID.
#
#   slurm_eval_test.sh BATCHNAV_BIN REPO_DIR SCRATCH_DIR
set -euo pipefail
batchnav=$1
repo=$2
scratch=$3
start_s=$SECONDS

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# Only a machine without the packages skips (ctest shows it as skipped, exit 77); anything else that keeps the
# cluster from starting is a failure with the daemons' logs.
for tool in munged munge unmunge slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  if ! command -v "$tool" > /dev/null && [ ! -x "/usr/sbin/$tool" ]; then
    echo "SKIP: $tool is not installed (apt-get install slurm-wlm munge; both are in tools/packages.txt)"
    exit 77
  fi
done
command -v python3 > /dev/null || fail "python3 is not installed"
[ "$(id -u)" -eq 0 ] || fail "this test starts munged and slurmd and must run as root (CI does)"

mkdir -p "$scratch"
d=$(mktemp -d "${TMPDIR:-/tmp}/bn-slurm.XXXXXX")
chmod 755 "$d"  # munged runs as the munge user and must reach its socket folder
pids=()

print_logs() {
  for log in "$d"/munge/munged.log "$d"/slurmctld.log "$d"/slurmd.log; do
    [ -f "$log" ] && { echo "----- $log"; tail -n 60 "$log"; }
  done
  for log in "$d"/run*/slurm/logs/*.out; do
    [ -f "$log" ] && { echo "----- $log"; tail -n 20 "$log"; }
  done
  return 0
}

stop_cluster() {
  local status=$?
  for pidfile in "$d"/slurmd.pid "$d"/slurmctld.pid "$d"/munge/munged.pid; do
    [ -s "$pidfile" ] && kill "$(cat "$pidfile")" 2> /dev/null || true
  done
  sleep 1
  for pidfile in "$d"/slurmd.pid "$d"/slurmctld.pid "$d"/munge/munged.pid; do
    [ -s "$pidfile" ] && kill -9 "$(cat "$pidfile")" 2> /dev/null || true
  done
  if [ $status -ne 0 ]; then
    echo "----- daemon and job logs ($d)" >&2
    print_logs >&2
  fi
  rm -rf "$d"
  exit $status
}
trap stop_cluster EXIT

# --- munge with a private key and socket
mkdir -p "$d/munge" "$d/state" "$d/spool"
chown munge:munge "$d/munge"
chmod 755 "$d/munge"
dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 status=none
chown munge:munge "$d/munge/munge.key"
chmod 400 "$d/munge/munge.key"
socket="$d/munge/munge.socket"
su -s /bin/sh munge -c "/usr/sbin/munged --socket=$socket --key-file=$d/munge/munge.key \
  --log-file=$d/munge/munged.log --pid-file=$d/munge/munged.pid --seed-file=$d/munge/munged.seed" ||
  fail "munged did not start"
munge -n -S "$socket" | unmunge -S "$socket" > /dev/null || fail "munge credentials do not round-trip"

# --- slurmctld + slurmd on ports free right now
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])'; }
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
host=$(hostname -s)
cat > "$d/slurm.conf" << EOF
ClusterName=bntest
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=bf_interval=1
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=30
NodeName=$host CPUs=$(nproc) RealMemory=4000 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$d/slurm.conf"
/usr/sbin/slurmctld || fail "slurmctld did not start"
/usr/sbin/slurmd || fail "slurmd did not start"
for _ in $(seq 60); do
  sinfo --noheader --format=%t 2> /dev/null | grep -q idle && break
  sleep 0.5
done
sinfo --noheader --format=%t | grep -q idle || fail "the node did not come up: $(sinfo 2>&1)"
echo "cluster up in $((SECONDS - start_s)) s (ports $ctld_port/$slurmd_port, $d)"

# --- a small dataset and the unsharded reference run
data="$scratch/data"
rm -rf "$scratch"/data "$scratch"/unsharded "$d"/run*
"$batchnav" gen-houses --out "$data" --scenes 2 --episodes-per-scene 6 --seed 4 > /dev/null
config=(--config "$repo/configs/fpe.yaml" --set "dataset.path=$data" --set camera.width=160 --set camera.height=120)
"$batchnav" eval "${config[@]}" --out "$scratch/unsharded" --threads 1 --quiet > /dev/null

# Rows (minus wall_s) and summary metrics (minus timings and how the work was spread) of two result folders.
same_results() {
  python3 - "$1" "$2" << 'EOF'
import json, sys
def rows(d):
    out = []
    for line in open(d + "/episodes.jsonl"):
        r = json.loads(line); r.pop("wall_s"); out.append(json.dumps(r, sort_keys=True))
    return sorted(out)
def summary(d):
    s = json.load(open(d + "/summary.json"))
    for k in ("wall_s", "steps_per_s", "llm_wait_s", "agent_steps", "threads", "batch", "resumed_episodes",
              "shard", "merged", "profile", "config", "config_hash"):  # slurm eval's config has absolute paths
        s.pop(k, None)
    return s
a, b = sys.argv[1], sys.argv[2]
if len(rows(a)) != 12: sys.exit(f"{a}: {len(rows(a))} rows, expected 12")
if rows(a) != rows(b): sys.exit(f"episodes.jsonl rows differ between {a} and {b}")
if summary(a) != summary(b): sys.exit(f"summary.json differs between {a} and {b}:\n{summary(a)}\n{summary(b)}")
EOF
}

# --- 1. shards 3 --wait
run1="$d/run1"
"$batchnav" slurm eval "${config[@]}" --shards 3 --out "$run1" --cpus-per-task 1 --wait --poll-seconds 0.5 \
  > "$d/run1.log" 2>&1 || { cat "$d/run1.log"; fail "slurm eval --wait did not merge"; }
grep -q "merged 12 of 12 episodes from 3 shards" "$d/run1.log" || { cat "$d/run1.log"; fail "no merge report"; }
same_results "$scratch/unsharded" "$run1" || fail "the SLURM run's merge differs from the unsharded run"
for script in "$run1/slurm/eval.sbatch" "$run1/slurm/merge.sbatch"; do
  ! grep -Eq "srun|--partition|--account" "$script" || fail "$script assumes srun, a partition or an account"
done
echo "1. slurm eval --shards 3 --wait == unsharded ($((SECONDS - start_s)) s)"

# --- 2. a submission that loses a task
run2="$d/run2"
"$batchnav" slurm eval "${config[@]}" --shards 3 --out "$run2" --cpus-per-task 1 --sbatch-arg=--hold > "$d/run2a.log" 2>&1 ||
  { cat "$d/run2a.log"; fail "the held submission failed"; }
array=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).read().splitlines()[-1])["array_job"])' "$run2/slurm/jobs.jsonl")
merge_job=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).read().splitlines()[-1])["merge_job"])' "$run2/slurm/jobs.jsonl")
scancel "${array}_1"
scontrol release "$array"
# Resubmitting while the jobs are queued is refused.
if "$batchnav" slurm eval "${config[@]}" --shards 3 --out "$run2" > "$d/run2b.log" 2>&1; then
  fail "a resubmission while the first one is queued was accepted"
fi
grep -q "still queued or running" "$d/run2b.log" || { cat "$d/run2b.log"; fail "no 'still queued' message"; }
for _ in $(seq 240); do
  [ -z "$(squeue --noheader --jobs="$array,$merge_job" 2> /dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue --noheader --jobs="$array,$merge_job" 2> /dev/null)" ] || fail "the jobs did not end: $(squeue)"
[ ! -e "$run2/episodes.jsonl" ] || fail "the merge ran although a task was cancelled"
[ -s "$run2/shards/2-of-3/summary.json" ] || fail "shard 2 did not finish"
# Shard 2 as a kill leaves it: its first two rows and a torn line, no summary.
head -n 2 "$run2/shards/2-of-3/episodes.jsonl" > "$d/partial.jsonl"
printf '{"scene_id":"torn' >> "$d/partial.jsonl"
mv "$d/partial.jsonl" "$run2/shards/2-of-3/episodes.jsonl"
rm "$run2/shards/2-of-3/summary.json"
if "$batchnav" merge "$run2" > "$d/merge2.log" 2>&1; then fail "merge of an incomplete run succeeded"; fi
grep -q "shard 1-of-3: not started" "$d/merge2.log" || { cat "$d/merge2.log"; fail "merge did not name the cancelled shard"; }
grep -q "2-of-3.*2 of 4 episodes missing" "$d/merge2.log" ||
  { cat "$d/merge2.log"; fail "merge did not name the partial shard"; }
echo "2. cancelled task and cut-short shard reported ($((SECONDS - start_s)) s)"

# --- 3. the resubmission runs shards 1 and 2 only and completes the run
"$batchnav" slurm eval "${config[@]}" --shards 3 --out "$run2" --cpus-per-task 1 --wait --poll-seconds 0.5 \
  > "$d/run2c.log" 2>&1 || { cat "$d/run2c.log"; fail "the resubmission did not complete the run"; }
grep -q "shards 1,2 of 3" "$d/run2c.log" || { cat "$d/run2c.log"; fail "the resubmission did not submit exactly shards 1 and 2"; }
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); sys.exit(0 if s["resumed_episodes"] == 2 else "shard 2 did not resume")' \
  "$run2/shards/2-of-3/summary.json"
same_results "$run1" "$run2" || fail "the resubmitted run differs from the first"
[ "$(wc -l < "$run2/slurm/jobs.jsonl")" -eq 2 ] || fail "jobs.jsonl should record two submissions"
echo "3. resubmission completed the run: same results ($((SECONDS - start_s)) s)"
# --- 4. slurm study: 2 cells x 2 shards in one array, a merge per cell and the tables; cells == unsharded evals
cat > "$scratch/study.yaml" << EOF
name: tiny
set: [dataset.path=$data, camera.width=160, camera.height=120]
arms:
  - {name: oracle, config: $repo/configs/oracle.yaml}
  - {name: random, config: $repo/configs/random.yaml}
baseline: oracle
statistics: {resamples: 200, permutations: 200}
EOF
for policy in oracle random; do  # each cell as one unsharded eval of its arm
  rm -rf "$scratch/cell-$policy"
  "$batchnav" eval --config "$repo/configs/$policy.yaml" "${config[@]:2}" --out "$scratch/cell-$policy" --threads 1 --quiet > /dev/null
done
run3="$d/run3"
"$batchnav" slurm study --spec "$scratch/study.yaml" --shards 2 --out "$run3" --cpus-per-task 1 --wait --poll-seconds 0.5 \
  > "$d/run3.log" 2>&1 || { cat "$d/run3.log"; fail "slurm study --wait did not write the study's tables"; }
grep -q "^#SBATCH --array=0-3$" "$run3/slurm/eval.sbatch" || fail "the study's array is not 2 cells x 2 shards"
for cell in oracle random; do
  [ -s "$run3/cells/$cell/shards/1-of-2/episodes.jsonl" ] || fail "cell $cell was not sharded"
  same_results "$scratch/cell-$cell" "$run3/cells/$cell" || fail "cell $cell differs from an unsharded eval"
done
[ -s "$run3/study.md" ] && [ -s "$run3/study.json" ] || fail "no study.md/study.json"
echo "4. slurm study --shards 2 --wait: cells == unsharded evals ($((SECONDS - start_s)) s)"
echo "PASS ($((SECONDS - start_s)) s)"
