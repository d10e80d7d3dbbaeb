"""batchnav: a batched ObjectNav simulator and evaluator, driven from Python.

    import batchnav
    env = batchnav.BatchEnv("configs/oracle.yaml", num_envs=8, overrides={"camera.width": 320})
    obs = env.reset()                      # dict of zero-copy numpy views
    obs, reward, terminated, truncated, info = env.step(actions)   # int actions, shape (8,)

    summary = batchnav.evaluate("configs/oracle.yaml", episodes=100)   # `batchnav eval`, in-process
    rows = batchnav.load_results("results/oracle")                      # episodes.jsonl as dicts
    batchnav.evaluate("configs/fpe.yaml", out="results/fpe", shard=(0, 4))   # one of 4 shards ...
    summary = batchnav.merge("results/fpe")                             # ... and, once all 4 ran, `batchnav merge`
    batchnav.report(["results/fpe", "results/shf"], out="report.html")  # HTML report (batchnav.report module)

The C++ core (`batchnav._batchnav`) does all the work; this package only shapes its outputs.
"""
import json
import os

import numpy as np

from ._batchnav import (BatchEnvCore, compare_runs, evaluate_config, gen_houses, merge_shards, parse_episode_row,
                        run_study)

__all__ = ["BatchEnv", "evaluate", "merge", "study", "Study", "load_results", "compare", "report", "gen_houses",
           "ACTIONS", "STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT"]

# Habitat ObjectNav v1 action ids.
STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2, 3
ACTIONS = ("STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT")


def _value_text(value):
    """A Python value as the text of a `--set key=value` argument."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _override_list(overrides, kwargs=None):
    """Overrides as `--set` arguments: a dict {"camera.width": 320}, a list of "key=value" strings, and keyword
    arguments where "__" stands for "." (camera__width=320)."""
    out = []
    if overrides is None:
        pass
    elif isinstance(overrides, dict):
        out += [f"{k}={_value_text(v)}" for k, v in overrides.items()]
    elif isinstance(overrides, str):
        out.append(overrides)
    else:
        out += [str(o) for o in overrides]
    for k, v in (kwargs or {}).items():
        out.append(f"{k.replace('__', '.')}={_value_text(v)}")
    return out


class BatchEnv(BatchEnvCore):
    """N ObjectNav episodes stepping in lockstep at C++ speed, in the shape of a gymnasium vector env.

    BatchEnv(config, num_envs=None, overrides=None, *, max_episodes=None, threads=None, rgb=False, cycle=True,
             expert=False)

    config: an experiment config (configs/*.yaml; "" for the defaults); overrides: {"key": value} or
    ["key=value"], as `batchnav eval --set`. num_envs defaults to eval.batch, threads to eval.threads.
    Config errors raise ValueError with the message `batchnav eval` prints.

    Episodes come from the config's dataset in file order (the first max_episodes). A slot whose episode ends is
    refilled with the next one during the same step ("same-step" autoreset): the observation returned for it is
    the new episode's first. With cycle=True the stream restarts at the first episode after the last; with
    cycle=False the slots go idle one by one (`active` turns false, actions for them are ignored) until
    `exhausted`: an evaluation pass that runs every episode once.

    Observations (reset() and step()) are read-only numpy views of the batch's persistent buffers, zero-copy:
    depth [N,H,W] float32 metres (0 = no hit), semantic [N,H,W] int32 instance ids (-1 = none), rgb [N,H,W,3]
    uint8 (with rgb=True or a policy that needs it), position [N,3] float32 metres, yaw [N] float32 radians,
    objectgoal [N] int32 (task category id), collided [N] bool. Each view's base is this env, which it keeps
    alive; the data stays at the same address for the env's lifetime and is overwritten by the next step or
    reset, so copy (np.array(view)) what you keep. The GIL is released once per call.

    step() returns (obs, reward, terminated, truncated, info): reward [N] float32 is the finished episode's success
    (1 or 0) on its last step and 0 otherwise; terminated [N] bool marks episodes ended by STOP, truncated [N]
    bool those ended by the step limit. info holds:
      "episode_id", "scene_id", "object_category": lists [N], the episode each slot's observation belongs to
          ("" for an idle slot);
      "final_info": object array [N], for a slot whose episode ended in this step its result dict (the
          episodes.jsonl row: success, spl, soft_spl, aspl, steps, path_length_m, geodesic_m, ..., plus "slot"),
          else None; "_final_info": bool [N] mask of those slots;
      "errors": result dicts (failure_cause "error") of episodes that could not start and were skipped.
    The final observation of a finished episode is not kept (its slot's buffers already hold the next episode).

    expert=True builds the config's own policy (policy.name, e.g. oracle or random): expert_actions() returns its
    actions for the current observations, e.g. as a teacher, or to check a Python loop against `batchnav eval`.
    """

    def __init__(self, config="", num_envs=None, overrides=None, *, max_episodes=None, threads=None, rgb=False,
                 cycle=True, expert=False):
        super().__init__(os.fspath(config), 0 if num_envs is None else int(num_envs), _override_list(overrides),
                         -1 if max_episodes is None else int(max_episodes), -1 if threads is None else int(threads),
                         bool(rgb), bool(cycle), bool(expert))
        self.closed = False
        self.last_info = None  # the info of the last reset() or step()

    def reset(self):
        """Starts the slots on the first episodes in file order; returns the observation views."""
        self._check_open()
        self._reset()
        self.last_info = self._info(None)
        return self.observations()

    def step(self, actions):
        """actions: ints [num_envs] (0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT).
        Returns (obs, reward, terminated, truncated, info)."""
        self._check_open()
        if not self.started:
            raise RuntimeError("BatchEnv.step() called before reset()")
        self._step(actions)
        reward, terminated, truncated = self._outcome()
        info = self._info(terminated | truncated)
        self.last_info = info
        return self.observations(), reward, terminated, truncated, info

    def close(self):
        """Marks the env closed. Its memory goes when the last reference (env or view) does."""
        self.closed = True

    def _check_open(self):
        if self.closed:
            raise RuntimeError("BatchEnv is closed")

    def _info(self, done_mask):
        n = self.num_envs
        final = np.full(n, None, dtype=object)
        mask = np.zeros(n, dtype=bool)
        for slot, row in self._finished():
            result = json.loads(row)
            result["slot"] = slot
            final[slot] = result
            mask[slot] = True
        return {
            "episode_id": self.slot_episode_ids(),
            "scene_id": self.slot_scene_ids(),
            "object_category": self.slot_object_categories(),
            "final_info": final,
            "_final_info": mask,
            "errors": [json.loads(row) for row in self._errors()],
        }

    def __repr__(self):
        return (f"BatchEnv(num_envs={self.num_envs}, {self.width}x{self.height}, episodes={self.num_episodes}, "
                f"rgb={self.rgb_enabled}, expert={self.has_expert})")


def _shard_text(shard):
    """shard=(i, n) or "i/n" as the text of --shard."""
    if shard is None:
        return ""
    if isinstance(shard, str):
        return shard
    try:
        index, count = shard
    except (TypeError, ValueError):
        raise ValueError(f"shard={shard!r}: expected (i, n), e.g. (0, 4) for the first of 4 shards") from None
    return f"{int(index)}/{int(count)}"


def evaluate(config, overrides=None, *, episodes=None, threads=None, batch=None, out=None, resume=False,
             overwrite=False, profile=False, progress=False, save_vis=0, shard=None, allow_errors=False,
             **kw_overrides):
    """`batchnav eval --config CONFIG` in this process: runs the config's built-in policy in C++ and writes the
    same files as the CLI (<out>/episodes.jsonl and summary.json; out defaults to results/<config name>).

    overrides: {"key": value} or ["key=value"]; further keyword arguments are overrides too, with "__" for "."
    (sim__max_steps=200). episodes/threads/batch/out/resume/profile/save_vis are the CLI's flags (save_vis=N:
    the --save-vis PNGs of the first N episodes under <out>/vis); overwrite=True is --overwrite (a non-empty out is
    refused otherwise, unless resume=True); progress=True prints the live progress line. shard=(i, n) runs only
    shard i (0-based) of n disjoint parts of the selected episodes, in <out>/shards/i-of-n/ (`--shard i/n`; merge
    the n shards with merge(out)). Returns the summary dict (summary.json) plus "results_dir". Config errors raise
    ValueError with the CLI's message. When no episode produced a metric (none selected, or every one an error
    row) the files are still written and RuntimeError names the cause, as `batchnav eval` exits non-zero;
    allow_errors=True returns the summary instead (its metrics are None)."""
    result = evaluate_config(os.fspath(config), _override_list(overrides, kw_overrides),
                             None if episodes is None else int(episodes), None if threads is None else int(threads),
                             None if batch is None else int(batch), "" if out is None else os.fspath(out),
                             bool(resume), bool(profile), bool(progress), int(save_vis), bool(overwrite),
                             _shard_text(shard))
    with open(result["summary_path"]) as f:
        summary = json.load(f)
    summary["results_dir"] = os.path.dirname(result["summary_path"])
    if progress:
        print(result["table"], end="")
    if result["no_metric_reason"] and not allow_errors:
        raise RuntimeError(f"{result['no_metric_reason']} (results in {summary['results_dir']})")
    return summary


def merge(run_dir, *shard_dirs, out=None, allow_partial=False):
    """`batchnav merge`: the shards of a run (evaluate(..., shard=(i, n)) or `eval --shard i/n`) into the
    episodes.jsonl and summary.json one unsharded run writes. merge(run_dir) merges run_dir/shards/*-of-n into
    run_dir; merge(shard_dir, shard_dir, ..., out=DIR) merges shard folders given one by one into DIR.

    Returns the merged summary dict (summary.json, with "merged" holding each shard's timings) plus "results_dir".
    When shards or episodes are missing or duplicated, raises ValueError naming each problem and writes nothing,
    unless allow_partial=True (then summary["merged"]["complete"] is False). Shards of different runs (config,
    build, episode selection or shard count) raise ValueError."""
    inputs = [os.fspath(run_dir)] + [os.fspath(d) for d in shard_dirs]
    result = merge_shards(inputs, "" if out is None else os.fspath(out), bool(allow_partial))
    if not result["written"]:
        raise ValueError(f"{result['merged_episodes']} of {result['selected_episodes']} selected episodes are done in "
                         f"{result['shards']} shards; nothing merged:\n  " + "\n  ".join(result["problems"]))
    with open(result["summary_path"]) as f:
        summary = json.load(f)
    summary["results_dir"] = os.path.dirname(result["summary_path"])
    return summary


def load_results(path, *, dataframe=False):
    """The episodes of a results directory (or an episodes.jsonl file) as a list of dicts, in file order, one per
    episode with every field of episodes.jsonl. dataframe=True returns a pandas DataFrame instead (needs
    pandas). A malformed line raises ValueError naming the file and line; a torn last line (a run killed while
    writing) is skipped, as `batchnav eval --resume` does."""
    path = os.fspath(path)
    file = os.path.join(path, "episodes.jsonl") if os.path.isdir(path) else path
    if not os.path.exists(file):
        raise FileNotFoundError(f"{file}: no such file (expected a results directory of `batchnav eval`)")
    with open(file) as f:
        lines = f.read().split("\n")
    rows = []
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            rows.append(json.loads(parse_episode_row(line)))
        except ValueError as e:
            if i == len(lines) - 1:
                break  # a last line without its newline: torn by a crash while writing
            raise ValueError(f"{file}:{i + 1}: {e}") from None
    if dataframe:
        try:
            import pandas
        except ImportError as e:
            raise ImportError("load_results(dataframe=True) needs pandas (apt install python3-pandas)") from e
        return pandas.DataFrame(rows)
    return rows


def _study_records(data):
    """study.json's cells as flat records: cell, arm, one column per factor, then each metric and its interval
    (success_rate, success_rate_lo, success_rate_hi, ...), the counters, the failure causes (cause_<name>) and
    the paired difference to the baseline cell (diff_<metric>, diff_<metric>_lo/_hi, p_<metric>)."""
    metrics = ["success_rate", "spl", "soft_spl", "aspl"]
    records = []
    for cell in data["cells"]:
        r = {"cell": cell["cell"], "arm": cell["arm"]}
        r.update(cell["levels"])
        r["episodes"] = cell["episodes"]
        r["errors"] = cell["errors"]
        for m in metrics:
            r[m], r[m + "_lo"], r[m + "_hi"] = cell[m]["estimate"], cell[m]["lo"], cell[m]["hi"]
        for key in ("mean_steps", "api_calls", "prompt_tokens", "completion_tokens", "cost_usd", "wall_s",
                    "agent_steps", "plans", "empty_avm_plans", "empty_avm_rate", "false_goal_registrations"):
            r[key] = cell[key]
        for cause, n in cell["failure_causes"].items():
            r["cause_" + cause] = n
        paired = cell["vs_baseline"]
        r["baseline"] = paired["baseline"] if paired else None
        for m in metrics:
            t = paired[m] if paired else None
            r["diff_" + m] = t["estimate"] if t else None
            r["diff_" + m + "_lo"] = t["lo"] if t else None
            r["diff_" + m + "_hi"] = t["hi"] if t else None
            r["p_" + m] = t["p_value"] if t else None
        records.append(r)
    return records


class Study:
    """The result of study(): `records` (one flat dict per cell, see _study_records), `effects` (the factorial
    main effects and interactions, as in study.json), `data` (the whole study.json), `table` (study.md),
    `out_dir`, and `dataframe` (the records as a pandas DataFrame, or None without pandas)."""

    def __init__(self, result):
        with open(result["json_path"]) as f:
            self.data = json.load(f)
        self.out_dir = result["out_dir"]
        self.table = result["table"]
        self.records = _study_records(self.data)
        self.effects = self.data["effects"]
        try:
            import pandas
        except ImportError:
            self.dataframe = None
        else:
            self.dataframe = pandas.DataFrame(self.records)

    def __repr__(self):
        return f"Study({self.data['study']!r}, cells={len(self.records)}, out_dir={self.out_dir!r})"


def study(spec, overrides=None, *, out=None, resume=False, threads=None, batch=None, progress=False, **kw_overrides):
    """`batchnav study --spec SPEC` in this process: runs every cell of the study that is not complete (cells
    share loaded scenes) and writes <out>/study.md, study.csv and study.json (out defaults to
    results/studies/<name>). overrides (as in evaluate(), keyword arguments with "__" for "." too) are the
    CLI's --set: applied to every cell after the spec's own, e.g. dataset__episodes_per_scene=2.
    resume=True continues a study in `out`; a cell whose config changed is refused.
    Returns a Study (records, effects, dataframe when pandas is installed). Spec errors raise ValueError naming
    the file, line and key."""
    result = run_study(os.fspath(spec), _override_list(overrides, kw_overrides), "" if out is None else os.fspath(out), bool(resume),
                       -1 if threads is None else int(threads), -1 if batch is None else int(batch), bool(progress))
    return Study(result)


def compare(runs, *, baseline=None, seed=0, resamples=2000, confidence=0.95, permutations=10000):
    """`batchnav compare RUN... --format json` as a dict: the runs on the episodes they all share, paired
    differences vs the baseline (default the first run) with 95 % paired bootstrap intervals, exact McNemar
    (SR) and sign-flip permutation (SPL, SoftSPL, ASPL) p-values, per category, and the outcome flips. Each
    entry of "runs" also holds "all_rows", the summary of all its episodes, and "privileged_controller". A study
    folder stands for its cells (each entry then has "study"; the default baseline is the study's baseline cell).
    A folder that is not a batchnav run raises ValueError naming it (for unmerged shards: run merge() first)."""
    paths = [os.fspath(runs)] if isinstance(runs, (str, os.PathLike)) else [os.fspath(r) for r in runs]
    return json.loads(compare_runs(paths, os.fspath(baseline or ""), int(seed), int(resamples), float(confidence),
                                   int(permutations)))


def __getattr__(name):
    # batchnav.report (the module, callable as batchnav.report(runs, out=...)) is imported on first use.
    if name == "report":
        import importlib
        return importlib.import_module(".report", __name__)
    raise AttributeError(f"module 'batchnav' has no attribute {name!r}")
