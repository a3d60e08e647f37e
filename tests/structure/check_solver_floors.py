#!/usr/bin/python3
"""Checks that the solver's folders are floors (solver/CMakeLists.txt):
a file in solver/F/ includes only "solver/G/..." headers with G at or below
F in the order given, no source file lies loose in solver/, every folder is
a known floor, and the other parts keep to their side: cases/ includes no
solver header, the spectral model (reference/spectral/) only the file
contract. The link order enforces calls; this enforces #includes, which
a header-only use upwards would otherwise slip past.

    check_solver_floors.py ROOT FLOOR [FLOOR ...]   (lowest first)

Prints each violation as FILE:LINE: message and exits 1 if there is any.
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
SOURCES = {".cpp", ".hpp", ".h"}


def includes(path):
    for number, line in enumerate(path.read_text().splitlines(), 1):
        m = INCLUDE.match(line)
        if m:
            yield number, m.group(1)


def violations(root, floors):
    rank = {f: k for k, f in enumerate(floors)}
    solver = root / "solver"
    for path in sorted(solver.rglob("*")):
        if path.suffix not in SOURCES:
            continue
        rel = path.relative_to(root)
        parts = path.relative_to(solver).parts
        if len(parts) == 1:
            yield f"{rel}:1: a source file loose in solver/; it belongs in one of its floors"
            continue
        floor = parts[0]
        if floor not in rank:
            yield f"{rel}:1: solver/{floor}/ is no floor of solver/CMakeLists.txt (SPHSW_SOLVER_FLOORS)"
            continue
        for number, header in includes(path):
            h = header.split("/")
            if h[0] != "solver" or len(h) < 3:
                continue
            if h[1] not in rank:
                yield f"{rel}:{number}: includes {header}, in no floor"
            elif rank[h[1]] > rank[floor]:
                yield f"{rel}:{number}: solver/{floor}/ includes {header}, a floor above it"
    for part, allowed in (("cases", set()), ("reference/spectral", {"file_contract"})):
        for path in sorted((root / part).rglob("*")):
            if path.suffix not in SOURCES:
                continue
            for number, header in includes(path):
                h = header.split("/")
                if h[0] == "solver" and (len(h) < 3 or h[1] not in allowed):
                    yield f"{path.relative_to(root)}:{number}: {part}/ includes {header}"


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[-3].strip(), file=sys.stderr)
        return 2
    root = pathlib.Path(argv[1])
    if not (root / "solver").is_dir():
        print(f"check_solver_floors.py: error: {root} has no solver/ folder", file=sys.stderr)
        return 2
    found = list(violations(root, argv[2:]))
    for v in found:
        print(v)
    files = sum(1 for p in (root / "solver").rglob("*") if p.suffix in SOURCES)
    print(f"{len(found)} violations in {files} solver files over {len(argv) - 2} floors")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
