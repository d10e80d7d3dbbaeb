#include "src/eval/results_folder.h"

#include <filesystem>

#include "src/core/log.h"
#include "src/eval/results.h"
#include "src/eval/run_manifest.h"
#include "src/eval/shard.h"

namespace bn {

namespace fs = std::filesystem;

const std::vector<std::string>& ResultEntryNames() {
  // report.html and report_figures/ are what `batchnav report RUN` writes by default: made from these results.
  static const std::vector<std::string> kNames = {"episodes.jsonl",   "summary.json", kRunManifestFile, "vis",
                                                  kShardManifestFile, "report.html",  "report_figures"};
  return kNames;
}

Result<ResultsFolderState> PrepareResultsFolder(const std::string& dir, bool resume, bool overwrite) {
  if (resume && overwrite) return InvalidArgument("--resume and --overwrite exclude each other");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    return InvalidArgument("results folder " + dir + " exists and is not a folder");
  }
  fs::create_directories(dir, ec);
  if (ec) return IoError("cannot create output directory " + dir + ": " + ec.message());

  ResultsFolderState state;
  std::vector<std::string> ours, entries;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == kOutputLockFile) continue;  // held by this run (OutputLock), not a result
    entries.push_back(name);
    for (const std::string& n : ResultEntryNames()) {
      if (name == n) ours.push_back(name);
    }
  }
  if (ec) return IoError("cannot list " + dir + ": " + ec.message());
  state.had_results = !ours.empty();
  if (resume || entries.empty()) return state;
  if (!overwrite) {
    std::string list;
    for (size_t i = 0; i < entries.size() && i < 4; ++i) list += (i ? ", " : "") + entries[i];
    if (entries.size() > 4) list += ", ...";
    return InvalidArgument("results folder " + dir + " is not empty (" + list + "); pass --resume to continue the " +
                           "run it holds, --overwrite to move its results aside into " + dir +
                           "/replaced-<time>/, or choose another --out");
  }
  if (ours.empty()) return state;
  // A fresh name: two overwrites within a second get -2, -3, ...
  const std::string stamp = "replaced-" + UtcNow("%Y%m%dT%H%M%SZ");
  fs::path aside = fs::path(dir) / stamp;
  for (int n = 2; fs::exists(aside, ec); ++n) aside = fs::path(dir) / (stamp + "-" + std::to_string(n));
  fs::create_directory(aside, ec);
  if (ec) return IoError("cannot create " + aside.string() + ": " + ec.message());
  for (const std::string& name : ours) {
    fs::rename(fs::path(dir) / name, aside / name, ec);
    if (ec) {
      return IoError("cannot move " + (fs::path(dir) / name).string() + " to " + aside.string() + ": " + ec.message() +
                     " (entries moved so far are in " + aside.string() + ")");
    }
  }
  state.moved_to = aside.string();
  return state;
}

}  // namespace bn
