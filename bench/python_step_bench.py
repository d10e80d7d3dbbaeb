#!/usr/bin/python3
"""The Python loop's overhead: a Python `for` loop calling BatchEnv.step with precomputed actions, against the same
Step loop run in C++ (BatchEnv.benchmark_cpp), in the same process. Two identical envs get the same actions
from reset(), so both simulate and render exactly the same frames (no policy: move, sense, score). They advance
in alternating chunks of --chunk steps (C++ chunk on one env, Python chunk on the other), so that load from other
processes hits both alike. Prints JSON lines: one per round and mode (wall and CPU time), then a summary with the
ratio python / cpp of agent-steps/s summed over all rounds.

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
    p.add_argument("--chunk", type=int, default=5, help="steps per alternation between the C++ and Python loops")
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
    envs = {mode: batchnav.BatchEnv(args.config, num_envs=args.num_envs, overrides=overrides, threads=args.threads)
            for mode in ("cpp", "python")}
    n = envs["cpp"].num_envs
    # Moves and turns only (no STOP): every slot runs every step; episodes end at the step limit and refill.
    rng = np.random.default_rng(args.seed)
    actions = rng.choice([1, 2, 3], size=(args.steps, n), p=[0.6, 0.2, 0.2]).astype(np.int32)

    common = {"num_envs": n, "width": envs["cpp"].width, "height": envs["cpp"].height, "steps": args.steps,
              "chunk": args.chunk, "threads": args.threads, "python": sys.version.split()[0]}
    for env in envs.values():  # warm up: scene loads, page faults, the thread pool
        env.reset()
        env.benchmark_cpp(actions[: min(10, args.steps)])
    totals = {m: {"agent_steps": 0, "seconds": 0.0, "cpu_seconds": 0.0} for m in envs}
    for r in range(args.rounds):
        rounds = {m: {"agent_steps": 0, "seconds": 0.0, "cpu_seconds": 0.0} for m in envs}
        for env in envs.values():
            env.reset()
        for begin in range(0, args.steps, args.chunk):
            chunk = actions[begin: begin + args.chunk]
            env, t = envs["cpp"], rounds["cpp"]
            cpu = time.process_time()
            timing = env.benchmark_cpp(chunk)
            t["cpu_seconds"] += time.process_time() - cpu
            t["seconds"] += timing["seconds"]
            t["agent_steps"] += timing["agent_steps"]

            env, t = envs["python"], rounds["python"]
            before = env.agent_steps
            cpu, start = time.process_time(), time.perf_counter()
            for a in chunk:
                env.step(a)
            t["seconds"] += time.perf_counter() - start
            t["cpu_seconds"] += time.process_time() - cpu
            t["agent_steps"] += env.agent_steps - before
        for m, t in rounds.items():
            for k in t:
                totals[m][k] += t[k]
            print(json.dumps({"round": r, "mode": m, **common, **t, "agent_steps_per_s": t["agent_steps"] / t["seconds"],
                              "agent_steps_per_cpu_s": t["agent_steps"] / t["cpu_seconds"]}), flush=True)
    assert totals["cpp"]["agent_steps"] == totals["python"]["agent_steps"]
    cpp = totals["cpp"]["agent_steps"] / totals["cpp"]["seconds"]
    py = totals["python"]["agent_steps"] / totals["python"]["seconds"]
    cpp_cpu = totals["cpp"]["agent_steps"] / totals["cpp"]["cpu_seconds"]
    py_cpu = totals["python"]["agent_steps"] / totals["python"]["cpu_seconds"]
    overhead_us = (totals["python"]["seconds"] - totals["cpp"]["seconds"]) / (args.rounds * args.steps) * 1e6
    print(json.dumps({"summary": True, **common, "rounds": args.rounds, "cpp_agent_steps_per_s": cpp,
                      "python_agent_steps_per_s": py, "ratio": py / cpp, "ratio_cpu_time": py_cpu / cpp_cpu,
                      "python_overhead_us_per_step": overhead_us}), flush=True)
    if tmp:
        tmp.cleanup()


if __name__ == "__main__":
    main()
