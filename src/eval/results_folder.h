#pragma once
// The --out folder of `batchnav eval` before a run writes into it. Earlier results are never truncated or
// deleted: a fresh run refuses a folder that holds anything, --overwrite moves batchnav's own entries aside
// (rename, so each entry is either where it was or in the aside folder), and --resume continues the run the
// folder's run.json describes (checked by the caller with CheckRunContinues).
#include <string>
#include <vector>

#include "src/core/status.h"

namespace bn {

// The entries `batchnav eval` writes into a results folder: what --overwrite moves aside. Code that adds a
// result file to the folder adds its name here.
const std::vector<std::string>& ResultEntryNames();

// What PrepareResultsFolder found and did.
struct ResultsFolderState {
  bool had_results = false;  // the folder held at least one of ResultEntryNames()
  std::string moved_to;      // --overwrite: the folder the old entries were moved into ("" when none moved)
};

// Creates `dir` when missing. Without resume or overwrite, a folder that holds any entry is an error naming it
// and the way out (--resume, --overwrite, another --out). With overwrite, every entry of ResultEntryNames() is
// renamed into <dir>/replaced-<UTC time>[-<n>]/ (other entries are left alone). With resume the folder is
// left as it is. resume and overwrite together are an error.
Result<ResultsFolderState> PrepareResultsFolder(const std::string& dir, bool resume, bool overwrite);

}  // namespace bn
