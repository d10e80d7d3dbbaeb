"""evaluate(..., shard=(i, n)) and merge(): shards merge to the rows and summary of one unsharded run."""
import json

import pytest

import batchnav
from conftest import config

TIMING = ("wall_s", "steps_per_s", "llm_wait_s", "threads", "batch", "resumed_episodes", "shard", "merged",
          "results_dir")


def comparable_rows(path):
    return sorted(json.dumps({k: v for k, v in r.items() if k != "wall_s"}, sort_keys=True)
                  for r in batchnav.load_results(path))


def comparable_summary(summary):
    return {k: v for k, v in summary.items() if k not in TIMING}


def test_shards_merge_to_one_run(small, tmp_path):
    one = batchnav.evaluate(config("oracle"), small, out=tmp_path / "one")
    for i in range(3):
        shard = batchnav.evaluate(config("oracle"), small, out=tmp_path / "sharded", shard=(i, 3), threads=1)
        assert shard["shard"] == {"index": i, "count": 3, "episodes": shard["episodes"] + shard["errors"],
                                  "selected_episodes": 10}
        assert shard["results_dir"].endswith(f"shards/{i}-of-3")
    merged = batchnav.merge(tmp_path / "sharded")
    assert merged["merged"]["complete"]
    assert merged["results_dir"] == str(tmp_path / "sharded")
    assert comparable_rows(tmp_path / "sharded") == comparable_rows(tmp_path / "one")
    assert comparable_summary(merged) == comparable_summary(one)
    # The report's summary fields are part of what must match: intervals, failure causes, per category.
    assert merged["success_rate_ci"] == one["success_rate_ci"] and len(merged["success_rate_ci"]) == 2
    assert sum(merged["failure_causes"].values()) == 10 and merged["per_category"] == one["per_category"]


def test_merge_names_a_missing_shard(small, tmp_path):
    batchnav.evaluate(config("random"), small, out=tmp_path, shard="0/2")
    with pytest.raises(ValueError, match="shard 1-of-2: not started"):
        batchnav.merge(tmp_path)
    partial = batchnav.merge(tmp_path, allow_partial=True)
    assert not partial["merged"]["complete"]
    assert partial["merged"]["missing_episodes"] == 5


def test_bad_shard_is_a_value_error(small, tmp_path):
    with pytest.raises(ValueError, match="--shard '3/3'"):
        batchnav.evaluate(config("random"), small, out=tmp_path, shard=(3, 3))
    with pytest.raises(ValueError, match="expected \\(i, n\\)"):
        batchnav.evaluate(config("random"), small, out=tmp_path, shard=3)


def test_an_empty_shard_names_why_it_has_no_metric(small, tmp_path):
    # 2 episodes in 3 shards: the first gets none; like any run without a metric, that is an error unless allowed.
    with pytest.raises(RuntimeError, match=r"shard 0/3 holds none of the 2 selected episodes \(more shards than "
                                           r"episodes\)"):
        batchnav.evaluate(config("random"), small, out=tmp_path, shard=(0, 3), episodes=2)
    summary = batchnav.evaluate(config("random"), small, out=tmp_path / "allowed", shard=(0, 3), episodes=2,
                                allow_errors=True)
    assert summary["episodes"] == 0 and summary["success_rate"] is None
