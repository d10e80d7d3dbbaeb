"""BatchEnv: shapes and dtypes, zero-copy views, the step tuple, autoreset, cycling, and view lifetime."""
import gc
import subprocess
import sys
import textwrap
import weakref

import numpy as np
import pytest

import batchnav
from conftest import config


def make(small, n=3, **kwargs):
    return batchnav.BatchEnv(config("random"), num_envs=n, overrides=small, **kwargs)


def turning(n):
    return np.full(n, batchnav.TURN_LEFT, dtype=np.int32)


def test_observation_shapes_and_dtypes(small):
    env = make(small, n=3)
    obs = env.reset()
    assert sorted(obs) == ["collided", "depth", "objectgoal", "position", "semantic", "yaw"]
    expect = {"depth": ((3, 96, 128), np.float32), "semantic": ((3, 96, 128), np.int32),
              "position": ((3, 3), np.float32), "yaw": ((3,), np.float32), "objectgoal": ((3,), np.int32),
              "collided": ((3,), np.bool_)}
    for key, (shape, dtype) in expect.items():
        assert obs[key].shape == shape, key
        assert obs[key].dtype == dtype, key
        assert obs[key].flags.c_contiguous, key
    # Real images: some hits within the clip range, misses read 0; ids are -1 or instance ids.
    d = obs["depth"]
    assert ((d == 0) | ((d >= env.min_depth_m) & (d <= env.max_depth_m))).all()
    assert (d > 0).mean() > 0.5
    assert obs["semantic"].min() >= -1 and obs["semantic"].max() >= 0
    assert (obs["objectgoal"] >= 0).all()
    assert np.isfinite(obs["position"]).all()


def test_rgb_shape_when_enabled(small):
    env = make(small, n=2, rgb=True)
    obs = env.reset()
    assert obs["rgb"].shape == (2, 96, 128, 3) and obs["rgb"].dtype == np.uint8
    assert obs["rgb"].max() > 0


def test_full_resolution_shapes(dataset):
    env = batchnav.BatchEnv(config("random"), num_envs=1, overrides={"dataset.path": str(dataset)})
    obs = env.reset()
    assert (env.width, env.height) == (640, 480)
    assert obs["depth"].shape == (1, 480, 640) and obs["semantic"].shape == (1, 480, 640)
    obs, *_ = env.step(turning(1))
    assert obs["depth"].shape == (1, 480, 640)


def test_views_are_zero_copy(small):
    env = make(small, n=3)
    obs = env.reset()
    pointers = {k: v.__array_interface__["data"][0] for k, v in obs.items()}
    first_depth = obs["depth"]
    before = np.array(first_depth)
    for _ in range(3):
        obs, *_ = env.step(turning(3))
        for k, v in obs.items():
            assert v.__array_interface__["data"][0] == pointers[k], k
            assert v.base is env, k
            assert not v.flags.writeable, k
    # The old view is the same memory: it shows the current image, which changed after turning.
    assert np.array_equal(first_depth, obs["depth"])
    assert not np.array_equal(before, obs["depth"])
    env.reset()
    assert env.observations()["depth"].__array_interface__["data"][0] == pointers["depth"]
    with pytest.raises(ValueError):
        obs["depth"][0, 0, 0] = 1.0


def test_step_tuple(small):
    env = make(small, n=3)
    env.reset()
    obs, reward, terminated, truncated, info = env.step(turning(3))
    assert reward.shape == (3,) and reward.dtype == np.float32
    assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
    assert not terminated.any() and not truncated.any() and (reward == 0).all()
    assert len(info["episode_id"]) == 3 and all(isinstance(e, str) and e for e in info["episode_id"])
    assert len(set(zip(info["scene_id"], info["episode_id"]))) == 3
    assert info["_final_info"].shape == (3,) and not info["_final_info"].any()
    assert list(info["final_info"]) == [None] * 3
    assert info["errors"] == []


def test_stop_ends_and_refills_in_file_order(small):
    env = make(small, n=3, cycle=False, max_episodes=7)
    env.reset()
    first = list(zip(env.last_info["scene_id"], env.last_info["episode_id"]))
    stop = np.zeros(3, dtype=np.int32)
    obs, reward, terminated, truncated, info = env.step(stop)
    assert terminated.all() and not truncated.any()
    finished = [(r["scene_id"], r["episode_id"]) for r in info["final_info"]]
    assert finished == first
    for slot, r in enumerate(info["final_info"]):
        assert r["slot"] == slot and r["steps"] == 1 and r["failure_cause"] in ("success", "bad_stop")
        assert reward[slot] == r["success"]
        for key in ("success", "spl", "soft_spl", "aspl", "geodesic_m", "optimal_actions", "distance_to_goal_m"):
            assert key in r
    # The slots now hold episodes 3, 4, 5; the next STOP moves on to episode 6 in slot 0 and idles slots 1, 2.
    seen = finished
    obs, reward, terminated, truncated, info = env.step(stop)
    seen += [(r["scene_id"], r["episode_id"]) for r in info["final_info"]]
    assert list(env.active) == [True, False, False]
    assert info["episode_id"][1:] == ["", ""]
    obs, reward, terminated, truncated, info = env.step(stop)
    seen += [(r["scene_id"], r["episode_id"]) for r in info["final_info"] if r is not None]
    assert list(terminated) == [True, False, False]
    assert env.exhausted and not env.active.any()
    assert len(seen) == 7 and len(set(seen)) == 7
    # Stepping an exhausted env is a no-op.
    _, reward, terminated, truncated, info = env.step(stop)
    assert not terminated.any() and not info["_final_info"].any()


def test_cycle_restarts_at_first_episode(small):
    env = make(small, n=4, cycle=True, max_episodes=6)
    env.reset()
    first = list(env.last_info["episode_id"])
    stop = np.zeros(4, dtype=np.int32)
    env.step(stop)  # episodes 0-3 end; 4, 5, 0, 1 start
    ids = env.last_info["episode_id"]
    assert ids[2:] == first[:2]
    assert env.episodes_started == 8 and not env.exhausted


def test_step_limit_truncates(small):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides={**small, "sim.max_steps": 3})
    env.reset()
    for t in range(3):
        _, reward, terminated, truncated, info = env.step(turning(2))
    assert truncated.all() and not terminated.any()
    assert all(r["steps"] == 3 and r["success"] == 0 for r in info["final_info"])
    assert env.agent_steps == 6


def test_reset_replays_the_same_episodes(small):
    env = make(small, n=2)
    obs = env.reset()
    ids, pos = env.last_info["episode_id"], np.array(obs["position"])
    env.step(np.array([1, 2], dtype=np.int32))
    obs = env.reset()
    assert env.last_info["episode_id"] == ids
    assert np.array_equal(obs["position"], pos)


def test_actions_accept_integer_array_likes(small):
    env = make(small, n=2)
    env.reset()
    env.step([2, 3])
    env.step(np.array([2, 3], dtype=np.int64))
    env.step(np.array([2, 3], dtype=np.uint8))
    assert env.agent_steps == 6


def test_view_outlives_env_without_crash(small):
    # In a child process, so that a use-after-free would show as a failed run instead of killing pytest.
    code = textwrap.dedent(f"""
        import gc, weakref, numpy as np, batchnav
        env = batchnav.BatchEnv({config("random")!r}, num_envs=2, overrides={small!r})
        obs = env.reset()
        depth, pos = obs["depth"], obs["position"]
        expected = float(np.array(depth).sum())
        alive = weakref.ref(env)
        del env, obs
        gc.collect()
        assert alive() is not None            # the views keep the env alive
        assert float(depth.sum()) == expected and np.isfinite(pos).all()
        del depth, pos
        gc.collect()
        assert alive() is None                 # and nothing else does
        print("ok")
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"


def test_env_is_freed_without_views(small):
    env = make(small, n=2)
    env.reset()
    env.step(turning(2))
    alive = weakref.ref(env)
    del env
    gc.collect()
    assert alive() is None


def test_expert_actions(small):
    env = batchnav.BatchEnv(config("oracle"), num_envs=2, overrides=small, expert=True)
    env.reset()
    a = env.expert_actions()
    assert a.shape == (2,) and a.dtype == np.int32 and ((a >= 0) & (a < 4)).all()


def test_gym_wrapper(small):
    from batchnav.gym import BatchNavVectorEnv
    envs = BatchNavVectorEnv(config("random"), num_envs=2, overrides=small, copy=True)
    obs, info = envs.reset(seed=3)
    assert obs["depth"].shape == (2, 96, 128) and obs["depth"].flags.writeable  # copies
    assert envs.observation_space["depth"].shape == (2, 96, 128)
    assert envs.single_observation_space["depth"].shape == (96, 128)
    actions = envs.action_space.sample()
    assert actions.shape == (2,) and envs.action_space.contains(actions)
    assert envs.single_action_space.n == 4
    obs2, reward, terminated, truncated, info = envs.step(actions)
    assert reward.shape == (2,) and "final_info" in info
    assert obs["depth"] is not obs2["depth"]
    envs.close()
    with pytest.raises(RuntimeError):
        envs.step(actions)


def test_gil_is_released_during_step(small):
    import threading
    import time
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides={**small, "camera.width": 64, "camera.height": 48})
    env.reset()
    actions = np.full((2000, 2), batchnav.TURN_LEFT, dtype=np.int32)
    go, stop = threading.Event(), threading.Event()
    result = {"ticks": 0, "error": None}

    def other_thread():
        go.wait()
        time.sleep(0.05)  # the main thread is inside benchmark_cpp by now
        try:
            env.step(actions[0])
        except RuntimeError as e:
            result["error"] = str(e)
        while not stop.is_set():
            result["ticks"] += 1  # runs only while the main thread does not hold the GIL

    worker = threading.Thread(target=other_thread)
    worker.start()
    go.set()
    try:
        timing = env.benchmark_cpp(actions)
        ticks = result["ticks"]
    finally:
        stop.set()
        worker.join()
    assert timing["agent_steps"] == 4000
    assert ticks > 0, "the other thread never ran during the C++ loop"
    assert result["error"] and "another thread" in result["error"]
