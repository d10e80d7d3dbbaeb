"""The examples in tools/examples run end to end on the tiny dataset."""
import os
import subprocess
import sys

from conftest import REPO


def run_example(name, *args):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    run = subprocess.run([sys.executable, str(REPO / "tools" / "examples" / name), *args], capture_output=True,
                         text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stderr
    return run.stdout


def test_random_agent(dataset):
    out = run_example("random_agent.py", "--dataset", str(dataset), "--num-envs", "3", "--steps", "40",
                      "--set", "camera.width=96", "--set", "camera.height=72")
    assert "agent-steps/s" in out and "episodes finished" in out


def test_python_policy(dataset):
    out = run_example("python_policy.py", "--dataset", str(dataset), "--num-envs", "3", "--episodes", "4",
                      "--set", "camera.width=96", "--set", "camera.height=72")
    assert out.splitlines()[0].startswith("4 episodes (0 errors)")
    assert "SR " in out and "SPL " in out
