"""tools/check_layers.py: each kind of layer break on a small hand-made tree is reported with its file, line and
include; a clean tree and the repository itself pass."""
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "tools" / "check_layers.py"


def write(root, files):
    for path, text in files.items():
        p = root / path
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


def run(root):
    r = subprocess.run([sys.executable, str(SCRIPT), str(root)], capture_output=True, text=True)
    return r.returncode, r.stdout.splitlines()


CLEAN = {
    "kernels/grid.h": "#pragma once\n#include <vector>\n",
    "kernels/edt.cpp": '#include "kernels/grid.h"\n',
    "src/core/status.h": "#pragma once\n#include <string>\n",
    "src/scene/mesh.h": '#pragma once\n#include "src/core/status.h"\n',
    "src/scene/loader.cpp": '#include <assimp/scene.h>\n#include "src/scene/mesh.h"\n',
    "src/nav/impl.h": "#pragma once\n#include <DetourNavMesh.h>\n",
    "src/nav/navmesh.h": '#pragma once\n#include "src/scene/mesh.h"\n',
    "src/nav/navmesh.cpp": '#include "src/nav/impl.h"\n#include "src/nav/navmesh.h"\n',
    "src/sim/step.cpp": '#include "kernels/grid.h"\n#include "src/nav/navmesh.h"\n',
    "src/eval/run.cpp": '#include "src/sim/step.cpp"\n',
    "bindings/module.cpp": '#include <pybind11/pybind11.h>\n#include "src/eval/run.cpp"\n',
    "tests/nav/t.cpp": '#include <DetourNavMesh.h>\n#include "src/nav/impl.h"\n',
}


def test_a_clean_tree_passes(tmp_path):
    write(tmp_path, CLEAN)
    assert run(tmp_path) == (0, [])


def test_each_break_is_named(tmp_path):
    write(tmp_path, CLEAN)
    write(tmp_path, {
        "kernels/bad.h": '#pragma once\n#include "src/core/status.h"\n',
        "src/core/up.h": '#pragma once\n\n#include "src/sim/step.cpp"\n',
        "src/scene/side.cpp": '#include "src/llm/client.h"\n',
        "src/llm/client.h": "#pragma once\n",
        "src/sim/leak.h": '#pragma once\n#include "src/nav/impl.h"\n',
        "src/render/raw.cpp": "#include <DetourNavMesh.h>\n",
        "src/sim/relative.cpp": '#include "step.h"\n',
        "src/newthing/x.cpp": "int x;\n",
        "src/core/uses_kernels.cpp": '#include "kernels/grid.h"\n',
    })
    code, lines = run(tmp_path)
    assert code == 1
    assert lines == [
        'kernels/bad.h:2: #include "src/core/status.h": kernels/ includes only kernels/ (std and Eigen), not src/core',
        'src/core/up.h:3: #include "src/sim/step.cpp": src/sim (layer 3) is a higher layer than src/core (layer 0)',
        'src/core/uses_kernels.cpp:1: #include "kernels/grid.h": kernels (layer 1) is a higher layer than src/core '
        "(layer 0)",
        "src/newthing/x.cpp: folder src/newthing has no layer (add it to LEVELS in tools/check_layers.py)",
        "src/render/raw.cpp:1: #include <DetourNavMesh.h>: Recast/Detour is wrapped by src/nav only",
        'src/scene/side.cpp:1: #include "src/llm/client.h": src/llm (layer 1) is the same layer as src/scene (layer 1)',
        'src/sim/leak.h:2: #include "src/nav/impl.h": brings Recast/Detour (through DetourNavMesh.h) outside src/nav',
        'src/sim/relative.cpp:1: #include "step.h": not a file of the repository '
        "(project headers are included from the root)",
    ]


def test_a_header_that_brings_a_library_through_another_header(tmp_path):
    write(tmp_path, CLEAN)
    write(tmp_path, {
        "src/nav/public.h": '#pragma once\n#include "src/nav/impl.h"\n',
        "src/sim/uses.cpp": '#include "src/nav/public.h"\n',
    })
    code, lines = run(tmp_path)
    assert code == 1
    assert lines == ['src/sim/uses.cpp:1: #include "src/nav/public.h": brings Recast/Detour (through src/nav/impl.h) '
                     "outside src/nav"]


def test_the_repository_follows_its_layers():
    assert run(REPO) == (0, [])
