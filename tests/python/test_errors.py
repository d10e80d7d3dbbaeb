"""Bad input raises a Python exception; config errors carry exactly the message `batchnav eval` prints."""
import numpy as np
import pytest

import batchnav
from conftest import config, run_cli, set_args


def cli_message(cli, config_path, overrides):
    run = run_cli(cli, "eval", "--config", config_path, *set_args(overrides), "--quiet", "--episodes", 1)
    assert run.returncode == 2, run.stderr
    prefix = "batchnav eval: error: "
    line = run.stderr.strip()
    assert line.startswith(prefix), line
    return line[len(prefix):]


def expect_cli_error(cli, config_path, overrides):
    """BatchEnv and evaluate both raise ValueError with the CLI's message."""
    message = cli_message(cli, config_path, overrides)
    with pytest.raises(ValueError) as env_error:
        batchnav.BatchEnv(config_path, num_envs=1, overrides=overrides)
    assert str(env_error.value) == message
    with pytest.raises(ValueError) as eval_error:
        batchnav.evaluate(config_path, overrides, episodes=1)
    assert str(eval_error.value) == message
    return message


def test_unknown_key(small, cli):
    message = expect_cli_error(cli, config("oracle"), {**small, "camera.widht": 64})
    assert "camera.widht" in message and "camera.width" in message  # the suggestion


def test_value_out_of_range(small, cli):
    message = expect_cli_error(cli, config("oracle"), {**small, "camera.width": 0})
    assert "camera.width" in message


def test_value_of_wrong_type(small, cli):
    message = expect_cli_error(cli, config("oracle"), {**small, "sim.max_steps": "many"})
    assert "sim.max_steps" in message


def test_unknown_policy_name(small, cli):
    message = expect_cli_error(cli, config("oracle"), {**small, "policy.name": "nonsense"})
    assert "policy.name" in message


def test_missing_config_file(small, cli, tmp_path):
    message = expect_cli_error(cli, str(tmp_path / "nope.yaml"), small)
    assert "nope.yaml" in message


def test_malformed_config_file(small, cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("sim:\n  max_steps: [1, 2\n")
    message = expect_cli_error(cli, str(bad), small)
    assert "bad.yaml" in message


def test_missing_dataset(cli, tmp_path):
    message = expect_cli_error(cli, config("oracle"), {"dataset.path": str(tmp_path / "no-data")})
    assert "no-data" in message


def test_bad_num_envs(small):
    with pytest.raises(ValueError, match="num_envs"):
        batchnav.BatchEnv(config("oracle"), num_envs=-1, overrides=small)


def test_step_before_reset(small):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides=small)
    with pytest.raises(RuntimeError, match="before reset"):
        env.step(np.zeros(2, dtype=np.int32))


def test_action_out_of_range(small):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides=small)
    env.reset()
    with pytest.raises(ValueError, match=r"actions\[1\] = 4"):
        env.step(np.array([0, 4], dtype=np.int32))


def test_action_wrong_shape(small):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides=small)
    env.reset()
    with pytest.raises(ValueError, match=r"shape \(2,\), got \(3\)"):
        env.step(np.zeros(3, dtype=np.int32))


def test_action_not_integer(small):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides=small)
    env.reset()
    with pytest.raises(ValueError, match="integers"):
        env.step(np.array([0.5, 1.0]))


def test_expert_actions_without_expert(small):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides=small)
    env.reset()
    with pytest.raises(ValueError, match="expert=True"):
        env.expert_actions()


def test_gen_houses_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="scenes"):
        batchnav.gen_houses(str(tmp_path), scenes=0, episodes_per_scene=1)


def test_no_episode_can_start_while_cycling(small, tmp_path):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides={**small, "dataset.scenes_dir": str(tmp_path)},
                            max_episodes=3)
    with pytest.raises(ValueError, match=r"none of the 3 episodes .* could start \(first error: scene "):
        env.reset()


def test_episodes_that_cannot_start_are_reported_once(small, tmp_path):
    env = batchnav.BatchEnv(config("random"), num_envs=2, overrides={**small, "dataset.scenes_dir": str(tmp_path)},
                            max_episodes=3, cycle=False)
    env.reset()
    errors = env.last_info["errors"]
    assert [e["episode_id"] for e in errors] == ["0", "1", "2"]
    assert all(e["failure_cause"] == "error" and str(tmp_path) in e["error"] for e in errors)
    assert env.exhausted and not env.active.any()
