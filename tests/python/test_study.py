"""batchnav.study(): a 2x2 study in-process returns one record per cell with intervals and paired tests, the
effects, a DataFrame when pandas is installed, the same numbers as the CLI's study.json; spec errors raise
ValueError naming file, line and key."""
import json

import pytest

import batchnav

from conftest import REPO, config, run_cli


def write_spec(tmp_path, dataset, name="s"):
    spec = tmp_path / f"{name}.yaml"
    spec.write_text(
        f"name: {name}\n"
        f"set: [dataset.path={dataset}, camera.width=128, camera.height=96]\n"
        "dataset: {episodes_per_scene: 2}\n"
        "arms:\n"
        f"  - {{name: oracle, config: {config('oracle')}}}\n"
        f"  - {{name: random, config: {config('random')}}}\n"
        "factors:\n"
        "  steps:\n"
        "    - {name: long, set: [sim.max_steps=500]}\n"
        "    - {name: short, set: [sim.max_steps=30]}\n"
        "baseline: oracle\n"
        "statistics: {resamples: 300, permutations: 500}\n")
    return spec


def test_study_records_effects_and_dataframe(tmp_path, dataset):
    spec = write_spec(tmp_path, dataset)
    result = batchnav.study(spec, out=tmp_path / "out", threads=1)
    assert [r["cell"] for r in result.records] == ["oracle__long", "oracle__short", "random__long", "random__short"]
    first = result.records[0]
    assert first["arm"] == "oracle" and first["steps"] == "long" and first["episodes"] == 4
    assert first["success_rate_lo"] <= first["success_rate"] <= first["success_rate_hi"]
    assert first["baseline"] is None and first["diff_spl"] is None
    rnd = result.records[2]
    assert rnd["baseline"] == "oracle__long"
    assert rnd["diff_success_rate"] == pytest.approx(rnd["success_rate"] - first["success_rate"])
    assert 0 < rnd["p_success_rate"] <= 1
    assert [e["kind"] for e in result.effects] == ["main", "main", "interaction"]
    assert "| random__short | oracle__short |" in result.table
    with open(tmp_path / "out" / "study.json") as f:
        assert json.load(f)["cells"][3]["cell"] == "random__short"
    pandas = pytest.importorskip("pandas")
    assert isinstance(result.dataframe, pandas.DataFrame)
    assert list(result.dataframe["cell"]) == [r["cell"] for r in result.records]
    # Running again without resume is refused; with resume nothing runs and the records are the same.
    with pytest.raises(ValueError, match="already holds a study"):
        batchnav.study(spec, out=tmp_path / "out")
    again = batchnav.study(spec, out=tmp_path / "out", resume=True)
    assert again.records == result.records


def test_study_matches_the_cli(tmp_path, dataset, cli):
    # Overrides apply to every cell after the spec's own: 1 episode per scene instead of the spec's 2.
    spec = write_spec(tmp_path, dataset, "c")
    py = batchnav.study(spec, out=tmp_path / "py", threads=2, dataset__episodes_per_scene=1)
    done = run_cli(cli, "study", "--spec", spec, "--set", "dataset.episodes_per_scene=1", "--out", tmp_path / "cli",
                   "--threads", "1", "--quiet")
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "cli" / "study.json") as f:
        data = json.load(f)
    assert [c["episodes"] for c in data["cells"]] == [2, 2, 2, 2]
    # The report says what the cells ran: 1 per scene, and the override that made it so.
    assert data["episodes_per_scene"] == 1 and data["command_line_set"] == ["dataset.episodes_per_scene=1"]
    assert "the first 1 of each scene. Command line: `--set dataset.episodes_per_scene=1`" in py.table
    for a, b in zip(py.data["cells"], data["cells"]):
        for key in ("success_rate", "spl", "aspl", "vs_baseline"):
            assert a[key] == b[key], key
    assert py.effects == data["effects"]


def test_bad_spec_names_file_line_and_key(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text(f"arms:\n  - {{name: fpe, config: {config('fpe')}}}\nfactors:\n  perception: []\nbaseline: fpe\n")
    with pytest.raises(ValueError, match=r"bad.yaml:4: factors.perception: expected a non-empty list"):
        batchnav.study(spec, out=tmp_path / "out")
    spec.write_text(f"arms:\n  - {{name: fpe, config: {config('fpe')}}}\nbaseline: nope\n")
    with pytest.raises(ValueError, match=r"bad.yaml:3: baseline: 'nope' is not one of the arms"):
        batchnav.study(spec, out=tmp_path / "out")
