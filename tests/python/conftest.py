"""Shared fixtures: a tiny synthetic dataset (2 houses x 5 episodes) generated once per session, the repo's
configs, and the `batchnav` CLI of the same build (for comparisons with the command line)."""
import os
import subprocess
from pathlib import Path

import pytest

import batchnav

REPO = Path(__file__).resolve().parents[2]
# build/python/batchnav/__init__.py -> build/bin/batchnav
CLI = Path(os.environ.get("BATCHNAV_BIN", Path(batchnav.__file__).resolve().parents[2] / "bin" / "batchnav"))


def config(name):
    return str(REPO / "configs" / f"{name}.yaml")


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory):
    """Navmeshes batchnav builds go to a private cache folder (also for the CLI runs), never ~/.cache."""
    os.environ["XDG_CACHE_HOME"] = str(tmp_path_factory.mktemp("cache"))


@pytest.fixture(scope="session")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("houses")
    batchnav.gen_houses(str(root), scenes=2, episodes_per_scene=5, seed=11)
    return root


@pytest.fixture(scope="session")
def small(dataset):
    """Overrides for most tests: the tiny dataset and a 128x96 camera."""
    return {"dataset.path": str(dataset), "camera.width": 128, "camera.height": 96}


@pytest.fixture(scope="session")
def cli():
    if not CLI.exists():
        pytest.skip(f"{CLI} not built (set BATCHNAV_BIN)")
    return CLI


def run_cli(cli, *args):
    return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=600)


def set_args(overrides):
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={v}"]
    return out
