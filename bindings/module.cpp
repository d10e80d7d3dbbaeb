// batchnav._batchnav: the pybind11 face of src/eval/batch_env.h. Only conversions live here: config arguments in,
// zero-copy read-only numpy views of the batch's persistent buffers out, one GIL release per call, Status ->
// Python exception. The gymnasium-shaped API (step tuple, info dict) is built in Python (batchnav/__init__.py).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "src/core/repo_paths.h"
#include "src/eval/batch_env.h"
#include "src/eval/compare.h"
#include "src/eval/config.h"
#include "src/eval/episode_vis.h"
#include "src/eval/merge.h"
#include "src/eval/results.h"
#include "src/eval/shard.h"
#include "src/eval/study.h"
#include "src/gen/house_dataset.h"

namespace py = pybind11;

namespace {

// The [N,3] position view reads the Vec3f column as packed floats.
static_assert(sizeof(bn::Vec3f) == 3 * sizeof(float), "Vec3f must be three packed floats");

// Whatever the CLI reports as fatal input (exit code 2) is ValueError carrying the CLI's message; failed reads and
// writes are OSError; the rest RuntimeError.
[[noreturn]] void Throw(const bn::Status& status) {
  switch (status.code()) {
    case bn::StatusCode::kIoError:
      PyErr_SetString(PyExc_OSError, status.message().c_str());
      throw py::error_already_set();
    case bn::StatusCode::kUnavailable:
    case bn::StatusCode::kInternal: throw std::runtime_error(status.message());
    default: throw py::value_error(status.message());
  }
}

void Check(const bn::Status& status) {
  if (!status.ok()) Throw(status);
}

template <typename T>
T ValueOrThrow(bn::Result<T> result) {
  if (!result.ok()) Throw(result.status());
  return std::move(result).value();
}

// Runs fn, which touches no Python object, with the GIL released; returns its Result's value (nothing for a
// Status) and raises its error (Throw) once the GIL is held again.
template <typename Fn>
auto WithoutGil(Fn fn) {
  auto result = [&] {
    py::gil_scoped_release release;
    return fn();
  }();
  if constexpr (std::is_same_v<decltype(result), bn::Status>) {
    Check(result);
  } else {
    return ValueOrThrow(std::move(result));
  }
}

// The Python object: the façade plus a guard, since each call runs without the GIL and a second thread
// stepping the same env meanwhile would race on its buffers.
struct Env {
  std::unique_ptr<bn::BatchEnv> env;
  std::atomic<bool> busy{false};

  class Call {
   public:
    explicit Call(Env& e) : e_(e) {
      if (e_.busy.exchange(true)) throw std::runtime_error("BatchEnv is in use by another thread");
    }
    ~Call() { e_.busy = false; }

   private:
    Env& e_;
  };
};

// A read-only array over `data` whose base is `owner`, so the buffer's owner lives as long as the array.
py::array View(const py::handle owner, const py::dtype& dtype, std::vector<py::ssize_t> shape, const void* data) {
  py::array a(dtype, std::move(shape), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// Values outside the actions are an error before any narrowing to int32 (int64 2**32 + 1 would become 1).
void CheckActionValues(const py::array& a) {
  if (a.dtype().kind() == 'i' && a.dtype().itemsize() == 4) return;  // int32: BatchEnv::Step checks the values
  const py::module_ np = py::module_::import("numpy");
  const py::array bad = np.attr("flatnonzero")(
      np.attr("logical_or")(np.attr("less")(a, 0), np.attr("greater_equal")(a, static_cast<int>(bn::kNumActions))));
  if (bad.size() == 0) return;
  const py::object index = bad.attr("item")(0);
  const std::string value = py::str(a.attr("flat")[index]);
  throw py::value_error("actions[" + std::string(py::str(index)) + "] = " + value +
                        " is not an action (0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT)");
}

// Actions from any integer array-like, as int32 [num_envs] (no copy for a contiguous int32 array).
py::array_t<int32_t, py::array::c_style> ActionArray(const py::handle obj, int num_envs) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::value_error("actions must be an integer array of shape (" + std::to_string(num_envs) + ",)");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::value_error("actions must be integers (got dtype " + std::string(py::str(a.dtype())) + ")");
  }
  if (a.ndim() != 1 || a.shape(0) != num_envs) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw py::value_error("actions must have shape (" + std::to_string(num_envs) + ",), got (" + shape + ")");
  }
  CheckActionValues(a);
  return py::array_t<int32_t, py::array::c_style | py::array::forcecast>::ensure(a);
}

py::list Strings(const bn::BatchEnv& env, const std::string& (bn::BatchEnv::*get)(int) const) {
  py::list out(static_cast<size_t>(env.num_envs()));
  for (int s = 0; s < env.num_envs(); ++s) out[static_cast<size_t>(s)] = py::str((env.*get)(s));
  return out;
}

py::array Copy(const py::dtype& dtype, int n, const void* data) {
  return py::array(dtype, std::vector<py::ssize_t>{n}, data);  // no base: numpy copies
}

}  // namespace

PYBIND11_MODULE(_batchnav, m) {
  m.doc() =
      "batchnav C++ core: BatchEnvCore (vectorised ObjectNav over a dataset split), evaluate_config, "
      "gen_houses. Use the `batchnav` package, which wraps these.";

  py::class_<Env>(m, "BatchEnvCore", R"doc(
The C++ batch environment. Prefer batchnav.BatchEnv, which adds the gymnasium-style reset/step.

Observation views (observations(), active) are read-only numpy arrays over the env's persistent buffers: the
data pointer never changes, each array's base is the env (which it keeps alive), and their contents are
overwritten in place by the next step or reset. Copy (np.array(view)) what must outlive the step.)doc")
      .def(py::init([](const std::string& config, int num_envs, const std::vector<std::string>& overrides,
                       int64_t max_episodes, int threads, bool rgb, bool cycle, bool expert) {
             bn::BatchEnvOptions o;
             o.config_path = config;
             o.overrides = overrides;
             o.num_envs = num_envs;
             o.max_episodes = max_episodes;
             o.threads = threads;
             o.rgb = rgb;
             o.cycle = cycle;
             o.expert = expert;
             auto e = std::make_unique<Env>();
             e->env = WithoutGil([&] { return bn::BatchEnv::Create(o); });
             return e;
           }),
           py::arg("config") = "", py::arg("num_envs") = 0, py::arg("overrides") = std::vector<std::string>{},
           py::arg("max_episodes") = -1, py::arg("threads") = -1, py::arg("rgb") = false, py::arg("cycle") = true,
           py::arg("expert") = false)
      .def(
          "_reset",
          [](Env& e) {
            Env::Call call(e);
            WithoutGil([&] { return e.env->Reset(); });
          },
          "Starts every slot on the first episodes in file order.")
      .def(
          "_step",
          [](Env& e, const py::handle actions) {
            Env::Call call(e);
            const auto a = ActionArray(actions, e.env->num_envs());
            WithoutGil([&] { return e.env->Step(a.data()); });
          },
          py::arg("actions"), "One lockstep step with int actions [num_envs]; finished slots are refilled.")
      .def(
          "expert_actions",
          [](Env& e) {
            Env::Call call(e);
            py::array_t<int32_t> out(e.env->num_envs());
            int32_t* data = out.mutable_data();
            WithoutGil([&] { return e.env->ExpertAct(data); });
            return out;
          },
          "The config's built-in policy's actions for the current observations (a new int32 [num_envs] array; "
          "needs expert=True).")
      .def(
          "benchmark_cpp",
          [](Env& e, const py::handle actions) {
            Env::Call call(e);
            py::array a = py::array::ensure(actions);
            const int n = e.env->num_envs();
            if (!a || a.ndim() != 2 || a.shape(1) != n || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u')) {
              throw py::value_error("actions must be an integer array of shape (steps, " + std::to_string(n) + ")");
            }
            CheckActionValues(a);
            const auto c = py::array_t<int32_t, py::array::c_style | py::array::forcecast>::ensure(a);
            const int64_t steps = static_cast<int64_t>(c.shape(0));
            const bn::BatchEnv::Timing timing = WithoutGil([&] { return e.env->Benchmark(c.data(), steps); });
            py::dict out;
            out["agent_steps"] = timing.agent_steps;
            out["seconds"] = timing.seconds;
            out["agent_steps_per_s"] =
                timing.seconds > 0 ? static_cast<double>(timing.agent_steps) / timing.seconds : 0.0;
            return out;
          },
          py::arg("actions"),
          "Steps through actions[t] (int [steps, num_envs]) in a C++ loop; returns agent_steps, seconds, "
          "agent_steps_per_s. The reference for the Python loop's overhead.")
      .def(
          "observations",
          [](const py::object& self) {
            const bn::BatchEnv& env = *self.cast<Env&>().env;
            const bn::BatchSimulator& sim = env.sim();
            const bn::EpisodeBatch& b = sim.batch();
            const py::ssize_t n = env.num_envs(), h = sim.config().camera.height, w = sim.config().camera.width;
            py::dict obs;
            obs["depth"] = View(self, py::dtype::of<float>(), {n, h, w}, sim.depth(0));
            obs["semantic"] = View(self, py::dtype::of<int32_t>(), {n, h, w}, sim.semantic(0));
            if (sim.rgb(0)) obs["rgb"] = View(self, py::dtype::of<uint8_t>(), {n, h, w, 3}, sim.rgb(0));
            obs["position"] = View(self, py::dtype::of<float>(), {n, 3}, b.position.data());
            obs["yaw"] = View(self, py::dtype::of<float>(), {n}, b.yaw_rad.data());
            obs["objectgoal"] = View(self, py::dtype::of<int32_t>(), {n}, b.object_goal.data());
            obs["collided"] = View(self, py::dtype::of<bool>(), {n}, b.collided.data());
            return obs;
          },
          "Views: depth [N,H,W] float32 m (0 = no hit), semantic [N,H,W] int32 instance id (-1 none), rgb "
          "[N,H,W,3] uint8 (when enabled), position [N,3] float32 m, yaw [N] float32 rad, objectgoal [N] int32, "
          "collided [N] bool.")
      .def_property_readonly(
          "active",
          [](const py::object& self) {
            const bn::BatchEnv& env = *self.cast<Env&>().env;
            return View(self, py::dtype::of<bool>(), {env.num_envs()}, env.sim().batch().active.data());
          },
          "View [N] bool: the slot holds an episode (false once the episodes ran out, with cycle=False).")
      .def(
          "_outcome",
          [](Env& e) {
            const int n = e.env->num_envs();
            return py::make_tuple(Copy(py::dtype::of<float>(), n, e.env->reward()),
                                  Copy(py::dtype::of<bool>(), n, e.env->terminated()),
                                  Copy(py::dtype::of<bool>(), n, e.env->truncated()));
          },
          "(reward float32 [N], terminated bool [N], truncated bool [N]) of the last step, as copies.")
      .def(
          "_finished",
          [](Env& e) {
            py::list out;
            for (const auto& f : e.env->finished()) out.append(py::make_tuple(f.slot, bn::EpisodeRowToJson(f.row)));
            return out;
          },
          "[(slot, episodes.jsonl row as JSON)] for the episodes that ended in the last call.")
      .def(
          "_errors",
          [](Env& e) {
            py::list out;
            for (const auto& row : e.env->errors()) out.append(bn::EpisodeRowToJson(row));
            return out;
          },
          "[episodes.jsonl error row as JSON] for episodes that could not start in the last call.")
      .def("slot_episode_ids", [](Env& e) { return Strings(*e.env, &bn::BatchEnv::episode_id); })
      .def("slot_scene_ids", [](Env& e) { return Strings(*e.env, &bn::BatchEnv::scene_id); })
      .def("slot_object_categories", [](Env& e) { return Strings(*e.env, &bn::BatchEnv::object_category); })
      .def(
          "goal_object_mask",
          [](Env& e, int slot) {
            if (slot < 0 || slot >= e.env->num_envs())
              throw py::index_error("slot " + std::to_string(slot) + " out of range");
            const auto& mask = e.env->sim().batch().goal_object_mask[static_cast<size_t>(slot)];
            return Copy(py::dtype::of<bool>(), static_cast<int>(mask.size()), mask.data());
          },
          py::arg("slot"),
          "bool [max object id + 1]: true for the instance ids of the slot's goal objects (ground-truth semantics; "
          "a copy, valid for the slot's current episode).")
      .def_property_readonly("num_envs", [](Env& e) { return e.env->num_envs(); })
      .def_property_readonly("height", [](Env& e) { return e.env->sim().config().camera.height; })
      .def_property_readonly("width", [](Env& e) { return e.env->sim().config().camera.width; })
      .def_property_readonly("hfov_deg", [](Env& e) { return e.env->sim().config().camera.hfov_deg; })
      .def_property_readonly("focal_px", [](Env& e) { return e.env->sim().intrinsics().f_px; })
      .def_property_readonly("min_depth_m", [](Env& e) { return e.env->sim().config().camera.min_depth_m; })
      .def_property_readonly("max_depth_m", [](Env& e) { return e.env->sim().config().camera.max_depth_m; })
      .def_property_readonly("max_steps", [](Env& e) { return e.env->sim().config().max_steps; })
      .def_property_readonly("rgb_enabled", [](Env& e) { return e.env->sim().rgb(0) != nullptr; })
      .def_property_readonly("has_expert", [](Env& e) { return e.env->has_expert(); })
      .def_property_readonly("num_episodes", [](Env& e) { return e.env->num_episodes(); })
      .def_property_readonly("started", [](Env& e) { return e.env->started(); })
      .def_property_readonly(
          "exhausted", [](Env& e) { return e.env->exhausted(); },
          "No slot runs and no episode is left (only with cycle=False).")
      .def_property_readonly("agent_steps", [](Env& e) { return e.env->agent_steps(); })
      .def_property_readonly("episodes_started", [](Env& e) { return e.env->episodes_started(); })
      .def_property_readonly(
          "config_json", [](Env& e) { return e.env->config().ToJson(-1); }, "The resolved config as one-line JSON.");

  m.def(
      "evaluate_config",
      [](const std::string& config, const std::vector<std::string>& overrides, std::optional<int64_t> episodes,
         std::optional<int64_t> threads, std::optional<int64_t> batch, const std::string& out, bool resume,
         bool profile, bool progress, int64_t save_vis, bool overwrite, const std::string& shard) {
        bn::ConfigEvalOptions o;
        o.config_path = config;
        o.overrides = overrides;
        o.episodes = episodes;
        o.threads = threads;
        o.batch = batch;
        o.out_dir = out;
        o.resume = resume;
        o.overwrite = overwrite;
        o.profile = profile;
        o.progress = progress;
        o.save_vis = save_vis;
        if (!shard.empty()) {
          auto spec = bn::ParseShardSpec(shard);
          if (!spec.ok()) Throw(spec.status());
          o.shard = *spec;
        }
        const bn::EvalResult result = WithoutGil([&] { return bn::EvaluateConfig(o); });
        return py::dict(py::arg("summary_path") = result.summary_path, py::arg("episodes_path") = result.episodes_path,
                        py::arg("table") = result.table, py::arg("no_metric_reason") = result.no_metric_reason);
      },
      py::arg("config"), py::arg("overrides") = std::vector<std::string>{}, py::arg("episodes") = py::none(),
      py::arg("threads") = py::none(), py::arg("batch") = py::none(), py::arg("out") = "", py::arg("resume") = false,
      py::arg("profile") = false, py::arg("progress") = false, py::arg("save_vis") = 0, py::arg("overwrite") = false,
      py::arg("shard") = "",
      "`batchnav eval` in-process; returns summary_path, episodes_path, the results table and no_metric_reason "
      "(why no episode produced a metric, \"\" when some did).");

  m.def(
      "merge_shards",
      [](const std::vector<std::string>& inputs, const std::string& out, bool allow_partial) {
        bn::MergeOptions o;
        o.inputs = inputs;
        o.out_dir = out;
        o.allow_partial = allow_partial;
        const bn::MergeResult result = WithoutGil([&] { return bn::MergeShards(o); });
        return py::dict(py::arg("complete") = result.complete, py::arg("written") = result.written,
                        py::arg("problems") = result.problems, py::arg("shards") = result.shard_count,
                        py::arg("selected_episodes") = result.selected_episodes,
                        py::arg("merged_episodes") = result.merged_episodes,
                        py::arg("missing_episodes") = result.missing_episodes,
                        py::arg("summary_path") = result.summary_path, py::arg("episodes_path") = result.episodes_path,
                        py::arg("table") = result.table);
      },
      py::arg("inputs"), py::arg("out") = "", py::arg("allow_partial") = false,
      "`batchnav merge` in-process: the shards of a run into its episodes.jsonl and summary.json.");

  m.def(
      "run_study",
      [](const std::string& spec, const std::vector<std::string>& overrides, const std::string& out, bool resume,
         int threads, int batch, bool progress) {
        bn::StudyOptions o;
        o.spec_path = spec;
        o.set = overrides;
        o.out_dir = out;
        o.resume = resume;
        o.threads = threads;
        o.batch = batch;
        o.progress = progress;
        const bn::StudyResult result = WithoutGil([&] { return bn::RunStudy(o); });
        return py::dict(py::arg("out_dir") = result.out_dir, py::arg("json_path") = result.json_path,
                        py::arg("csv_path") = result.csv_path, py::arg("markdown_path") = result.markdown_path,
                        py::arg("table") = result.table);
      },
      py::arg("spec"), py::arg("overrides") = std::vector<std::string>{}, py::arg("out") = "",
      py::arg("resume") = false, py::arg("threads") = -1, py::arg("batch") = -1, py::arg("progress") = false,
      "`batchnav study --spec SPEC` in-process; returns out_dir, json_path, csv_path, markdown_path and the table.");

  m.def(
      "gen_houses",
      [](const std::string& out, int scenes, int episodes_per_scene, uint64_t seed, const std::string& split) {
        bn::HouseDatasetConfig c;
        c.out_dir = out;
        c.scenes = scenes;
        c.episodes_per_scene = episodes_per_scene;
        c.seed = seed;
        c.split = split;
        c.house_config_path = bn::FindRepoFile("configs/house_rooms.yaml");
        WithoutGil([&] { return bn::GenerateHouseDataset(c); });
      },
      py::arg("out"), py::arg("scenes"), py::arg("episodes_per_scene"), py::arg("seed") = 0, py::arg("split") = "val",
      "`batchnav gen-houses`: a synthetic dataset in the HM3D layout under `out`.");

  m.def(
      "compare_runs",
      [](const std::vector<std::string>& paths, const std::string& baseline, uint64_t seed, int64_t resamples,
         double confidence, int64_t permutations) {
        bn::CompareOptions o;
        o.baseline = baseline;
        o.bootstrap.seed = seed;
        o.bootstrap.resamples = resamples;
        o.bootstrap.confidence = confidence;
        o.permutation.seed = seed;
        o.permutation.permutations = permutations;
        if (resamples < 1 || permutations < 1 || !(confidence > 0 && confidence < 1)) {
          throw py::value_error("compare_runs: resamples and permutations must be >= 1, confidence in (0, 1)");
        }
        return WithoutGil([&]() -> bn::Result<std::string> {
          BN_ASSIGN_OR_RETURN(const std::vector<bn::RunFolder> runs, bn::LoadRunFolders(paths));
          BN_ASSIGN_OR_RETURN(const bn::Comparison comparison, bn::CompareRuns(runs, o));
          return bn::ComparisonToJson(comparison, runs);
        });
      },
      py::arg("paths"), py::arg("baseline") = "", py::arg("seed") = 0, py::arg("resamples") = 2000,
      py::arg("confidence") = 0.95, py::arg("permutations") = 10000,
      "`batchnav compare --format json` of run folders (one or more): the JSON text.");
  m.def("vis_folder_name", &bn::VisFolderName, py::arg("scene_id"), py::arg("episode_id"),
        "The --save-vis folder name of an episode under <out>/vis.");
  m.def(
      "parse_episode_row",
      [](const std::string& line) {
        bn::Result<bn::EpisodeRow> row = bn::EpisodeRowFromJson(line);
        if (!row.ok()) Throw(row.status());
        return bn::EpisodeRowToJson(*row);
      },
      py::arg("line"), "One episodes.jsonl line, checked and rewritten with every field (JSON).");
}
