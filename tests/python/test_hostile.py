"""Values from Python are range-checked before any narrowing; a results folder is never silently reused."""
import numpy as np
import pytest

import batchnav
from conftest import config


@pytest.mark.parametrize("dtype,bad", [(np.int64, 2**32 + 1), (np.int64, -2**40), (np.uint64, 2**64 - 1),
                                       (np.uint32, 2**32 - 3), (np.int8, -1), (np.int16, 4)])
def test_wide_actions_are_checked_before_narrowing(small, dtype, bad):
    # Regression: int64 2**32 + 1 became 1 (MOVE_FORWARD) when cast to int32.
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides=small)
    env.reset()
    with pytest.raises(ValueError, match=r"actions\[1\] = %d is not an action" % bad):
        env.step(np.array([0, bad], dtype=dtype))
    with pytest.raises(ValueError, match=r"is not an action"):
        env.benchmark_cpp(np.array([[0, 1], [2, bad]], dtype=dtype))
    env.step(np.array([1, 2], dtype=dtype))  # in-range values of the same dtype still work


def test_python_int_list_of_actions(small):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides=small)
    env.reset()
    with pytest.raises(ValueError, match=r"actions\[0\] = 4294967297"):
        env.step([2**32 + 1, 0])


def test_num_envs_is_range_checked(small):
    with pytest.raises(ValueError, match=r"num_envs must be in \[0, 65536\]"):
        batchnav.BatchEnv(config("random"), num_envs=2_000_000_000, overrides=small)


@pytest.mark.parametrize("kwargs,flag", [({"batch": 2_000_000_000}, "--batch"), ({"batch": -1}, "--batch"),
                                         ({"threads": -2}, "--threads"), ({"episodes": 0}, "--episodes"),
                                         ({"episodes": -5}, "--episodes")])
def test_evaluate_flags_are_range_checked(small, tmp_path, kwargs, flag):
    with pytest.raises(ValueError, match=flag + " must be"):
        batchnav.evaluate(config("random"), small, out=tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()


def test_evaluate_refuses_a_used_folder_unless_told(small, tmp_path):
    batchnav.evaluate(config("random"), small, episodes=2, out=tmp_path)
    with pytest.raises(ValueError, match="is not empty"):
        batchnav.evaluate(config("random"), small, episodes=2, out=tmp_path)
    summary = batchnav.evaluate(config("oracle"), small, episodes=2, out=tmp_path, overwrite=True)
    assert summary["method"] == "oracle"
    assert len(list(tmp_path.glob("replaced-*/episodes.jsonl"))) == 1
    with pytest.raises(ValueError, match="policy.name"):
        batchnav.evaluate(config("random"), small, episodes=3, out=tmp_path, resume=True)
