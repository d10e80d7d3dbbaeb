#!/usr/bin/env python3
"""The layer guard (run by tools/test.sh): every #include in kernels/, src/ and bindings/ must follow the layers
of ../shared/design/ARCHITECTURE.md §2.

  core                     level 0
  kernels/                 level 1, and it includes only kernels/ (std and Eigen): no src/
  data, scene, llm, perception   level 1
  render, nav              level 2
  sim                      level 3
  eval, gen                level 4
  cli, bindings            level 5

A file may include its own folder and any folder of a lower level, never one of its own level or above; the
kernels are the exception, usable by every src/ folder above core. Project
headers are included from the repository root ("src/nav/navmesh.h"). Each wrapped third-party library is
included only inside its one folder, directly or through a header of that folder: Embree in src/render,
Recast/Detour in src/nav, curl, SQLite and cpp-httplib in src/llm, assimp in src/scene, TBB in src/core, pybind11
in bindings/. tests/ and bench/ may include anything.

Usage: tools/check_layers.py [REPO_ROOT]. Prints one line per violation, naming the file, its line and the
include, and exits 1 when there is any (0 when the tree is clean).
"""
import os
import re
import sys

LEVELS = {
    "core": 0,
    "data": 1, "scene": 1, "llm": 1, "perception": 1,
    "render": 2, "nav": 2,
    "sim": 3,
    "eval": 4, "gen": 4,
    "cli": 5,
}
BINDINGS_LEVEL = 5
KERNELS_LEVEL = 1  # kernels/ sits beside data, scene and llm: above core, below everything else

# Wrapped library -> (the folder that wraps it, include prefixes that belong to it).
WRAPPED = {
    "Embree": ("src/render", ("embree3/", "embree4/")),
    "Recast/Detour": ("src/nav", ("Detour", "Recast", "recastnavigation/")),
    "curl": ("src/llm", ("curl/",)),
    "SQLite": ("src/llm", ("sqlite3.h",)),
    "cpp-httplib": ("src/llm", ("httplib.h",)),
    "assimp": ("src/scene", ("assimp/",)),
    "TBB": ("src/core", ("tbb/", "oneapi/tbb")),
    "pybind11": ("bindings", ("pybind11/",)),
}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCE_EXT = (".h", ".hpp", ".cpp", ".cc")
CHECKED = ("kernels", "src", "bindings")


def module_of(path):
    """('kernels' | 'bindings' | 'src/<name>', level) of a repo-relative path, or None outside the checked trees."""
    parts = path.split("/")
    if parts[0] == "kernels":
        return "kernels", None
    if parts[0] == "bindings":
        return "bindings", BINDINGS_LEVEL
    if parts[0] == "src" and len(parts) > 2:
        return "src/" + parts[1], LEVELS.get(parts[1])
    return None


def wrapped_library(header):
    for name, (folder, prefixes) in WRAPPED.items():
        if header.startswith(prefixes):
            return name, folder
    return None


def scan(root):
    """repo-relative path -> [(line number, '<' or '"', included name)] for every source file of the repo."""
    files = {}
    for top in ("kernels", "src", "bindings", "tests", "bench"):
        for dirpath, _, names in os.walk(os.path.join(root, top)):
            for name in names:
                if not name.endswith(SOURCE_EXT):
                    continue
                full = os.path.join(dirpath, name)
                rel = os.path.relpath(full, root).replace(os.sep, "/")
                includes = []
                with open(full, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if m:
                            includes.append((number, m.group(1), m.group(2)))
                files[rel] = includes
    return files


def check(root):
    files = scan(root)
    problems = []

    # Which wrapped libraries each project file brings in, directly or through project headers.
    brings = {}

    def libraries(path, stack=()):
        if path in brings:
            return brings[path]
        if path in stack:
            return {}
        found = {}
        for _, kind, name in files.get(path, []):
            lib = wrapped_library(name)
            if lib:
                found.setdefault(lib[0], (lib[1], name))
            elif kind == '"' and name in files:
                for lib_name, info in libraries(name, stack + (path,)).items():
                    found.setdefault(lib_name, (info[0], name))
        brings[path] = found
        return found

    for path in sorted(files):
        if not path.startswith(tuple(t + "/" for t in CHECKED)):
            continue
        mod = module_of(path)
        if mod is None:
            continue
        module, level = mod
        if module.startswith("src/") and level is None:
            problems.append(f"{path}: folder {module} has no layer (add it to LEVELS in tools/check_layers.py)")
            continue
        for number, kind, name in files[path]:
            where = f"{path}:{number}: #include {'<' if kind == '<' else chr(34)}{name}{'>' if kind == '<' else chr(34)}"
            lib = wrapped_library(name)
            if lib and not (path + "/").startswith(lib[1] + "/"):
                problems.append(f"{where}: {lib[0]} is wrapped by {lib[1]} only")
                continue
            if kind != '"':
                continue
            if name not in files:
                problems.append(f"{where}: not a file of the repository (project headers are included from the root)")
                continue
            target = module_of(name)
            if target is None:
                problems.append(f"{where}: {module} may not include {name.split('/')[0]}/")
                continue
            target_module, target_level = target
            if target_module == module:
                continue
            if module == "kernels":
                problems.append(f"{where}: kernels/ includes only kernels/ (std and Eigen), not {target_module}")
            elif target_module == "kernels":
                if level < KERNELS_LEVEL:
                    problems.append(f"{where}: kernels (layer {KERNELS_LEVEL}) is a higher layer than {module} "
                                    f"(layer {level})")
                continue  # every src/ level above core may use the kernels
            elif target_level is None:
                problems.append(f"{where}: {target_module} has no layer (add it to LEVELS in tools/check_layers.py)")
            elif target_level >= level:
                relation = "the same layer as" if target_level == level else "a higher layer than"
                problems.append(f"{where}: {target_module} (layer {target_level}) is {relation} {module} (layer {level})")
            else:
                # A lower header that brings a wrapped library outside its folder.
                for lib_name, (folder, via) in libraries(name).items():
                    if not (path + "/").startswith(folder + "/"):
                        problems.append(f"{where}: brings {lib_name} (through {via}) outside {folder}")
    return problems


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    problems = check(os.path.abspath(root))
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} include(s) break the layers (tools/check_layers.py)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
