#!/usr/bin/env python3
"""The Python loop's overhead: a Python `for` loop calling BatchEnv.step with precomputed actions, against the same
Step loop run in C++ (BatchEnv.benchmark_cpp), on the same env, episodes and actions, in the same process.
Both start from reset(), so they simulate and render exactly the same frames (no policy: move, sense, score).
Rounds alternate C++ / Python so that load from other processes hits both alike. Prints JSON lines: one per
round and mode, then a summary with the ratio of the medians (python / cpp).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_step_bench.py                 # 640x480, 8 envs
    PYTHONPATH=build/python /usr/bin/python3 bench/python_step_bench.py --dataset data/proc-val --num-envs 32

Without --dataset it generates 2 houses x 10 episodes into a temporary folder first.
"""
import argparse
import json
import statistics
import sys
import tempfile
import time

import numpy as np

import batchnav


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset", help="dataset root (dataset.path); default: generate 2 houses x 10 episodes")
    p.add_argument("--config", default="", help="experiment config (default: the built-in defaults)")
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=200, help="steps per round")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--threads", type=int, default=0, help="worker threads (0 = all cores)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()

    tmp = None
    dataset = args.dataset
    if dataset is None:
        tmp = tempfile.TemporaryDirectory(prefix="batchnav-bench-")
        dataset = tmp.name
        batchnav.gen_houses(dataset, scenes=2, episodes_per_scene=10, seed=args.seed)
    overrides = {"dataset.path": dataset, "camera.width": args.width, "camera.height": args.height}
    env = batchnav.BatchEnv(args.config, num_envs=args.num_envs, overrides=overrides, threads=args.threads)
    # Moves and turns only (no STOP): every slot runs every step; episodes end at the step limit and refill.
    rng = np.random.default_rng(args.seed)
    actions = rng.choice([1, 2, 3], size=(args.steps, env.num_envs), p=[0.6, 0.2, 0.2]).astype(np.int32)

    common = {"num_envs": env.num_envs, "width": env.width, "height": env.height, "steps": args.steps,
              "threads": args.threads, "python": sys.version.split()[0]}
    env.reset()
    env.benchmark_cpp(actions[: min(20, args.steps)])  # warm up: scene loads, page faults, thread pool
    rates = {"cpp": [], "python": []}
    for r in range(args.rounds):
        env.reset()
        cpp = env.benchmark_cpp(actions)
        rates["cpp"].append(cpp["agent_steps_per_s"])
        print(json.dumps({"round": r, "mode": "cpp", **common, **cpp}), flush=True)

        env.reset()
        before = env.agent_steps
        start = time.perf_counter()
        for t in range(args.steps):
            env.step(actions[t])
        seconds = time.perf_counter() - start
        steps = env.agent_steps - before
        rates["python"].append(steps / seconds)
        print(json.dumps({"round": r, "mode": "python", **common, "agent_steps": steps, "seconds": seconds,
                          "agent_steps_per_s": steps / seconds}), flush=True)
    cpp, py = statistics.median(rates["cpp"]), statistics.median(rates["python"])
    overhead_us = (1 / py - 1 / cpp) * env.num_envs * 1e6
    print(json.dumps({"summary": True, **common, "cpp_agent_steps_per_s": cpp, "python_agent_steps_per_s": py,
                      "ratio": py / cpp, "python_overhead_us_per_step": overhead_us}), flush=True)
    if tmp:
        tmp.cleanup()


if __name__ == "__main__":
    main()
