"""`batchnav report` / batchnav.report: the HTML page is opened in headless Chromium from file:// and must load
without console errors or network requests, render every figure (non-blank pixels) and show the numbers of
summary.json. A screenshot of the 3-run example is kept in <build>/test-output/report/."""
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import batchnav
from browser import Browser, chromium_path, ink
from conftest import config, run_cli, set_args

OUTPUT = Path(batchnav.__file__).resolve().parents[2] / "test-output" / "report"


def eval_run(cli, policy, overrides, out, *extra):
    run = run_cli(cli, "eval", "--config", config(policy), *set_args(overrides), "--out", out, "--quiet", *extra)
    assert run.returncode == 0, run.stderr
    return out


@pytest.fixture(scope="module")
def runs(cli, small, tmp_path_factory):
    """Three real runs on 8 episodes: oracle (with --save-vis 2 and --profile), random, FPE (at most 200 steps,
    with --profile)."""
    root = tmp_path_factory.mktemp("runs")
    return [eval_run(cli, "oracle", small, root / "oracle", "--episodes", 8, "--save-vis", 2, "--profile"),
            eval_run(cli, "random", small, root / "random", "--episodes", 8),
            eval_run(cli, "fpe", {**small, "sim.max_steps": 200}, root / "fpe", "--episodes", 8, "--profile")]


@pytest.fixture(scope="module")
def browser():
    executable = chromium_path()
    if executable is None:
        pytest.fail("chromium is not installed (Debian: apt install chromium; tools/packages.txt lists it)")
    b = Browser(executable)
    yield b
    b.close()


def summary_of(run):
    return json.loads((Path(run) / "summary.json").read_text())


def figure_names(html_path):
    return re.findall(r'<figure id="fig-([a-z_]+)">', Path(html_path).read_text())


def check_page(browser, html_path):
    """Opens the page; asserts no console error and no request but the page itself. Returns the page."""
    page = browser.open(Path(html_path).resolve().as_uri())
    assert page.console_errors() == []
    # Inline images (data: URLs) show up as requests too; nothing may come from a file or a server.
    requests = [url for url in page.requests() if not url.startswith("data:")]
    assert requests == [Path(html_path).resolve().as_uri()], requests
    return page


def check_figures_render(page, expected):
    boxes = page.evaluate("""Array.from(document.querySelectorAll('figure')).map(f => {
        const s = f.querySelector('svg').getBoundingClientRect();
        return {id: f.id, x: s.left + window.scrollX, y: s.top + window.scrollY, width: s.width, height: s.height};
    })""")
    assert [b["id"] for b in boxes] == [f"fig-{name}" for name in expected]
    for box in boxes:
        assert box["width"] > 100 and box["height"] > 80, box
        share, colours = ink(page.screenshot({k: box[k] for k in ("x", "y", "width", "height")}))
        assert share > 0.02 and colours > 8, (box["id"], share, colours)


def table_cells(page):
    return page.evaluate("""Array.from(document.querySelectorAll('td[data-run]')).map(td => ({
        run: td.dataset.run, key: td.dataset.key, value: td.dataset.value, text: td.textContent}))""")


def pct(v):
    return f"{100 * v:.1f}"


def check_tables_hold_summary(page, run_dirs):
    cells = {(c["run"], c["key"]): c for c in table_cells(page)}
    for run in run_dirs:
        s = summary_of(run)
        name = Path(run).name
        for key in ("success_rate", "spl", "soft_spl", "aspl"):
            cell = cells[(name, key)]
            assert float(cell["value"]) == s[key], (name, key)
            lo, hi = s[key + "_ci"]
            assert cell["text"] == f"{pct(s[key])} [{pct(lo)}, {pct(hi)}]"
        for key in ("episodes", "errors", "api_calls", "prompt_tokens", "completion_tokens", "plans",
                    "empty_avm_plans", "llm_fallbacks", "llm_retries"):
            assert float(cells[(name, key)]["value"]) == s[key], (name, key)
            assert cells[(name, key)]["text"] == str(s[key])
        assert cells[(name, "cost_usd")]["text"] == f"{s['cost_usd']:.2f}"
        assert cells[(name, "runtime_h")]["text"] == f"{s['wall_s'] / 3600:.3f}"
        assert cells[(name, "empty_avm_rate")]["text"] == pct(s["empty_avm_rate"])
        for cause, count in s["failure_causes"].items():
            assert cells[(name, "cause:" + cause)]["text"] == str(count)
        for category, m in s["per_category"].items():
            cell = cells[(name, "category_sr:" + category)]
            assert float(cell["value"]) == m["success_rate"]
            assert cell["text"].startswith(f"{pct(m['success_rate'])} / {pct(m['spl'])} (n={m['episodes']})")


def test_three_run_report_in_chromium(cli, runs, browser, tmp_path):
    out = tmp_path / "three" / "report.html"
    out.parent.mkdir()
    result = run_cli(cli, "report", *runs, "--out", out, "--baseline", runs[2])
    assert result.returncode == 0, result.stderr
    assert f"report: {out}" in result.stdout
    names = figure_names(out)
    assert names == ["success_spl", "failure_causes", "category_sr", "spl_vs_distance", "steps_wall_time",
                     "profile_stages", "profile_kernels", "paired_differences"]
    for name in names:  # each figure also as PDF and SVG for papers
        assert (out.parent / "report_figures" / f"{name}.pdf").read_bytes().startswith(b"%PDF")
        assert b"<svg" in (out.parent / "report_figures" / f"{name}.svg").read_bytes()[:2000]
    text = out.read_text()
    # Nothing to fetch: no script, no style sheet, no link or source outside the page (XML namespace names are
    # not fetched), no url() but to an element of the page.
    assert "<script" not in text and "<link" not in text
    assert not re.findall(r'(?:src|href)="(?:https?:|//)', text)
    assert not re.findall(r"url\((?!#)", text)

    page = check_page(browser, out)
    check_figures_render(page, names)
    check_tables_hold_summary(page, runs)
    # The oracle and FPE (its default controller, as in the paper) steer with the ground-truth navmesh follower:
    # privileged information, flagged on the page; the random walk does not.
    assert [summary_of(r)["privileged_controller"] for r in runs] == [True, False, True]
    privileged = page.evaluate("document.getElementById('privileged').textContent")
    assert privileged.startswith("Privileged information: oracle, fpe used the ground-truth navmesh follower"), \
        privileged
    assert "random" not in privileged
    labels = page.evaluate("Array.from(document.querySelectorAll('#table1 tr')).slice(1).map(tr => "
                           "tr.cells[0].textContent)")
    assert labels == ["oracle (GT follower)", "random", "fpe (GT follower)"]
    # Nothing sticks out of the 1200 px window (a wide table scrolls in its own box).
    assert page.evaluate("document.documentElement.scrollWidth") <= page.evaluate("window.innerWidth")
    # The paired comparison holds the C++ numbers (batchnav compare --format json).
    compare = batchnav.compare(runs, baseline=runs[2])
    diffs = {d["run"]: d for d in compare["all"]["differences"]}
    shown = page.evaluate("Array.from(document.querySelectorAll('#differences td[data-key=d_success_rate]'))"
                          ".map(td => td.dataset.value)")
    assert float(shown[0]) == diffs["oracle"]["success_rate"]["diff"]
    p_spl = page.evaluate("document.querySelector('#differences [data-key=p_spl]').textContent")
    assert p_spl == f"p = {diffs['oracle']['spl']['p_value']:.3g}"
    # --save-vis thumbnails of the oracle run, inline, linking to the pictures.
    thumbs = page.evaluate("Array.from(document.querySelectorAll('.thumb img')).map(i => [i.src.slice(0, 22), "
                           "i.naturalWidth, i.parentElement.getAttribute('href')])")
    assert len(thumbs) == 2
    for src, width, href in thumbs:
        assert src == "data:image/png;base64," and width > 50
        assert (out.parent / href).is_file()

    OUTPUT.mkdir(parents=True, exist_ok=True)
    (OUTPUT / "three_runs.png").write_bytes(page.screenshot())
    shutil.copyfile(out, OUTPUT / "three_runs.html")
    page.close()
    print(f"screenshot: {OUTPUT / 'three_runs.png'}")


@pytest.fixture(scope="module")
def broken_runs(cli, small, tmp_path_factory):
    root = tmp_path_factory.mktemp("broken")
    # A split file that holds no episode; a scenes folder that does not exist: every episode an error row.
    split = root / "empty_split.json"
    split.write_text('{"episodes": []}')
    empty = run_cli(cli, "eval", "--config", config("oracle"), *set_args({**small, "dataset.episodes": split}),
                    "--out", root / "empty", "--quiet")
    assert empty.returncode == 3 and f"the split file {split} holds no episodes" in empty.stderr
    errors = run_cli(cli, "eval", "--config", config("oracle"),
                     *set_args({**small, "dataset.scenes_dir": root / "missing"}), "--out", root / "errors",
                     "--episodes", 4, "--quiet", "--allow-errors")
    assert errors.returncode == 0, errors.stderr
    assert "all 4 episodes failed" in errors.stderr
    return root / "empty", root / "errors"


@pytest.mark.parametrize("which", [0, 1])
def test_report_without_episodes_says_so(broken_runs, browser, tmp_path, which):
    run = broken_runs[which]
    out = batchnav.report([run], out=tmp_path / "r.html")
    assert out == str(tmp_path / "r.html")
    html_text = Path(out).read_text()
    assert figure_names(out) == []
    assert 'id="no-figures"' in html_text and "no episodes" in html_text
    if which == 1:
        assert "all 4 episodes failed" in html_text and "missing" in html_text
    page = check_page(browser, out)
    assert page.evaluate("document.querySelectorAll('figure, svg').length") == 0
    assert "no episodes" in page.evaluate("document.getElementById('no-episodes').textContent")
    page.close()


def test_llm_costs_and_a_run_without_episodes(runs, broken_runs, browser, tmp_path):
    """A run whose rows record LLM calls and cost (hand-made from the random run) gets the Table 2 figure; a run
    without metrics beside it is named in a note and left out of the figures."""
    llm = tmp_path / "llm"
    shutil.copytree(runs[1], llm)
    rows = [json.loads(line) for line in (llm / "episodes.jsonl").read_text().splitlines()]
    for i, r in enumerate(rows):
        r.update(api_calls=3 + i, prompt_tokens=1000 * (3 + i), completion_tokens=50 * (3 + i), cost_usd=0.0025 * (3 + i))
    (llm / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    # A run with a detector model may stop on a false detection: that cause gets its own colour and column.
    assert rows[0]["failure_cause"] == "bad_stop"
    rows[0]["failure_cause"] = "false_detection_stop"
    (llm / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    summary = summary_of(llm)
    for key in ("api_calls", "prompt_tokens", "completion_tokens", "cost_usd"):
        summary[key] = sum(r[key] for r in rows)
    summary["failure_causes"]["bad_stop"] -= 1
    summary["failure_causes"]["false_detection_stop"] = 1
    (llm / "summary.json").write_text(json.dumps(summary))
    out = batchnav.report([llm, broken_runs[1]], out=tmp_path / "cost.html")
    names = figure_names(out)
    assert names == ["success_spl", "failure_causes", "category_sr", "spl_vs_distance", "steps_wall_time", "llm_cost"]
    text = Path(out).read_text()
    assert "<th>bad_stop</th><th>false_detection_stop</th><th>never_saw_target</th>" in text
    assert "<b>errors</b>: no episodes: all 4 episodes failed" in text
    assert "The runs share no episode without an error row" in text
    page = check_page(browser, out)
    check_figures_render(page, names)
    check_tables_hold_summary(page, [llm])
    page.close()


def test_not_a_run_folder_is_an_error_naming_it(cli, runs, tmp_path):
    stray = tmp_path / "holiday-photos"
    stray.mkdir()
    (stray / "notes.txt").write_text("hi")
    result = run_cli(cli, "report", runs[0], stray, "--out", tmp_path / "x.html")
    assert result.returncode == 2
    assert f"{stray} is not a batchnav run: no summary.json" in result.stderr
    assert not (tmp_path / "x.html").exists()
    with pytest.raises(ValueError, match="holiday-photos is not a batchnav run"):
        batchnav.report([stray], out=tmp_path / "y.html")
    result = run_cli(cli, "report", tmp_path / "nowhere")
    assert result.returncode == 2 and "nowhere: no such folder" in result.stderr
    result = run_cli(cli, "compare", runs[0], stray)
    assert result.returncode == 2 and "holiday-photos is not a batchnav run" in result.stderr


def test_report_and_compare_of_a_study_folder(cli, dataset, browser, tmp_path):
    """A study folder stands for its cells: compare and report take it as one argument, with the study's baseline
    arm's first cell as the baseline (the arm is the second here); the report says which study the runs are cells
    of and shows the study's own analysis (cells vs the baseline arm at the same levels, effects) from study.json."""
    spec = tmp_path / "grid.yaml"
    spec.write_text(f"name: grid\nset: [dataset.path={dataset}, camera.width=128, camera.height=96]\n"
                    "dataset: {episodes_per_scene: 2}\n"
                    f"arms:\n  - {{name: rand, config: {config('random')}}}\n"
                    f"  - {{name: gt, config: {config('oracle')}}}\n"
                    "factors:\n  steps:\n    - {name: long, set: [sim.max_steps=500]}\n"
                    "    - {name: short, set: [sim.max_steps=30]}\n"
                    "baseline: gt\nstatistics: {resamples: 300, permutations: 500}\n")
    study = tmp_path / "study"
    ran = run_cli(cli, "study", "--spec", spec, "--out", study, "--quiet", "--threads", 1)
    assert ran.returncode == 0, ran.stderr
    cells = ["rand__long", "rand__short", "gt__long", "gt__short"]
    compared = run_cli(cli, "compare", study)
    assert compared.returncode == 0, compared.stderr
    assert "Paired differences vs the baseline gt__long" in compared.stdout
    assert "| gt__long (baseline) (GT follower) | gt__long |" in compared.stdout
    assert "Privileged information: gt__long, gt__short used the ground-truth navmesh follower" in compared.stdout
    as_json = batchnav.compare(study)
    assert [r["name"] for r in as_json["runs"]] == cells and as_json["baseline"] == "gt__long"
    assert all(r["study"] == str(study) for r in as_json["runs"])

    result = run_cli(cli, "report", study)
    assert result.returncode == 0, result.stderr
    out = study / "report.html"
    assert f"report: {out}" in result.stdout
    assert figure_names(out)[-1] == "paired_differences"
    text = out.read_text()
    assert "Paired comparison vs the baseline gt__long" in text
    assert "<title>batchnav report: study grid</title>" in text
    assert f"Study <code>{study}</code>: its 4 cells ({', '.join(cells)}) are the runs here" in text
    page = check_page(browser, out)
    check_tables_hold_summary(page, [study / "cells" / c for c in cells])
    assert "gt__long, gt__short used the ground-truth" in page.evaluate(
        "document.getElementById('privileged').textContent")
    # The study's own analysis, with study.json's numbers: rand__short is compared with gt__short, not gt__long.
    analysis = json.loads((study / "study.json").read_text())
    shown = page.evaluate("Array.from(document.querySelectorAll('#study-cells tr')).slice(1).map(tr => "
                          "[tr.cells[0].textContent, tr.cells[1].textContent, tr.cells[3].dataset.value])")
    expected = [[c["cell"], c["vs_baseline"]["baseline"], c["vs_baseline"]["success_rate"]["estimate"]]
                for c in analysis["cells"] if c["vs_baseline"]]
    assert [[a, b, float(v)] for a, b, v in shown] == expected
    assert ["rand__short", "gt__short"] in [row[:2] for row in shown]
    effects = page.evaluate("document.querySelectorAll('#study-effects tr').length")
    assert effects == 1 + len(analysis["effects"]) and len(analysis["effects"]) == 3
    OUTPUT.mkdir(parents=True, exist_ok=True)
    (OUTPUT / "study.png").write_bytes(page.screenshot())
    page.close()
    # The study continues untroubled by the report in its folder.
    again = run_cli(cli, "study", "--spec", spec, "--out", study, "--quiet", "--resume")
    assert again.returncode == 0, again.stderr


def test_report_of_a_sharded_run(cli, small, browser, tmp_path):
    """Before `batchnav merge` the run folder is not a run (the error says to merge); after it, its report holds
    the merged summary.json's numbers."""
    run = tmp_path / "sharded"
    for i in range(2):
        shard = run_cli(cli, "eval", "--config", config("random"), *set_args(small), "--out", run, "--shard",
                        f"{i}/2", "--episodes", 6, "--quiet")
        assert shard.returncode == 0, shard.stderr
    early = run_cli(cli, "report", run)
    assert early.returncode == 2
    assert f"it holds the shards of a sharded run (shards/0-of-2, ...) but not their merge; `batchnav merge {run}`" \
        in early.stderr
    early = run_cli(cli, "compare", run, run / "shards" / "0-of-2")
    assert early.returncode == 2 and f"`batchnav merge {run}`" in early.stderr
    merged = run_cli(cli, "merge", run)
    assert merged.returncode == 0, merged.stderr
    result = run_cli(cli, "report", run)
    assert result.returncode == 0, result.stderr
    assert summary_of(run)["merged"]["complete"]
    page = check_page(browser, run / "report.html")
    check_tables_hold_summary(page, [run])
    page.close()
    # Each shard is a run of its own as well: compared with the merge, on the episodes it ran.
    both = batchnav.compare([run, run / "shards" / "1-of-2"])
    assert both["shared_episodes"] == summary_of(run / "shards" / "1-of-2")["episodes"]


def test_report_never_replaces_a_file_it_did_not_write(runs, broken_runs, tmp_path):
    mine = tmp_path / "notes.html"
    mine.write_text("<html>my notes</html>")
    with pytest.raises(ValueError, match="was not written by batchnav report"):
        batchnav.report([broken_runs[0]], out=mine)
    assert mine.read_text() == "<html>my notes</html>"
    (tmp_path / "mine_figures").mkdir()
    with pytest.raises(ValueError, match="mine_figures exists and was not written by batchnav report"):
        batchnav.report([broken_runs[0]], out=tmp_path / "mine.html")
    # A report it wrote is replaced, and the figures of the previous report are cleared.
    out = batchnav.report([runs[1]], out=tmp_path / "r.html")
    assert (tmp_path / "r_figures" / "success_spl.pdf").exists()
    batchnav.report([broken_runs[1]], out=out)
    assert figure_names(out) == []
    assert sorted(os.listdir(tmp_path / "r_figures")) == [".batchnav-report"]
    # The default output of a single run is RUN/report.html.
    assert batchnav.report(broken_runs[0]) == os.path.join(str(broken_runs[0]), "report.html")


def test_module_entry_point_and_help(cli):
    env = {**os.environ, "PYTHONPATH": str(Path(batchnav.__file__).resolve().parents[1])}
    help_text = subprocess.run([sys.executable, "-m", "batchnav.report", "--help"], capture_output=True, text=True,
                               env=env, timeout=60)
    assert help_text.returncode == 0 and "--baseline" in help_text.stdout and help_text.stderr == ""
    assert run_cli(cli, "report", "--help").stdout == help_text.stdout


def test_missing_modules_are_named(cli, runs, tmp_path):
    # A batchnav executable without a build tree's package beside it, and no PYTHONPATH: unless the package is
    # installed into the interpreter, `report` names the module it cannot import.
    (tmp_path / "bin").mkdir()
    alone = tmp_path / "bin" / "batchnav"
    shutil.copy(cli, alone)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    installed = subprocess.run(["/usr/bin/python3", "-c", "import batchnav.report"], env=env, capture_output=True).returncode == 0
    result = subprocess.run([str(alone), "report", "--help"], env=env, capture_output=True, text=True, timeout=120)
    if installed:
        assert result.returncode == 0 and "--baseline" in result.stdout
    else:
        assert result.returncode == 2
        assert "the Python module batchnav.report is not built or not importable (ModuleNotFoundError: No module " \
               "named 'batchnav')" in result.stderr, result.stderr
    result = subprocess.run([str(cli), "report", "--help"], env={**os.environ, "BATCHNAV_PYTHON": "/nonexistent/py"},
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "cannot run /nonexistent/py" in result.stderr
    # The Python side names a missing plotting library.
    code = ("import sys; sys.modules['matplotlib'] = None; from batchnav.report import main; "
            f"sys.exit(main([{str(runs[1])!r}, '--out', {str(tmp_path / 'r.html')!r}]))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "batchnav report needs matplotlib (Debian: apt install python3-matplotlib python3-pandas)" in result.stderr


def test_colour_maps_read_in_greyscale():
    """The heat map's lightness rises monotonically; the stacked outcome colours differ in hatch when their grey
    levels are close."""
    import matplotlib
    from batchnav import report as rep
    cmap = matplotlib.colormaps[rep.HEATMAP]

    def grey(rgb):
        r, g, b = rgb[:3]
        return 0.2126 * r + 0.7152 * g + 0.0722 * b

    levels = [grey(cmap(i / 20)) for i in range(21)]
    assert all(b > a for a, b in zip(levels, levels[1:]))
    causes = list(rep.CAUSE_COLOURS)
    for i, a in enumerate(causes):
        for j, b in enumerate(causes):
            if i < j and abs(grey(matplotlib.colors.to_rgb(rep.CAUSE_COLOURS[a])) -
                             grey(matplotlib.colors.to_rgb(rep.CAUSE_COLOURS[b]))) < 0.08:
                assert rep.HATCHES[i % len(rep.HATCHES)] != rep.HATCHES[j % len(rep.HATCHES)], (a, b)
    assert len(set(rep.HATCHES)) == len(rep.HATCHES)
    assert not any(math.isnan(v) for v in levels)
