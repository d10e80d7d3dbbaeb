#!/usr/bin/python3
"""A custom Python policy driving batchnav.BatchEnv: a reactive explorer with ground-truth semantics, vectorised
over the batch with numpy. Each step, per slot:
  - goal pixels in view (the semantic image's instance ids that belong to the goal, from goal_object_mask):
    turn towards them, move forward, STOP once the nearest goal pixel is closer than --stop-depth;
  - otherwise explore: forward while the centre of the depth image is free, else turn away (towards the
    freer half of the image).
It runs one pass over the first --episodes episodes (cycle=False) and prints SR / SPL, as `batchnav eval` would.

    PYTHONPATH=build/python /usr/bin/python3 tools/examples/python_policy.py --dataset data/proc-val --episodes 20
"""
import argparse
import time

import numpy as np

import batchnav
from batchnav import MOVE_FORWARD, STOP, TURN_LEFT, TURN_RIGHT


class ReactivePolicy:
    def __init__(self, env, stop_depth_m=1.0, free_m=0.8):
        self.env, self.stop_depth_m, self.free_m = env, stop_depth_m, free_m
        self.masks = [None] * env.num_envs
        self.episode = [None] * env.num_envs

    def act(self, obs, info):
        env = self.env
        n, h, w = env.num_envs, env.height, env.width
        depth, sem = obs["depth"], obs["semantic"]
        actions = np.full(n, MOVE_FORWARD, dtype=np.int32)
        centre = depth[:, h // 3: 2 * h // 3, w // 3: 2 * w // 3]
        free = np.where(centre > 0, centre, env.max_depth_m).min(axis=(1, 2)) > self.free_m
        left_free = np.where(depth[:, :, : w // 2] > 0, depth[:, :, : w // 2], env.max_depth_m).mean(axis=(1, 2))
        right_free = np.where(depth[:, :, w // 2:] > 0, depth[:, :, w // 2:], env.max_depth_m).mean(axis=(1, 2))
        for s in range(n):
            if info["episode_id"][s] == "":
                continue  # idle slot
            if self.episode[s] != info["episode_id"][s]:  # a new episode: its goal instances
                self.episode[s] = info["episode_id"][s]
                self.masks[s] = env.goal_object_mask(s)
            mask = self.masks[s]
            ids = sem[s]
            goal = mask[np.clip(ids, 0, mask.size - 1)] & (ids >= 0) if mask.size else np.zeros(ids.shape, bool)
            if goal.any():
                d = depth[s][goal]
                if d[d > 0].size and d[d > 0].min() < self.stop_depth_m:
                    actions[s] = STOP
                    continue
                column = np.nonzero(goal)[1].mean()
                actions[s] = TURN_LEFT if column < w / 3 else TURN_RIGHT if column > 2 * w / 3 else MOVE_FORWARD
            elif not free[s] or obs["collided"][s]:
                actions[s] = TURN_LEFT if left_free[s] > right_free[s] else TURN_RIGHT
        return actions


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default="", help="experiment config (default: the built-in defaults)")
    p.add_argument("--dataset", help="dataset root (dataset.path)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--stop-depth", type=float, default=1.0, help="STOP when a goal pixel is nearer (m)")
    args = p.parse_args()

    overrides = list(args.set) + ([f"dataset.path={args.dataset}"] if args.dataset else [])
    env = batchnav.BatchEnv(args.config, num_envs=args.num_envs, overrides=overrides, max_episodes=args.episodes,
                            cycle=False)
    policy = ReactivePolicy(env, stop_depth_m=args.stop_depth)
    obs = env.reset()
    info = env.last_info
    results = list(info["errors"])
    start = time.perf_counter()
    while not env.exhausted:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
        results += [r for r in info["final_info"] if r is not None] + info["errors"]
    seconds = time.perf_counter() - start
    ok = [r for r in results if r["error"] is None]
    print(f"{len(ok)} episodes ({len(results) - len(ok)} errors) in {seconds:.1f} s, "
          f"{env.agent_steps / seconds:.0f} agent-steps/s")
    print(f"SR {np.mean([r['success'] for r in ok] or [0]):.3f}  SPL {np.mean([r['spl'] for r in ok] or [0]):.3f}  "
          f"SoftSPL {np.mean([r['soft_spl'] for r in ok] or [0]):.3f}")
    causes = {}
    for r in results:
        causes[r["failure_cause"]] = causes.get(r["failure_cause"], 0) + 1
    print("outcomes:", ", ".join(f"{k} {v}" for k, v in sorted(causes.items())))


if __name__ == "__main__":
    main()
