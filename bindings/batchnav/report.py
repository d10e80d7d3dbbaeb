"""batchnav.report: one self-contained HTML page of one or more batchnav runs, with figures.

    python3 -m batchnav.report RUN [RUN ...] [--out report.html] [--baseline RUN] [--title TEXT]
    batchnav report RUN [RUN ...] ...            (the same, started by the C++ command)
    batchnav.report(["results/fpe", "results/shf"], out="report.html")

A RUN is a folder holding the summary.json and episodes.jsonl that `batchnav eval` (or a shard merge, or a
study cell) writes. The page needs no network: the figures are inline SVG, the thumbnails inline PNG, there is
no script and no external style sheet. Every figure is also written as PDF and SVG into `<out stem>_figures/`
for papers. Statistics come from the C++ side: the intervals of summary.json and, for the paired comparison,
the same code as `batchnav compare --format json` (bindings: compare_runs); nothing is re-estimated here.
"""
import argparse
import base64
import html
import io
import json
import math
import os
import sys
import types

from . import load_results
from ._batchnav import compare_runs, vis_folder_name

GENERATOR = "batchnav report"
MARKER_FILE = ".batchnav-report"  # in the figures folder: the files the last report wrote there

# Okabe & Ito's colour-blind-safe palette; every categorical series also gets a hatch or a marker and line
# style of its own, so it stays distinguishable in greyscale.
PALETTE = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442", "#000000"]
HATCHES = ["", "//", "..", "xx", "\\\\", "oo", "--", "++"]
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*"]
LINESTYLES = ["-", "--", "-.", ":"]
CAUSE_COLOURS = {"success": "#009E73", "bad_stop": "#D55E00", "false_detection_stop": "#56B4E9",
                 "never_saw_target": "#0072B2", "saw_target_not_reached": "#E69F00", "timeout": "#CC79A7",
                 "error": "#000000"}  # in the order of the stacked bars (a run with a detector model may stop on a false one)
HEATMAP = "cividis"  # lightness rises monotonically: readable in greyscale and with colour-vision deficiencies

STAGES = ("reset_s", "act_s", "move_s", "sense_s", "map_s", "plan_s", "score_s", "io_s")


class ReportError(ValueError):
    """Bad input for a report (not a batchnav run, an output file batchnav did not write, ...)."""


def _import_plotting():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import pandas  # noqa: F401  (grouping and binning of episodes)
    except ImportError as e:
        raise ImportError(f"batchnav report needs {e.name} (Debian: apt install python3-matplotlib python3-pandas)") from e
    matplotlib.rcParams.update({
        "svg.fonttype": "none",            # text stays text in the inline SVG
        "svg.hashsalt": "batchnav",        # deterministic element ids
        "pdf.fonttype": 42,
        "font.size": 9,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "hatch.linewidth": 0.6,
    })
    return plt


def _pct(v):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{100 * v:.1f}"


def _pct_ci(v, ci):
    if v is None:
        return "no episodes"
    if not ci or ci[0] is None:
        return _pct(v)
    return f"{_pct(v)} [{_pct(ci[0])}, {_pct(ci[1])}]"


def _esc(s):
    return html.escape(str(s), quote=True)


class _Run:
    """One run: its summary.json (fields it lacks filled from the C++ summary of its episodes.jsonl), its rows
    as a DataFrame and its part of the comparison."""

    def __init__(self, entry, summary, frame):
        self.name = entry["name"]
        self.path = entry["path"]
        merged = dict(entry["all_rows"])
        merged.update(summary)
        self.summary = merged
        self.rows = frame
        self.no_metric_reason = entry.get("no_metric_reason", "")
        self.study = entry.get("study", "")  # the study folder this run is a cell of
        self.ok = frame[frame["error"].isna()] if len(frame) else frame

    @property
    def has_metrics(self):
        return self.summary.get("success_rate") is not None and self.summary.get("episodes", 0) > 0

    @property
    def privileged(self):
        """The run used privileged information: the ground-truth navmesh follower (summary.json)."""
        return bool(self.summary.get("privileged_controller"))

    @property
    def tick(self):
        """The run's name on figure axes and legends; " (GT)" marks privileged information."""
        return f"{self.name} (GT)" if self.privileged else self.name

    @property
    def label(self):
        method = self.summary.get("method") or ""
        gt = " (GT follower)" if self.summary.get("privileged_controller") else ""
        return f"{self.name}{gt}" if not method or method == self.name else f"{self.name} [{method}{gt}]"


def _load(paths, baseline, seed, resamples, confidence, permutations):
    if not paths:
        raise ReportError("give at least one run folder")
    try:
        comparison = json.loads(compare_runs([os.fspath(p) for p in paths], os.fspath(baseline or ""), int(seed), int(resamples),
                                             float(confidence), int(permutations)))
    except ValueError as e:
        raise ReportError(str(e)) from None
    try:
        import pandas
    except ImportError as e:
        raise ImportError("batchnav report needs pandas (Debian: apt install python3-pandas)") from e
    runs = []
    for entry in comparison["runs"]:
        with open(os.path.join(entry["path"], "summary.json")) as f:
            summary = json.load(f)
        rows = load_results(entry["path"])
        frame = pandas.DataFrame(rows) if rows else pandas.DataFrame(columns=["error"])
        runs.append(_Run(entry, summary, frame))
    return runs, comparison


# ---------------------------------------------------------------- figures

class _Figures:
    """Saves each figure as PDF + SVG into the figures folder and keeps its inline SVG for the page."""

    def __init__(self, plt, folder):
        self.plt = plt
        self.folder = folder
        self.written = []
        self.items = []  # (id, title, caption, inline svg)

    def add(self, name, title, caption, fig):
        buf = io.StringIO()
        fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Creator": GENERATOR, "Date": None})
        svg_file = buf.getvalue()
        with open(os.path.join(self.folder, f"{name}.svg"), "w", encoding="utf-8") as f:
            f.write(svg_file)
        fig.savefig(os.path.join(self.folder, f"{name}.pdf"), format="pdf", bbox_inches="tight",
                    metadata={"Creator": GENERATOR, "CreationDate": None})
        self.written += [f"{name}.svg", f"{name}.pdf"]
        self.plt.close(fig)
        svg = svg_file[svg_file.index("<svg"):]
        start, end = svg.find("<metadata>"), svg.find("</metadata>")
        if 0 <= start < end:  # the file keeps it; the page does not need it
            svg = svg[:start] + svg[end + len("</metadata>"):]
        self.items.append((name, title, caption, svg))


def _bar_labels(ax, runs):
    ax.set_xticks(range(len(runs)))
    ax.set_xticklabels([r.tick for r in runs], rotation=20 if len(runs) > 3 else 0, ha="right" if len(runs) > 3 else "center")


def _fig_success(plt, runs):
    fig, ax = plt.subplots(figsize=(max(4.5, 1.3 * len(runs) + 2), 3.2))
    width = 0.38
    for k, (key, label) in enumerate((("success_rate", "SR"), ("spl", "SPL"))):
        values = [100 * r.summary[key] for r in runs]
        lo = [100 * (r.summary[key] - r.summary[key + "_ci"][0]) for r in runs]
        hi = [100 * (r.summary[key + "_ci"][1] - r.summary[key]) for r in runs]
        x = [i + (k - 0.5) * width for i in range(len(runs))]
        ax.bar(x, values, width, yerr=[lo, hi], capsize=3, label=label, color=PALETTE[k], hatch=HATCHES[k * 2],
               edgecolor="black", linewidth=0.5, error_kw={"elinewidth": 0.8})
        for xi, v in zip(x, values):  # the value, so that a bar of 0 is visible too
            ax.text(xi, 1.5, f"{v:.1f}", ha="center", va="bottom", fontsize=7, rotation=90, color="black",
                    bbox={"facecolor": "white", "edgecolor": "none", "pad": 1, "alpha": 0.85})  # legible on hatches
    _bar_labels(ax, runs)
    ax.set_ylim(0, 105)
    ax.set_ylabel("SR and SPL over episodes (%)")
    ax.set_xlabel("run")
    ax.legend(frameon=False, ncol=2, loc="upper center", bbox_to_anchor=(0.5, 1.15))
    return fig


def _cause_order(runs):
    order = [c for c in CAUSE_COLOURS if c != "false_detection_stop" or
             any(c in r.summary.get("failure_causes", {}) for r in runs)]
    for r in runs:
        for cause in r.summary.get("failure_causes", {}):
            if cause not in order:
                order.append(cause)
    return order


def _fig_causes(plt, runs):
    order = _cause_order(runs)
    fig, ax = plt.subplots(figsize=(max(5.5, 1.2 * len(runs) + 3.5), 3.4))
    bottom = [0.0] * len(runs)
    for k, cause in enumerate(order):
        counts = [r.summary.get("failure_causes", {}).get(cause, 0) for r in runs]
        totals = [max(1, sum(r.summary.get("failure_causes", {}).values())) for r in runs]
        share = [100 * c / t for c, t in zip(counts, totals)]
        if not any(share):
            continue
        ax.bar(range(len(runs)), share, 0.6, bottom=bottom, label=cause,
               color=CAUSE_COLOURS.get(cause, PALETTE[k % len(PALETTE)]), hatch=HATCHES[k % len(HATCHES)],
               edgecolor="white" if cause == "error" else "black", linewidth=0.5)
        bottom = [b + s for b, s in zip(bottom, share)]
    _bar_labels(ax, runs)
    ax.set_ylim(0, 100)
    ax.set_ylabel("episodes (%)")
    ax.set_xlabel("run")
    ax.legend(frameon=False, loc="center left", bbox_to_anchor=(1.01, 0.5), title="outcome")
    return fig


def _fig_categories(plt, runs):
    categories = sorted({c for r in runs for c, m in r.summary.get("per_category", {}).items()
                         if m.get("success_rate") is not None})
    if not categories:
        return None
    grid = [[(r.summary["per_category"].get(c) or {}).get("success_rate") for c in categories] for r in runs]
    import numpy as np
    data = np.array([[np.nan if v is None else 100 * v for v in row] for row in grid], dtype=float)
    fig, ax = plt.subplots(figsize=(max(4.5, 0.75 * len(categories) + 2.5), max(2.2, 0.5 * len(runs) + 1.4)))
    cmap = plt.get_cmap(HEATMAP).copy()
    cmap.set_bad("#dddddd")
    image = ax.imshow(np.ma.masked_invalid(data), cmap=cmap, vmin=0, vmax=100, aspect="auto")
    for i in range(len(runs)):
        for j in range(len(categories)):
            v = data[i, j]
            text = "-" if np.isnan(v) else f"{v:.0f}"
            ax.text(j, i, text, ha="center", va="center", fontsize=8,
                    color="black" if np.isnan(v) or v > 55 else "white")
    ax.set_xticks(range(len(categories)))
    ax.set_xticklabels(categories, rotation=30, ha="right")
    ax.set_yticks(range(len(runs)))
    ax.set_yticklabels([r.tick for r in runs])
    ax.set_xlabel("object category")
    ax.set_ylabel("run")
    ax.spines[:].set_visible(False)
    bar = fig.colorbar(image, ax=ax, fraction=0.04, pad=0.02)
    bar.set_label("SR (%)")
    return fig


def _style(k):
    return {"color": PALETTE[k % len(PALETTE)], "marker": MARKERS[k % len(MARKERS)],
            "linestyle": LINESTYLES[k % len(LINESTYLES)]}


def _fig_spl_distance(plt, runs):
    import numpy as np
    distances = np.concatenate([r.ok["geodesic_m"].to_numpy(dtype=float) for r in runs])
    distances = distances[np.isfinite(distances) & (distances >= 0)]
    if distances.size == 0:
        return None
    # At most 6 bins of a width in whole half metres, from the shortest distance to the longest.
    lo, hi = math.floor(2 * distances.min()) / 2, math.ceil(2 * distances.max()) / 2
    width = max(0.5, math.ceil((hi - lo) / 6 * 2) / 2)
    bins = max(1, int(math.ceil((hi - lo) / width - 1e-9)))
    edges = lo + width * np.arange(bins + 1)
    centres = (edges[:-1] + edges[1:]) / 2
    fig, ax = plt.subplots(figsize=(5.5, 3.3))
    for k, r in enumerate(runs):
        d = r.ok["geodesic_m"].to_numpy(dtype=float)
        spl = r.ok["spl"].to_numpy(dtype=float)
        keep = np.isfinite(d) & (d >= 0)
        which = np.clip(np.digitize(d[keep], edges) - 1, 0, bins - 1)  # the longest distance joins the last bin
        means = [100 * spl[keep][which == b].mean() if np.any(which == b) else np.nan for b in range(bins)]
        ax.plot(centres, means, label=r.tick, markersize=5, linewidth=1.2, **_style(k))
    ax.set_xticks(edges)
    ax.set_xticklabels([f"{e:.1f}" for e in edges])
    ax.set_ylim(-2, 102)
    ax.set_xlabel("geodesic distance from the start to the nearest goal (m), bins")
    ax.set_ylabel("mean SPL in the bin (%)")
    ax.legend(frameon=False, fontsize=8)
    return fig


def _fig_distributions(plt, runs):
    fig, axes = plt.subplots(1, 2, figsize=(max(6.5, 1.6 * len(runs) + 3), 3.2))
    for ax, column, label in ((axes[0], "steps", "agent steps per episode (actions)"),
                              (axes[1], "wall_s", "wall time per episode (s)")):
        data = [r.ok[column].to_numpy(dtype=float) for r in runs]
        parts = ax.boxplot(data, widths=0.55, patch_artist=True, showfliers=True,
                           flierprops={"markersize": 3, "marker": "o", "markerfacecolor": "none"},
                           medianprops={"color": "black"})
        for k, box in enumerate(parts["boxes"]):
            box.set_facecolor(PALETTE[k % len(PALETTE)])
            box.set_hatch(HATCHES[k % len(HATCHES)])
            box.set_alpha(0.85)
        ax.set_xticks(range(1, len(runs) + 1))
        ax.set_xticklabels([r.tick for r in runs], rotation=20 if len(runs) > 2 else 0,
                           ha="right" if len(runs) > 2 else "center")
        ax.set_ylabel(label)
        ax.set_xlabel("run")
    fig.tight_layout()
    return fig


def _fig_cost(plt, runs):
    fig, axes = plt.subplots(1, 2, figsize=(max(6.5, 1.6 * len(runs) + 3), 3.0))
    for ax, key, label in ((axes[0], "cost_usd", "LLM cost per episode (USD)"),
                           (axes[1], "api_calls", "LLM calls per episode (calls)")):
        values = [r.summary.get(key, 0) / max(1, len(r.rows)) for r in runs]
        ax.bar(range(len(runs)), values, 0.6, color=[PALETTE[k % len(PALETTE)] for k in range(len(runs))],
               hatch="//", edgecolor="black", linewidth=0.5)
        for k, v in enumerate(values):
            ax.text(k, v, f"{v:.4g}", ha="center", va="bottom", fontsize=8)
        _bar_labels(ax, runs)
        ax.set_ylabel(label)
        ax.set_xlabel("run")
    fig.tight_layout()
    return fig


def _fig_stages(plt, runs):
    fig, axes = plt.subplots(1, 2, figsize=(8.5, max(2.4, 0.45 * len(runs) + 1.6)),
                             gridspec_kw={"width_ratios": [3, 2]})
    ax = axes[0]
    left = [0.0] * len(runs)
    for k, stage in enumerate(STAGES):
        values = [float(r.summary["profile"].get(stage, 0)) for r in runs]
        ax.barh(range(len(runs)), values, 0.6, left=left, label=stage[:-2], color=PALETTE[k % len(PALETTE)],
                hatch=HATCHES[k % len(HATCHES)], edgecolor="black", linewidth=0.4)
        left = [a + b for a, b in zip(left, values)]
    ax.set_yticks(range(len(runs)))
    ax.set_yticklabels([r.tick for r in runs])
    ax.invert_yaxis()
    ax.set_xlabel("time per stage, summed over the run (s)")
    ax.legend(frameon=False, fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.25))
    ax = axes[1]
    waits = [float(r.summary["profile"].get("llm_wait_s", 0)) for r in runs]
    computes = [float(r.summary["profile"].get("compute_s", 0)) for r in runs]
    ax.barh(range(len(runs)), computes, 0.6, label="compute", color=PALETTE[0], edgecolor="black", linewidth=0.4)
    ax.barh(range(len(runs)), waits, 0.6, left=computes, label="LLM wait (all slots frozen)", color=PALETTE[1],
            hatch="//", edgecolor="black", linewidth=0.4)
    ax.set_yticks(range(len(runs)))
    ax.set_yticklabels([])
    ax.invert_yaxis()
    ax.set_xlabel("wall time (s)")
    ax.legend(frameon=False, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.25))
    fig.tight_layout()
    return fig


def _kernel_seconds(profile):
    """{"stage/kernel": seconds} from a policy profile ({"map": {"kernel": {"s": ..}}} nested any depth)."""
    out = {}

    def walk(prefix, node):
        if isinstance(node, dict) and isinstance(node.get("s"), (int, float)):
            out[prefix] = float(node["s"])
        elif isinstance(node, dict):
            for k, v in node.items():
                walk(f"{prefix}/{k}" if prefix else k, v)
    walk("", profile or {})
    return out


def _fig_kernels(plt, runs):
    per_run = [_kernel_seconds(r.summary["profile"].get("policy")) for r in runs]
    runs = [r for r, seconds in zip(runs, per_run) if seconds]  # policies without kernels (oracle, random)
    per_run = [seconds for seconds in per_run if seconds]
    totals = {}
    for seconds in per_run:
        for k, v in seconds.items():
            totals[k] = totals.get(k, 0) + v
    kernels = [k for k, _ in sorted(totals.items(), key=lambda kv: -kv[1])[:14]]
    if not kernels:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 0.28 * len(kernels) * max(1, len(runs)) ** 0.5 + 1.4))
    height = 0.8 / len(runs)
    for k, (r, seconds) in enumerate(zip(runs, per_run)):
        y = [i + (k - (len(runs) - 1) / 2) * height for i in range(len(kernels))]
        ax.barh(y, [seconds.get(name, 0) for name in kernels], height, label=r.tick, color=PALETTE[k % len(PALETTE)],
                hatch=HATCHES[k % len(HATCHES)], edgecolor="black", linewidth=0.4)
    ax.set_yticks(range(len(kernels)))
    ax.set_yticklabels(kernels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("time in the kernel, summed over the run (s)")
    ax.legend(frameon=False, fontsize=8, loc="lower right")
    return fig


def _fig_forest(plt, runs, comparison):
    base = comparison["baseline"]
    diffs = comparison["all"]["differences"]
    if not diffs or comparison["shared_episodes"] == 0:
        return None
    from matplotlib.transforms import blended_transform_factory as blended
    metrics = (("success_rate", "SR"), ("spl", "SPL"), ("aspl", "ASPL"))
    fig, axes = plt.subplots(1, 3, figsize=(9.5, 0.45 * len(diffs) + 1.6), sharey=True)
    for ax, (key, label) in zip(axes, metrics):
        for i, d in enumerate(diffs):
            m = d[key]
            if m["diff"] is None:
                continue
            ax.errorbar([100 * m["diff"]], [i], xerr=[[100 * (m["diff"] - m["lo"])], [100 * (m["hi"] - m["diff"])]],
                        fmt=MARKERS[i % len(MARKERS)], color=PALETTE[(i + 1) % len(PALETTE)], capsize=3, markersize=5)
            ax.text(1.01, i, f"p={m['p_value']:.2g}", transform=blended(ax.transAxes, ax.transData), va="center",
                    fontsize=7)  # at the right edge, clear of the whiskers
        ax.axvline(0, color="black", linewidth=0.8, linestyle="--")
        ax.set_xlabel(f"{label}: run - {base} (percentage points)")
        ax.margins(x=0.25)
    axes[0].set_yticks(range(len(diffs)))
    ticks = {r.name: r.tick for r in runs}
    axes[0].set_yticklabels([ticks.get(d["run"], d["run"]) for d in diffs])
    axes[0].set_ylim(len(diffs) - 0.5, -0.5)
    axes[0].set_ylabel("run")
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------- page

_CSS = """
body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;margin:1.5em auto;max-width:1100px;color:#111;padding:0 1em}
h1{font-size:1.5em} h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
div.table{overflow-x:auto;max-width:100%} table{border-collapse:collapse;margin:.6em 0;font-size:.88em} th,td{border:1px solid #bbb;padding:.25em .55em}
th{background:#f0f0f0;text-align:left} td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
figure{margin:1em 0;padding:.5em;border:1px solid #ddd} figure svg{max-width:100%;height:auto}
figcaption{font-size:.85em;color:#333;margin-top:.3em} .note{background:#fff4d6;border:1px solid #e0c060;padding:.5em .8em}
.thumbs{display:flex;flex-wrap:wrap;gap:.6em} .thumb{width:190px;font-size:.75em} .thumb img{width:190px;border:1px solid #aaa}
.p{color:#444;font-size:.9em} .success{color:#006d4f} .failure{color:#a33a00} code{font-size:.9em}
"""


def _cell(run, key, text, value):
    raw = "" if value is None else repr(float(value))
    return f'<td class="num" data-run="{_esc(run.name)}" data-key="{key}" data-value="{raw}">{_esc(text)}</td>'


def _table(headers, rows, table_id):
    head = "".join(f"<th>{_esc(h)}</th>" for h in headers)
    # In a box of its own that scrolls sideways: a wide table (the paired differences) stays inside the page.
    return (f'<div class="table"><table id="{table_id}"><thead><tr>{head}</tr></thead><tbody>' + "".join(rows) +
            "</tbody></table></div>")


def _run_tables(runs):
    parts = []
    rows = []
    for r in runs:
        s = r.summary
        cells = [f"<td>{_esc(r.label)}</td>", _cell(r, "episodes", s.get("episodes", 0), s.get("episodes", 0)),
                 _cell(r, "errors", s.get("errors", 0), s.get("errors", 0))]
        for key in ("success_rate", "spl", "soft_spl", "aspl"):
            cells.append(_cell(r, key, _pct_ci(s.get(key), s.get(key + "_ci")), s.get(key)))
        rows.append("<tr>" + "".join(cells) + "</tr>")
    parts.append("<h2>Success (paper Table 1)</h2><p>Means over the episodes without error; in brackets the 95 % "
                 "percentile bootstrap interval over episodes (summary.json).</p>")
    parts.append(_table(["Run", "Episodes", "Errors", "SR (%)", "SPL (%)", "SoftSPL (%)", "ASPL (%)"], rows, "table1"))

    rows = []
    for r in runs:
        s = r.summary
        n = max(1, len(r.rows))
        wall = float(s.get("wall_s", 0))
        values = [("api_calls", s.get("api_calls", 0), f"{s.get('api_calls', 0)}"),
                  ("prompt_tokens", s.get("prompt_tokens", 0), f"{s.get('prompt_tokens', 0)}"),
                  ("completion_tokens", s.get("completion_tokens", 0), f"{s.get('completion_tokens', 0)}"),
                  ("cost_usd", s.get("cost_usd", 0), f"{s.get('cost_usd', 0):.2f}"),
                  ("usd_per_episode", s.get("cost_usd", 0) / n, f"{s.get('cost_usd', 0) / n:.4f}"),
                  ("runtime_h", wall / 3600, f"{wall / 3600:.3f}"),
                  ("s_per_episode", wall / n, f"{wall / n:.2f}"),
                  ("llm_fallbacks", s.get("llm_fallbacks", 0), f"{s.get('llm_fallbacks', 0)}"),
                  ("llm_retries", s.get("llm_retries", 0), f"{s.get('llm_retries', 0)}")]
        rows.append(f"<tr><td>{_esc(r.label)}</td>" + "".join(_cell(r, k, t, v) for k, v, t in values) + "</tr>")
    parts.append("<h2>Cost and runtime (paper Table 2)</h2><p>Per episode: over every row, errors included, as in "
                 "the printed table.</p>")
    parts.append(_table(["Run", "API calls", "Prompt tokens", "Completion tokens", "Cost (USD)", "USD / episode",
                         "Runtime (h)", "s / episode", "LLM fallbacks", "LLM retries"], rows, "table2"))

    rows = []
    for r in runs:
        s = r.summary
        rows.append(f"<tr><td>{_esc(r.label)}</td>" + _cell(r, "plans", s.get("plans", 0), s.get("plans", 0)) +
                    _cell(r, "empty_avm_plans", s.get("empty_avm_plans", 0), s.get("empty_avm_plans", 0)) +
                    _cell(r, "empty_avm_rate", _pct(s.get("empty_avm_rate", 0)), s.get("empty_avm_rate", 0)) + "</tr>")
    parts.append("<h2>Empty action value maps (paper Table 5)</h2>")
    parts.append(_table(["Run", "Plans", "Empty AVMs", "Empty AVM (%)"], rows, "table5"))

    order = _cause_order(runs)
    rows = [f"<tr><td>{_esc(r.label)}</td>" +
            "".join(_cell(r, "cause:" + c, r.summary.get("failure_causes", {}).get(c, 0),
                          r.summary.get("failure_causes", {}).get(c, 0)) for c in order) + "</tr>" for r in runs]
    parts.append("<h2>Failure causes (episodes)</h2>")
    parts.append(_table(["Run"] + order, rows, "causes"))

    categories = sorted({c for r in runs for c in r.summary.get("per_category", {})})
    if categories:
        rows = []
        for c in categories:
            cells = [f"<td>{_esc(c or '(none)')}</td>"]
            for r in runs:
                m = r.summary.get("per_category", {}).get(c)
                if not m:
                    cells.append('<td class="num">-</td>')
                    continue
                text = (f"{_pct(m['success_rate'])} / {_pct(m['spl'])} (n={m['episodes']})"
                        if m.get("success_rate") is not None else f"no episodes ({m.get('errors', 0)} errors)")
                cells.append(_cell(r, "category_sr:" + c, text, m.get("success_rate")))
            rows.append("<tr>" + "".join(cells) + "</tr>")
        parts.append("<h2>Per object category</h2><p>SR / SPL (%) and the episodes with metrics, per run.</p>")
        parts.append(_table(["Category"] + [r.name for r in runs], rows, "categories"))
    return "\n".join(parts)


def _comparison_tables(comparison):
    runs = comparison["runs"]
    base = comparison["baseline"]
    out = [f"<h2>Paired comparison vs the baseline {_esc(base)}</h2>",
           f"<p>On the <b>{comparison['shared_episodes']}</b> episodes all runs share (matched by scene_id and "
           "episode_id, error rows left out); not shared: " +
           ", ".join(f"{_esc(r['name'])} {r['not_shared']}" for r in runs) +
           ". Differences are run - baseline in percentage points with 95 % paired bootstrap intervals; p: exact "
           "McNemar for SR, sign-flip permutation for SPL/SoftSPL/ASPL (two-sided, not adjusted for multiple "
           "comparisons). The same numbers as <code>batchnav compare --format json</code>.</p>"]
    if comparison["shared_episodes"] == 0:
        out.append('<p class="note">The runs share no episode without an error row: nothing to compare.</p>')
        return "\n".join(out)

    def interval(m, key="mean"):
        v = m.get(key)
        return "-" if v is None else f"{100 * v:.1f} [{100 * m['lo']:.1f}, {100 * m['hi']:.1f}]"

    rows = []
    for group in [comparison["all"]] + comparison["per_category"]:
        label = group["category"] or "all"
        for d in group["differences"]:
            cells = [f"<td>{_esc(label)}</td><td class=\"num\">{group['episodes']}</td><td>{_esc(d['run'])}</td>"]
            for key in ("success_rate", "spl", "soft_spl", "aspl"):
                m = d[key]
                p = "-" if m["p_value"] is None else format(m["p_value"], ".3g")
                cells.append(f'<td class="num" data-key="d_{key}" data-value="{m["diff"]}">{interval(m, "diff")}'
                             f'<br><span class="p" data-key="p_{key}">p = {p}</span></td>')
            rows.append("<tr>" + "".join(cells) + "</tr>")
    out.append(_table(["Category", "Shared episodes", "Run", "dSR (pp), McNemar p", "dSPL (pp), p", "dSoftSPL (pp), p",
                       "dASPL (pp), p"], rows, "differences"))
    rows = []
    for f in comparison["flips"]:
        def causes(side):
            return ", ".join(f"{_esc(c)} {n}" for c, n in side["by_cause"].items()) or "-"
        rows.append(f"<tr><td>{_esc(f['run'])}</td><td class=\"num\">{f['lost']['count']}</td><td>{causes(f['lost'])}"
                    f"</td><td class=\"num\">{f['gained']['count']}</td><td>{causes(f['gained'])}</td></tr>")
    out.append("<h3>Outcome flips</h3><p>Lost: the baseline succeeded and the run failed (by the run's failure "
               "cause); gained: the reverse (by the baseline's cause).</p>")
    out.append(_table(["Run", "Lost", "Lost by cause", "Gained", "Gained by cause"], rows, "flips"))
    return "\n".join(out)


def _read_study(study_dir):
    """The study folder's study.json as a dict, {} when it has none (yet) or it does not parse."""
    try:
        with open(os.path.join(study_dir, "study.json")) as f:
            study = json.load(f)
    except (OSError, ValueError):
        return {}
    return study if isinstance(study, dict) else {}


def _study_name(study_dir):
    return _read_study(study_dir).get("study") or os.path.basename(os.path.normpath(study_dir))


def _study_tables(study_dir):
    """A factorial study's own analysis from its study.json (C++, study_report.h): each cell vs the baseline arm at
    the same factor levels, and the main effects and interactions. "" for a study without factors (its cells vs
    the baseline cell are the paired comparison above) or without study.json."""
    study = _read_study(study_dir)
    if not study.get("factors") or not isinstance(study.get("cells"), list):
        return ""
    keys = ("success_rate", "spl", "soft_spl", "aspl")

    def tested(m):
        if not isinstance(m, dict) or m.get("estimate") is None:
            return '<td class="num">-</td>'
        p = "-" if m.get("p_value") is None else format(m["p_value"], ".3g")
        return (f'<td class="num" data-value="{m["estimate"]}">{100 * m["estimate"]:.1f} [{100 * m["lo"]:.1f}, '
                f'{100 * m["hi"]:.1f}]<br><span class="p">p = {p}</span></td>')

    out = [f"<h2>Study {_esc(_study_name(study_dir))}: its own analysis</h2>",
           "<p>From the study's study.json (the numbers of study.md): each cell against the baseline arm "
           f"<b>{_esc(study.get('baseline', ''))}</b> at the same factor levels, on the episodes both ran, then the "
           "main effect of each factor level and the interaction of each pair of levels (per-episode contrasts over "
           "the cells). Percentage points with 95 % bootstrap intervals; p: exact McNemar for the cells' SR, "
           "sign-flip permutation otherwise; not adjusted for multiple comparisons.</p>"]
    rows = []
    for c in study["cells"]:
        d = c.get("vs_baseline")
        if not isinstance(d, dict):
            continue
        rows.append(f"<tr><td>{_esc(c.get('cell', ''))}</td><td>{_esc(d.get('baseline', ''))}</td>"
                    f'<td class="num">{d.get("episodes", 0)}</td>' + "".join(tested(d.get(k)) for k in keys) + "</tr>")
    out.append(_table(["Cell", "Baseline cell", "Shared episodes", "dSR (pp), p", "dSPL (pp), p", "dSoftSPL (pp), p",
                       "dASPL (pp), p"], rows, "study-cells"))
    rows = []
    for e in study.get("effects", []):
        what = " x ".join(f"{_esc(f)}={_esc(l)} vs {_esc(r)}" for f, l, r in
                          zip(e.get("factors", []), e.get("levels", []), e.get("references", [])))
        rows.append(f"<tr><td>{_esc(e.get('kind', ''))}</td><td>{what}</td><td class=\"num\">{e.get('cells', 0)}</td>"
                    f'<td class="num">{e.get("episodes", 0)}</td>' + "".join(tested(e.get(k)) for k in keys) + "</tr>")
    if rows:
        out.append(_table(["Effect", "Levels vs references", "Cells", "Episodes", "SR (pp), p", "SPL (pp), p",
                           "SoftSPL (pp), p", "ASPL (pp), p"], rows, "study-effects"))
    return "\n".join(out)


def _thumbnails(runs, out_dir, limit):
    try:
        from PIL import Image
    except ImportError:
        Image = None
    parts = []
    for r in runs:
        vis = os.path.join(r.path, "vis")
        if not os.path.isdir(vis) or not len(r.rows):
            continue
        items = []
        # In episode order (scene, then episode id; numeric ids as numbers), not in the order they finished.
        records = sorted(r.rows.to_dict("records"), key=lambda row: (
            row["scene_id"], (0, int(row["episode_id"]), "") if str(row["episode_id"]).isdigit() else (1, 0, row["episode_id"])))
        for row in records:
            folder = os.path.join(vis, vis_folder_name(row["scene_id"], row["episode_id"]))
            picture = os.path.join(folder, "episode.png")
            if not os.path.isfile(picture):
                continue
            if len(items) >= limit:
                break
            if Image is not None:
                with Image.open(picture) as im:
                    im.thumbnail((380, 380))
                    buf = io.BytesIO()
                    im.convert("RGB").save(buf, format="PNG", optimize=True)
                src = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
            else:
                src = ""
            ok = row.get("error") is None and row["success"] > 0.5
            outcome = "success" if ok else (row.get("failure_cause") or "error")
            plans = len([p for p in os.listdir(folder) if p.startswith("plan_") and p.endswith(".png")])
            link = os.path.relpath(picture, out_dir)
            items.append(f'<div class="thumb"><a href="{_esc(link)}"><img alt="episode {_esc(row["episode_id"])}" '
                         f'src="{src}"></a><br>{_esc(row["episode_id"])} · {_esc(row["object_category"])}<br>'
                         f'<span class="{"success" if ok else "failure"}">{_esc(outcome)}</span>, SPL '
                         f'{100 * float(row["spl"]):.0f} %, {int(row["steps"])} steps, {plans} plan pictures</div>')
        if items:
            parts.append(f"<h3>{_esc(r.name)}</h3><div class=\"thumbs\">{''.join(items)}</div>")
    if not parts:
        return ""
    return ("<h2>--save-vis pictures</h2><p>Each thumbnail links to the episode's full top-down picture; the "
            "plan pictures are beside it in the same folder.</p>" + "\n".join(parts))


def _check_writable(out, fig_dir):
    if os.path.exists(out):
        with open(out, "rb") as f:
            head = f.read(4096)
        if f'<meta name="generator" content="{GENERATOR}">'.encode() not in head:
            raise ReportError(f"{out} exists and was not written by batchnav report; choose another --out")
    if os.path.exists(fig_dir) and not os.path.isfile(os.path.join(fig_dir, MARKER_FILE)):
        raise ReportError(f"{fig_dir} exists and was not written by batchnav report; choose another --out")


def report(runs, out=None, *, baseline=None, title=None, seed=0, resamples=2000, confidence=0.95,
           permutations=10000, thumbnails=12):
    """Writes the HTML report of `runs` (run folders; a study folder stands for its cells, a merged sharded run is
    a run) and returns its path.

    out: the HTML file (default: <folder>/report.html for one folder, ./report.html for several); the figures go to
    <out stem>_figures/ as PDF and SVG. baseline: the run the others are compared with (name or path; default
    a study's baseline cell, else the first). seed/resamples/confidence/permutations: the paired comparison's statistics (as `batchnav
    compare`). thumbnails: at most this many --save-vis pictures per run. Raises ValueError naming the folder
    that is not a batchnav run, or an output that batchnav did not write."""
    paths = [os.fspath(p) for p in ([runs] if isinstance(runs, (str, os.PathLike)) else runs)]
    loaded, comparison = _load(paths, baseline, seed, resamples, confidence, permutations)
    plt = _import_plotting()  # after the runs are known to be runs: a bad folder is reported at once
    if out is None:
        out = os.path.join(paths[0], "report.html") if len(paths) == 1 else "report.html"
    out = os.fspath(out)
    out_dir = os.path.dirname(os.path.abspath(out))
    fig_dir = os.path.splitext(out)[0] + "_figures"
    _check_writable(out, fig_dir)
    os.makedirs(fig_dir, exist_ok=True)
    marker = os.path.join(fig_dir, MARKER_FILE)
    if os.path.isfile(marker):  # figures of the previous report that this one may not draw again
        with open(marker) as f:
            for name in f.read().split():
                if os.path.basename(name) == name and os.path.isfile(os.path.join(fig_dir, name)):
                    os.remove(os.path.join(fig_dir, name))
    with open(marker, "w") as f:
        f.write("")  # claimed before the first figure lands

    figures = _Figures(plt, fig_dir)
    with_metrics = [r for r in loaded if r.has_metrics]
    notes = [f"<b>{_esc(r.name)}</b>: no episodes: {_esc(r.no_metric_reason or 'no episode produced a metric')}"
             for r in loaded if not r.has_metrics]
    if with_metrics:
        figures.add("success_spl", "SR and SPL per run",
                    "Success rate and SPL over the episodes without error; whiskers: 95 % bootstrap intervals "
                    "(summary.json).", _fig_success(plt, with_metrics))
    if with_metrics:
        figures.add("failure_causes", "Outcomes per run",
                    "Share of each run's episodes (error rows included) by outcome: success or the failure cause.",
                    _fig_causes(plt, [r for r in loaded if len(r.rows)]))
    if with_metrics:
        fig = _fig_categories(plt, with_metrics)
        if fig is not None:
            figures.add("category_sr", "SR per object category",
                        "Success rate per run and goal category (grey: no episode of that category).", fig)
        fig = _fig_spl_distance(plt, with_metrics)
        if fig is not None:
            figures.add("spl_vs_distance", "SPL against the start's geodesic distance",
                        "Mean SPL of the episodes in each distance bin (equal-width bins over all runs).", fig)
        figures.add("steps_wall_time", "Steps and wall time per episode",
                    "Distributions over the episodes without error: box = quartiles, line = median, whiskers = "
                    "1.5 IQR, circles = outliers. Wall time includes the episode's share of batched stepping.",
                    _fig_distributions(plt, with_metrics))
    if any(r.summary.get("api_calls", 0) > 0 for r in loaded):
        figures.add("llm_cost", "LLM cost and calls per episode (Table 2)",
                    "Totals divided by the run's episodes (error rows included), as in Table 2.",
                    _fig_cost(plt, [r for r in loaded if len(r.rows)]))
    profiled = [r for r in loaded if isinstance(r.summary.get("profile"), dict)]
    if profiled:
        figures.add("profile_stages", "Seconds per stage (--profile)",
                    "Left: time in each stage of the step loop; right: wall time split into compute and the steps "
                    "in which every running episode waited for an LLM reply.", _fig_stages(plt, profiled))
        fig = _fig_kernels(plt, profiled)
        if fig is not None:
            figures.add("profile_kernels", "Seconds per kernel (--profile)",
                        "The policy's kernels (stage/kernel), the 14 largest over all runs.", fig)
    if len(loaded) > 1:
        fig = _fig_forest(plt, loaded, comparison)
        if fig is not None:
            figures.add("paired_differences", f"Paired differences vs {comparison['baseline']}",
                        "Run - baseline on the shared episodes with 95 % paired bootstrap intervals; p: exact "
                        "McNemar (SR), sign-flip permutation (SPL, ASPL).", fig)
    with open(marker, "w") as f:
        f.write("\n".join(figures.written) + "\n")

    studies = list(dict.fromkeys(r.study for r in loaded if r.study))  # the study folders given, in order
    if not title and len(studies) == 1 and all(r.study for r in loaded):
        title = f"batchnav report: study {_study_name(studies[0])}"
    title = title or ("batchnav report: " + ", ".join(r.name for r in loaded))
    body = [f"<h1>{_esc(title)}</h1>"]
    run_rows = [f"<tr><td>{_esc(r.name)}</td><td><code>{_esc(os.path.abspath(r.path))}</code></td>"
                f"<td>{_esc(r.summary.get('method', ''))}</td><td class=\"num\">{len(r.rows)}</td>"
                f"<td><code>{_esc(str(r.summary.get('git_revision', ''))[:12])}</code></td></tr>" for r in loaded]
    body.append(_table(["Run", "Folder", "Method", "Rows", "Revision"], run_rows, "runs"))
    if notes:
        body.append('<div class="note" id="no-episodes">' + "<br>".join(notes) + "</div>")
    privileged = [r for r in loaded if r.privileged]
    if privileged:
        body.append('<div class="note" id="privileged"><b>Privileged information:</b> ' +
                    ", ".join(f"<b>{_esc(r.name)}</b>" for r in privileged) +
                    " used the ground-truth navmesh follower to reach goals (marked GT follower in the tables, (GT) "
                    "in the figures): its numbers rest on ground-truth paths, not the agent's own map; compare it "
                    "with runs that did the same.</div>")
    for study in studies:
        cells = [r.name for r in loaded if r.study == study]
        md = os.path.join(study, "study.md")
        body.append(f'<p class="study">Study <code>{_esc(os.path.abspath(study))}</code>: its {len(cells)} cells '
                    f'({_esc(", ".join(cells))}) are the runs here, compared with the baseline '
                    f'{_esc(comparison["baseline"])}.' +
                    (f' The study\'s own analysis (each cell vs the baseline arm at the same factor levels, main '
                     f'effects and interactions) is in <code>{_esc(os.path.abspath(md))}</code>.'
                     if os.path.isfile(md) else "") + "</p>")
    body.append(_run_tables(loaded))
    if len(loaded) > 1:
        body.append(_comparison_tables(comparison))
    for study in studies:
        body.append(_study_tables(study))
    body.append("<h2>Figures</h2>")
    if not figures.items:
        body.append('<p class="note" id="no-figures">No figures: no run has an episode with metrics.</p>')
    for name, fig_title, caption, svg in figures.items:
        rel = os.path.relpath(fig_dir, out_dir)
        body.append(f'<figure id="fig-{name}"><h3>{_esc(fig_title)}</h3>{svg}<figcaption>{_esc(caption)} Files: '
                    f'<a href="{_esc(rel)}/{name}.pdf">PDF</a>, <a href="{_esc(rel)}/{name}.svg">SVG</a>.'
                    "</figcaption></figure>")
    body.append(_thumbnails(loaded, out_dir, thumbnails))
    page = (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">\n<meta name="generator" '
            f'content="{GENERATOR}">\n<title>{_esc(title)}</title>\n<style>{_CSS}</style></head>\n<body>\n'
            + "\n".join(body) + "\n</body></html>\n")
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(page)
    os.replace(tmp, out)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog="batchnav report", description=(
        "Writes a self-contained HTML report (tables with 95 % intervals, figures, paired comparison) of batchnav "
        "run folders, each figure also as PDF and SVG in <out stem>_figures/."))
    parser.add_argument("runs", nargs="+", help="run folders (episodes.jsonl + summary.json), or study folders (each "
                        "stands for its cells; its baseline cell is the default baseline)")
    parser.add_argument("--out", help="the HTML file (default: RUN/report.html for one run, ./report.html for several)")
    parser.add_argument("--baseline", help="the run the others are compared with (default: a study's baseline cell, "
                        "else the first)")
    parser.add_argument("--title", help="the page title")
    parser.add_argument("--seed", type=int, default=0, help="seed of the paired comparison's resamples")
    parser.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples of the paired comparison")
    parser.add_argument("--permutations", type=int, default=10000, help="sign vectors of the permutation test")
    parser.add_argument("--thumbnails", type=int, default=12, help="--save-vis thumbnails per run (default 12)")
    args = parser.parse_args(argv)
    try:
        path = report(args.runs, args.out, baseline=args.baseline, title=args.title, seed=args.seed,
                      resamples=args.resamples, permutations=args.permutations, thumbnails=args.thumbnails)
    except (ValueError, OSError, ImportError) as e:
        print(f"batchnav report: error: {e}", file=sys.stderr)
        return 2
    print(f"report: {path}")
    return 0


class _CallableModule(types.ModuleType):
    """`batchnav.report(...)` is report(): the package attribute `report` is this module (`python3 -m
    batchnav.report` needs a module of that name), so the module itself is callable."""

    def __call__(self, *args, **kwargs):
        return report(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule


if __name__ == "__main__":
    sys.exit(main())
