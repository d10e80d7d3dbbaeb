#!/usr/bin/python3
"""A random agent stepping batchnav.BatchEnv from Python: N episodes in lockstep, finished slots refilled
automatically, each finished episode's metrics printed as it ends.

    PYTHONPATH=build/python /usr/bin/python3 tools/examples/random_agent.py --dataset data/proc-val --steps 200
"""
import argparse
import time

import numpy as np

import batchnav


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default="", help="experiment config (default: the built-in defaults)")
    p.add_argument("--dataset", help="dataset root (dataset.path)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()

    overrides = list(args.set) + ([f"dataset.path={args.dataset}"] if args.dataset else [])
    env = batchnav.BatchEnv(args.config, num_envs=args.num_envs, overrides=overrides)
    rng = np.random.default_rng(args.seed)
    obs = env.reset()
    print(f"{env!r}; depth {obs['depth'].shape} {obs['depth'].dtype}")
    finished = []
    start = time.perf_counter()
    for _ in range(args.steps):
        # Mostly move and turn; STOP rarely, so that episodes are not over at once.
        actions = rng.choice(4, size=env.num_envs, p=[0.02, 0.58, 0.2, 0.2]).astype(np.int32)
        obs, reward, terminated, truncated, info = env.step(actions)
        for result in info["final_info"][info["_final_info"]]:
            finished.append(result)
            print(f"slot {result['slot']}: {result['scene_id']} episode {result['episode_id']} "
                  f"({result['object_category']}): success {result['success']:.0f} spl {result['spl']:.3f} "
                  f"steps {result['steps']} {result['failure_cause']}")
    seconds = time.perf_counter() - start
    print(f"{args.steps} steps x {env.num_envs} envs in {seconds:.2f} s: {env.agent_steps / seconds:.0f} agent-steps/s; "
          f"{len(finished)} episodes finished, SR {np.mean([r['success'] for r in finished] or [0]):.3f}")


if __name__ == "__main__":
    main()
