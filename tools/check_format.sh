#!/usr/bin/env bash
# The format guard (ctest format_check): every C++ file of the tree is as clang-format-14 formats it with the
# repository's .clang-format. To fix a failure, format what you changed: `git clang-format-14 main` (or
# `clang-format-14 -i FILE`).
set -euo pipefail
repo="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
cd "$repo"
command -v clang-format-14 >/dev/null || { echo "check_format: clang-format-14 is not installed (tools/packages.txt)"; exit 1; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(git ls-files '*.cpp' '*.h')
else
  files=$(find kernels src bindings bench tests -name '*.cpp' -o -name '*.h')
fi
# One clang-format process for all files; each difference is reported as "<file>:<line>:<col>: error: ...".
mapfile -t bad < <(echo "$files" | xargs clang-format-14 --dry-run -Werror 2>&1 | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error:.*/\1/p' | sort -u)
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format: ${#bad[@]} file(s) differ from clang-format-14 (.clang-format):"
  printf '  %s\n' "${bad[@]}"
  echo "fix: clang-format-14 -i <file>, or git clang-format-14 main for what you changed"
  exit 1
fi
echo "check_format: $(echo "$files" | wc -w) files formatted"
