"""The floor check itself (check_solver_floors.py) finds what it is for:
an include upwards, a loose file, an unknown folder, cases/ reaching into
the solver; and passes a tree that keeps to its floors."""
import pathlib
import subprocess
import sys

CHECK = pathlib.Path(__file__).with_name("check_solver_floors.py")
FLOORS = ["base", "particles", "sph"]


def tree(tmp_path, files):
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    (tmp_path / "solver").mkdir(exist_ok=True)
    (tmp_path / "cases").mkdir(exist_ok=True)
    (tmp_path / "reference" / "spectral").mkdir(parents=True, exist_ok=True)
    return subprocess.run([sys.executable, str(CHECK), str(tmp_path), *FLOORS], capture_output=True, text=True)


def test_a_tree_that_keeps_to_its_floors_passes(tmp_path):
    r = tree(tmp_path, {"solver/sph/a.cpp": '#include "solver/particles/b.hpp"\n#include "solver/sph/a.hpp"\n',
                        "solver/particles/b.hpp": '#include "solver/base/c.hpp"\n#include <vector>\n'})
    assert r.returncode == 0, r.stdout
    assert r.stdout.startswith("0 violations in 2 solver files")


def test_an_include_upwards_fails_naming_the_line(tmp_path):
    r = tree(tmp_path, {"solver/particles/b.hpp": '// x\n#include "solver/sph/a.hpp"\n'})
    assert r.returncode == 1
    assert "solver/particles/b.hpp:2: solver/particles/ includes solver/sph/a.hpp, a floor above it" in r.stdout


def test_a_loose_file_and_an_unknown_folder_fail(tmp_path):
    r = tree(tmp_path, {"solver/loose.cpp": "", "solver/misc/d.cpp": ""})
    assert r.returncode == 1
    assert "solver/loose.cpp:1: a source file loose in solver/" in r.stdout
    assert "solver/misc/ is no floor" in r.stdout


def test_cases_including_the_solver_fails(tmp_path):
    r = tree(tmp_path, {"cases/w2.cpp": '#include "solver/base/c.hpp"\n'})
    assert r.returncode == 1 and "cases/w2.cpp:1: cases/ includes solver/base/c.hpp" in r.stdout


def test_no_floors_is_a_usage_error(tmp_path):
    r = subprocess.run([sys.executable, str(CHECK), str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2
