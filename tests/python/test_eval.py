"""A Python-driven loop, evaluate() and the CLI give the same per-episode results; load_results reads them."""
import json

import numpy as np
import pytest

import batchnav
from conftest import config, run_cli, set_args

# Every field of an episodes.jsonl row except timing.
RESULT_KEYS = ("scene_id", "episode_id", "object_category", "success", "spl", "soft_spl", "aspl", "steps",
               "path_length_m", "geodesic_m", "optimal_actions", "distance_to_goal_m", "failure_cause", "plans",
               "empty_avm_plans", "api_calls", "error")
SUMMARY_KEYS = ("episodes", "errors", "success_rate", "spl", "soft_spl", "aspl", "mean_steps", "agent_steps",
                "empty_avm_rate", "privileged_controller")


def python_loop(policy, overrides, episodes, num_envs):
    """Drives BatchEnv from Python with the config's own policy as the expert, one pass over the episodes."""
    env = batchnav.BatchEnv(config(policy), num_envs=num_envs, overrides=overrides, max_episodes=episodes,
                            cycle=False, expert=True)
    env.reset()
    rows = list(env.last_info["errors"])
    steps = 0
    while not env.exhausted:
        _, reward, terminated, truncated, info = env.step(env.expert_actions())
        rows += [r for r in info["final_info"] if r is not None] + info["errors"]
        for r in info["final_info"]:
            if r is not None:
                assert reward[r["slot"]] == r["success"]
                assert terminated[r["slot"]] != truncated[r["slot"]]
        steps += 1
        assert steps < 10000
    return rows


def cli_eval(cli, policy, overrides, episodes, out):
    run = run_cli(cli, "eval", "--config", config(policy), *set_args(overrides), "--episodes", episodes,
                  "--out", out, "--quiet")
    assert run.returncode == 0, run.stderr
    return batchnav.load_results(out), json.loads((out / "summary.json").read_text())


def by_key(rows):
    return {(r["scene_id"], r["episode_id"]): {k: r[k] for k in RESULT_KEYS} for r in rows}


@pytest.mark.parametrize("policy", ["oracle", "random"])
def test_python_loop_matches_cli(policy, small, cli, tmp_path):
    python_rows = python_loop(policy, small, episodes=10, num_envs=3)
    cli_rows, summary = cli_eval(cli, policy, small, 10, tmp_path / "cli")
    assert len(python_rows) == 10 and len(cli_rows) == 10
    assert by_key(python_rows) == by_key(cli_rows)
    ok = [r for r in python_rows if r["error"] is None]
    assert summary["episodes"] == len(ok)
    assert summary["success_rate"] == pytest.approx(np.mean([r["success"] for r in ok]))
    assert summary["spl"] == pytest.approx(np.mean([r["spl"] for r in ok]))
    if policy == "oracle":
        assert summary["success_rate"] == 1.0  # the ground-truth follower reaches every goal


@pytest.mark.parametrize("policy", ["oracle", "random"])
def test_evaluate_matches_cli(policy, small, cli, tmp_path):
    summary = batchnav.evaluate(config(policy), small, episodes=10, out=tmp_path / "py")
    cli_rows, cli_summary = cli_eval(cli, policy, small, 10, tmp_path / "cli")
    for key in SUMMARY_KEYS:
        assert summary[key] == cli_summary[key], key
    assert summary["config"] == cli_summary["config"]
    assert summary["results_dir"] == str(tmp_path / "py")
    assert by_key(batchnav.load_results(tmp_path / "py")) == by_key(cli_rows)


def test_evaluate_keyword_overrides(small, tmp_path):
    summary = batchnav.evaluate(config("oracle"), {"dataset.path": small["dataset.path"]}, episodes=2,
                                out=tmp_path, camera__width=64, camera__height=48, batch=1)
    assert summary["config"]["camera"]["width"] == 64 and summary["batch"] == 1
    assert summary["episodes"] == 2


def test_evaluate_save_vis_draws_the_first_episodes_only(small, tmp_path):
    batchnav.evaluate(config("oracle"), small, episodes=3, out=tmp_path, save_vis=2)
    folders = sorted(p for p in (tmp_path / "vis").iterdir())
    assert len(folders) == 2
    assert all((p / "episode.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in folders)
    batchnav.evaluate(config("oracle"), small, episodes=3, out=tmp_path / "off")
    assert not (tmp_path / "off" / "vis").exists()


def test_evaluate_without_metrics_raises_unless_errors_are_allowed(small, tmp_path):
    missing = {**small, "dataset.scenes_dir": str(tmp_path / "no-scenes")}
    with pytest.raises(RuntimeError, match=r"all 2 episodes failed: scene file .*no-scenes.* not found"):
        batchnav.evaluate(config("oracle"), missing, episodes=2, out=tmp_path / "raise")
    assert (tmp_path / "raise" / "summary.json").is_file()  # the files are written all the same
    summary = batchnav.evaluate(config("oracle"), missing, episodes=2, out=tmp_path / "allowed", allow_errors=True)
    assert summary["success_rate"] is None and summary["spl_ci"] == [None, None]
    assert summary["errors"] == 2 and summary["failure_causes"]["error"] == 2


def test_load_results_rows(small, tmp_path):
    batchnav.evaluate(config("random"), small, episodes=4, out=tmp_path)
    rows = batchnav.load_results(tmp_path)
    assert len(rows) == 4
    assert all(set(RESULT_KEYS) <= set(r) for r in rows)
    assert rows == batchnav.load_results(tmp_path / "episodes.jsonl")


def test_load_results_skips_torn_last_line(small, tmp_path):
    batchnav.evaluate(config("random"), small, episodes=3, out=tmp_path)
    path = tmp_path / "episodes.jsonl"
    path.write_text(path.read_text() + '{"scene_id": "x", "episo')
    assert len(batchnav.load_results(tmp_path)) == 3


def test_load_results_bad_line_names_file_and_line(small, tmp_path):
    batchnav.evaluate(config("random"), small, episodes=3, out=tmp_path)
    path = tmp_path / "episodes.jsonl"
    lines = path.read_text().splitlines()
    lines[1] = "not json"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"episodes\.jsonl:2: "):
        batchnav.load_results(tmp_path)


def test_load_results_missing_dir(tmp_path):
    with pytest.raises(FileNotFoundError):
        batchnav.load_results(tmp_path / "nothing")


def test_load_results_dataframe(small, tmp_path):
    batchnav.evaluate(config("random"), small, episodes=3, out=tmp_path)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            batchnav.load_results(tmp_path, dataframe=True)
        return
    df = batchnav.load_results(tmp_path, dataframe=True)
    assert len(df) == 3 and "spl" in df.columns
