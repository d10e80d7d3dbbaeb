#!/usr/bin/env bash
# Quick start: installs packages, builds, makes the default dataset (data/proc-val: 20 synthetic houses x 100
# episodes, like HM3D val) if it is absent, runs FPE on its first 200 episodes and prints the results table.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"
"$repo/tools/setup.sh"
bn="$build_dir/bin/batchnav"
cd "$repo"

if [ ! -f data/proc-val/episodes/val/val.json.gz ]; then
  echo "== generating data/proc-val (20 houses x 100 episodes, seed 0)"
  "$bn" gen-houses --out data/proc-val --scenes 20 --episodes-per-scene 100 --seed 0
fi
first="$(ls data/proc-val/scenes | head -n 1)"
echo "== scene-info of the first house"
"$bn" scene-info "data/proc-val/scenes/$first/$first.glb"

episodes="${DEMO_EPISODES:-200}"
echo "== FPE on the first $episodes episodes of data/proc-val"
"$bn" eval --config configs/fpe.yaml --episodes "$episodes" --out results/demo-fpe --overwrite
echo
echo "The whole split (2000 episodes):   $bn eval --config configs/fpe.yaml"
echo "Upper / lower bounds:              $bn eval --config configs/oracle.yaml   |   configs/random.yaml"
