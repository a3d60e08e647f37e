#!/usr/bin/env python3
"""The stored analytic references (reference/analytic/*.nc) are what the
catalog asks for and what the code writes: reference/analytic/regenerate.sh
(every catalog variant of reference kind "analytic", at its output days) is
run into a temporary directory, and it must give the same set of files as
the stored one, each with the same variables, days and non-provenance
numeric attributes, to 1e-12 relative.

    check_analytic_references.py SPHSW REFERENCE_DIR
"""
import subprocess
import sys
import tempfile
from pathlib import Path

import netCDF4
import numpy as np

# Relative agreement required by issue 3. The fields are evaluated by the
# same code from the same doubles, so on one machine they agree bit for bit;
# 1e-12 allows a different libm's last bits (exp, atan2, sin) on another.
TOLERANCE = 1e-12

# Numeric attributes that describe the run that wrote the file, not the case.
PROVENANCE_NUMBERS = {"wall_seconds", "core_seconds", "git_dirty", "ranks"}
REGENERATE = Path(__file__).resolve().parents[2] / "reference" / "analytic" / "regenerate.sh"


def compare(stored: Path, fresh: Path) -> list[str]:
    failures = []
    with netCDF4.Dataset(stored) as ds, netCDF4.Dataset(fresh) as new:
        if ds.getncattr("method") != "analytic":
            return [f"{stored.name}: method is not analytic"]
        if set(new.variables) != set(ds.variables):
            return [f"{stored.name}: variables {sorted(ds.variables)} vs {sorted(new.variables)}"]
        for name in ds.variables:
            old = np.asarray(ds.variables[name][:], dtype=float)
            now = np.asarray(new.variables[name][:], dtype=float)
            scale = float(np.max(np.abs(old))) if old.size else 0.0
            diff = float(np.max(np.abs(now - old))) if old.size and old.shape == now.shape else np.inf
            if old.shape != now.shape or not diff <= TOLERANCE * max(scale, 1e-300):
                failures.append(f"{stored.name}: {name} differs by {diff:.3e} (scale {scale:.3e})")
        for attr in ds.ncattrs():
            value = ds.getncattr(attr)
            if isinstance(value, (float, np.floating)) and attr not in PROVENANCE_NUMBERS:
                other = new.getncattr(attr) if attr in new.ncattrs() else None
                if other is None or abs(float(other) - float(value)) > TOLERANCE * max(abs(float(value)), 1.0):
                    failures.append(f"{stored.name}: attribute {attr} = {value} vs {other}")
        print(f"{stored.name}: case {ds.getncattr('case')}, days {list(ds.variables['days'][:])}: regenerated, "
              f"{'differs' if failures else 'same'}")
    return failures


def main(sphsw, directory):
    stored = {p.name: p for p in sorted(Path(directory).glob("*.nc"))}
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(["bash", str(REGENERATE), sphsw, tmp], check=True)
        fresh = {p.name: p for p in sorted(Path(tmp).glob("*.nc"))}
        failures = [f"missing stored reference {n} (the catalog asks for it)" for n in sorted(set(fresh) - set(stored))]
        failures += [f"stored reference {n} is no analytic variant of the catalog" for n in sorted(set(stored) - set(fresh))]
        if not fresh:
            failures.append("regenerate.sh wrote no reference")
        for name in sorted(set(stored) & set(fresh)):
            failures += compare(stored[name], fresh[name])
    for f in failures:
        print("FAIL:", f)
    print(f"{len(set(stored) & set(fresh))} stored references compared: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
