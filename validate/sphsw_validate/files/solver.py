"""The solver's answers the scorer needs, asked through its command line only
(validate never links or imports the solver):

  at_points(case, lat, lon, days)  `sphsw reference --case ... --points P.nc
                                   --output-days D -o OUT.nc`: the case's exact
                                   h, u, v, zeta (and hs) at the given points;
  topography(case, lat, lon)       the same for a case without an exact
                                   solution: its hs alone;
  catalog()                        `sphsw cases --json`.

`case` is a dict of the reference's identity: case, and where given alpha,
perturbed, variant (the global attributes of the file contract). The points
file and the output are written to a temporary folder and removed.
SolverUnavailable (a ValidationError) says the program is not there, so
that a caller can fall back.
"""

from __future__ import annotations

import json
import shlex
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ..errors import ValidationError
from ..locations import program

try:
    import netCDF4
except ImportError as e:  # pragma: no cover
    raise SystemExit(f"validate: needs python3-netcdf4 ({e})")


class SolverUnavailable(ValidationError):
    pass


def _sphsw() -> Path:
    p = program("sphsw")
    if not p.is_file():
        raise SolverUnavailable(f"the solver program {p} is not built (bash tests/build.sh)")
    return p


def case_arguments(case: dict) -> list[str]:
    """sphsw options naming the case and its variant."""
    args = ["--case", str(case["case"])]
    alpha = case.get("alpha")
    if alpha is not None and str(alpha) != "":
        args += ["--alpha", repr(float(alpha))]
    if case.get("perturbed") not in (None, "", 0, 0.0, "0"):
        args.append("--perturbed")
    if case.get("variant"):
        args += ["--variant", str(case["variant"])]
    return args


def describe(case: dict) -> str:
    # a command as written into metrics.json: shell-quoted ('u0 doubled'), floats exact
    return "sphsw reference " + shlex.join(case_arguments(case))


def _run(args: list[str]) -> None:
    p = subprocess.run([str(_sphsw()), *args], capture_output=True, text=True)
    if p.returncode != 0:
        line = (p.stderr.strip().splitlines() or [f"exit status {p.returncode}"])[-1]
        raise ValidationError(f"sphsw {shlex.join(args)}: {line}")


def _evaluate(case: dict, lat: np.ndarray, lon: np.ndarray, days) -> dict:
    lat = np.asarray(lat, dtype=float).ravel()
    lon = np.asarray(lon, dtype=float).ravel()
    with tempfile.TemporaryDirectory(prefix="validate-points-") as tmp:
        pts, out = Path(tmp) / "points.nc", Path(tmp) / "reference.nc"
        with netCDF4.Dataset(pts, "w") as ds:
            ds.createDimension("cell", lat.size)
            for name, values, units in (("lat", lat, "degrees_north"), ("lon", lon, "degrees_east")):
                v = ds.createVariable(name, "f8", ("cell",))
                v.units = units
                v[:] = values
        args = ["reference", *case_arguments(case), "--points", str(pts), "-o", str(out)]
        if days is not None:
            args += ["--output-days", ",".join(f"{d:.17g}" for d in days)]
        _run(args)
        with netCDF4.Dataset(out) as ds:
            got = {k: np.asarray(ds[k][...], dtype=float) for k in ("h", "u", "v", "zeta", "hs")
                   if k in ds.variables}
            got["days"] = np.asarray(ds["days"][...], dtype=float) if "days" in ds.variables else None
            got["attrs"] = {k: ds.getncattr(k) for k in ds.ncattrs()}
    return got


def at_points(case: dict, lat, lon, days) -> dict:
    """{'h', 'u', 'v', ['zeta'], ['hs'], 'days', 'attrs'}: (ndays, npts) fields, hs (npts,)."""
    return _evaluate(case, lat, lon, list(days))


def topography(case: dict, lat, lon) -> np.ndarray | None:
    """hs (npts,) of a case at the points; None for a case without topography."""
    try:
        got = _evaluate({k: case.get(k) for k in ("case", "alpha", "perturbed", "variant")}, lat, lon, None)
    except SolverUnavailable:
        raise
    except ValidationError as e:
        if "no topography" in str(e):
            return None
        raise
    return got.get("hs")


def catalog() -> list[dict]:
    p = subprocess.run([str(_sphsw()), "cases", "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        raise ValidationError(f"sphsw cases --json: exit status {p.returncode}")
    return json.loads(p.stdout)
