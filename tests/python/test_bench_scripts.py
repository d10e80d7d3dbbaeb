"""bench/full_split.sh: one eval under /usr/bin/time gives one JSON line (wall, CPU, peak RSS, steps, load) that
is also appended beside the results; it never writes into an existing results folder."""
import json
import subprocess

import pytest

from conftest import REPO, config


def full_split(cli, dataset, out, *extra):
    return subprocess.run(
        ["bash", str(REPO / "bench" / "full_split.sh"), "--bin", str(cli), "--config", config("oracle"),
         "--dataset", str(dataset), "--episodes", "2", "--threads", "1", "--batch", "2",
         "--set", "camera.width=128", "--set", "camera.height=96", "--out", str(out), *extra],
        capture_output=True, text=True, timeout=600)


def test_full_split_prints_and_appends_one_json_line(tmp_path, dataset, cli):
    out = tmp_path / "runs" / "oracle"
    r = full_split(cli, dataset, out)
    if "/usr/bin/time not found" in r.stderr:
        pytest.skip("/usr/bin/time is not installed")
    assert r.returncode == 0, r.stderr
    line = json.loads(r.stdout.strip().splitlines()[-1])
    assert line["bench"] == "full_split" and line["config"] == "oracle" and line["episodes"] == 2
    assert line["agent_steps"] > 0 and line["cpu_s"] > 0 and line["wall_s"] > 0 and line["peak_rss_mib"] > 10
    assert line["cpu_ms_per_step"] == pytest.approx(1000 * line["cpu_s"] / line["agent_steps"], rel=1e-2)
    assert len(line["loadavg_before"]) == 3 and line["cpus"] >= 1
    assert (out / "summary.json").exists()
    appended = (tmp_path / "runs" / "full_split.jsonl").read_text().splitlines()
    assert [json.loads(x) for x in appended] == [line]
    # The same folder again: refused before anything runs, the first run's results untouched.
    before = (out / "episodes.jsonl").read_text()
    again = full_split(cli, dataset, out)
    assert again.returncode == 2 and "already exists" in again.stderr
    assert (out / "episodes.jsonl").read_text() == before
