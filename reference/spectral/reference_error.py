#!/usr/bin/python3
"""The measured error of a stored spectral reference, from its own
self-convergence study, written into the reference file (group
`error_estimate`, docs/user/file_contract.md).

    reference/spectral/reference_error.py attach REFERENCE.nc \\
        --truncations COARSER.nc FINER.nc --time-steps HALF_DT.nc QUARTER_DT.nc \\
        [--out OUT.nc]

REFERENCE.nc is the stored field f(T0, dt0). The ladder is four runs of
the same case, dissipation, time scheme and output days: COARSER and FINER
at truncations T1 < T0 < T2 with the time step dt0, HALF_DT and QUARTER_DT
at T0 with dt0/2 and dt0/4 (reference/spectral/regenerate_references.sh
makes them). At each stored day and for each quantity q (the free surface
h + hs, the wind as a vector, the relative vorticity) and norm (Williamson
et al. 1992's l1, l2, linf, validate/sphsw_validate/metrics/norms.py, normalised by the
stored field):

- truncation part: d_T = ||f(T0) - f(T2)||. With the observed order p from
  ||f(T1) - f(T2)|| / d_T = (T0/T1)^p (algebraic convergence, f(T2) taken
  as the limit), the error of f(T0) is d_T / (1 - (T0/T2)^p): d_T plus
  what f(T2) itself still misses if it converges at the same order.
- time part: d_1 = ||f(dt0) - f(dt0/4)||, d_2 = ||f(dt0/2) - f(dt0/4)||;
  for e(dt) = C dt^q, d_1 / d_2 = 2^q + 1, and the error of f(dt0) is
  d_1 / (1 - 4^-q).
- the estimate is the sum of the two (the triangle inequality).

Where an order cannot be observed (a difference at round-off, or a ratio
that does not fall: a ladder that does not converge) the part is the plain
difference to the finest rung, and the file says so (attribute
`<quantity>_truncation_order_note` etc.): an estimate, not a bound.
The orders use the l2 differences; every norm's part is scaled by them.

The output is written under a temporary name and renamed (never over the
input unless --out names it, and then only once complete). Exit status 0,
2 for bad input (one line on stderr).
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

import netCDF4
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "validate"))  # the package sphsw_validate
from sphsw_validate.metrics import norms  # noqa: E402  (the project's one implementation of the norms)

QUANTITIES = ("h", "wind", "zeta")
NORMS = ("l1", "l2", "linf")
# Differences below this (relative) are round-off of the double-precision
# model over thousands of steps (measured: reruns on other instruction sets
# differ by ~1e-13); no order is read from them.
ROUND_OFF = 1e-12
GROUP = "error_estimate"


class BadInput(Exception):
    pass


class Run:
    """One field file of the ladder: its fields at the stored days."""

    def __init__(self, path: Path, days: np.ndarray | None = None):
        self.path = path
        try:
            self.ds = netCDF4.Dataset(path)
        except OSError as e:
            raise BadInput(f"{path}: not a readable netCDF file ({e})") from None
        f = self.ds
        for name in ("days", "h", "u", "v", "zeta", "cell_area"):
            if name not in f.variables:
                raise BadInput(f"{path}: no variable '{name}' (not a field file of sphsw-spectral)")
        self.attrs = {k: f.getncattr(k) for k in f.ncattrs()}
        if self.attrs.get("method") != "spectral":
            raise BadInput(f"{path}: method is '{self.attrs.get('method')}', not a spectral run")
        self.days = np.asarray(f["days"][:], dtype=float)
        self.area = np.asarray(f["cell_area"][:], dtype=float)
        self.hs = np.asarray(f["hs"][:], dtype=float) if "hs" in f.variables else 0.0

    def index(self, day: float) -> int:
        k = int(np.argmin(np.abs(self.days - day)))
        if abs(self.days[k] - day) > 1e-9:
            raise BadInput(f"{self.path}: no output at day {day:g} (it has {', '.join(f'{d:g}' for d in self.days)})")
        return k

    def fields(self, day: float) -> dict[str, np.ndarray]:
        k = self.index(day)
        f = self.ds
        return {"h": np.asarray(f["h"][k], dtype=float) + self.hs, "u": np.asarray(f["u"][k], dtype=float),
                "v": np.asarray(f["v"][k], dtype=float), "zeta": np.asarray(f["zeta"][k], dtype=float)}

    def close(self):
        self.ds.close()


def differences(a: dict, b: dict, area: np.ndarray) -> dict[str, dict[str, float]]:
    """Norms of a - b, normalised by b (the reference's convention)."""
    return {"h": norms.scalar(a["h"], b["h"], area, "h"),
            "wind": norms.vector(a["u"], a["v"], b["u"], b["v"], area, "wind"),
            "zeta": norms.scalar(a["zeta"], b["zeta"], area, "zeta")}


def check_ladder(ref: Run, runs: dict[str, Run]) -> None:
    """The same problem on every rung: case, parameters, dissipation, scheme."""
    same = ("case", "dissipation_coefficient", "time_scheme", "alpha", "perturbed", "variant")
    for role, run in runs.items():
        for key in same:
            if ref.attrs.get(key) != run.attrs.get(key):
                raise BadInput(f"{run.path} ({role}): {key} is {run.attrs.get(key)!r}, the reference's is "
                               f"{ref.attrs.get(key)!r}: not the same problem")
    T0, dt0 = float(ref.attrs["truncation"]), float(ref.attrs["dt"])
    want = {"coarser": (lambda T, dt: T < T0 and dt == dt0, f"truncation below T{T0:g} at dt {dt0:g} s"),
            "finer": (lambda T, dt: T > T0 and dt == dt0, f"truncation above T{T0:g} at dt {dt0:g} s"),
            "half_dt": (lambda T, dt: T == T0 and dt == dt0 / 2, f"T{T0:g} at dt {dt0 / 2:g} s"),
            "quarter_dt": (lambda T, dt: T == T0 and dt == dt0 / 4, f"T{T0:g} at dt {dt0 / 4:g} s")}
    for role, (ok, what) in want.items():
        T, dt = float(runs[role].attrs["truncation"]), float(runs[role].attrs["dt"])
        if not ok(T, dt):
            raise BadInput(f"{runs[role].path}: T{T:g} at dt {dt:g} s; the {role} rung must be {what}")


def truncation_part(d_T: float, d_T1: float, T0: float, T1: float, T2: float) -> tuple[float, float, str]:
    """(factor on d_T, observed order p, note)."""
    if d_T < ROUND_OFF or d_T1 <= d_T:
        why = "at round-off" if d_T < ROUND_OFF else "the coarser rung is no farther from the finest"
        return 1.0, float("nan"), f"no order observed ({why}): the plain difference to T{T2:g}"
    p = math.log(d_T1 / d_T) / math.log(T0 / T1)
    return 1.0 / (1.0 - (T0 / T2) ** p), p, f"algebraic order {p:.2f} from T{T1:g}, T{T0:g} against T{T2:g}"


def time_part(d1: float, d2: float) -> tuple[float, float, str]:
    """(factor on d1, observed order q, note)."""
    if d2 < ROUND_OFF or d1 <= d2:
        why = "at round-off" if d2 < ROUND_OFF else "halving dt does not reduce the difference"
        return 1.0, float("nan"), f"no order observed ({why}): the plain difference to dt/4"
    q = math.log2(d1 / d2 - 1.0) if d1 / d2 > 1.0 + 1e-12 else 0.0
    if not q > 0:
        return 1.0, float("nan"), "no positive order observed: the plain difference to dt/4"
    return 1.0 / (1.0 - 4.0 ** -q), q, f"order {q:.2f} from dt, dt/2 against dt/4"


def estimate(ref: Run, runs: dict[str, Run]) -> dict:
    T0, dt0 = float(ref.attrs["truncation"]), float(ref.attrs["dt"])
    T1, T2 = float(runs["coarser"].attrs["truncation"]), float(runs["finer"].attrs["truncation"])
    out = {"days": list(ref.days), "total": {}, "truncation": {}, "time": {}, "notes": {}, "orders": {}}
    for q in QUANTITIES:
        for part in ("total", "truncation", "time"):
            for n in NORMS:
                out[part][f"{q}_{n}"] = []
        out["orders"][f"{q}_truncation"], out["orders"][f"{q}_time"] = [], []
        out["notes"][f"{q}_truncation"], out["notes"][f"{q}_time"] = [], []
    for day in ref.days:
        f0 = ref.fields(day)
        d_T = differences(f0, runs["finer"].fields(day), ref.area)
        d_T1 = differences(runs["coarser"].fields(day), runs["finer"].fields(day), ref.area)
        quarter = runs["quarter_dt"].fields(day)
        d1 = differences(f0, quarter, ref.area)
        d2 = differences(runs["half_dt"].fields(day), quarter, ref.area)
        for q in QUANTITIES:
            kT, p, noteT = truncation_part(d_T[q]["l2"], d_T1[q]["l2"], T0, T1, T2)
            kt, qq, notet = time_part(d1[q]["l2"], d2[q]["l2"])
            for n in NORMS:
                trunc, time = kT * d_T[q][n], kt * d1[q][n]
                out["truncation"][f"{q}_{n}"].append(trunc)
                out["time"][f"{q}_{n}"].append(time)
                out["total"][f"{q}_{n}"].append(trunc + time)
            out["orders"][f"{q}_truncation"].append(p)
            out["orders"][f"{q}_time"].append(qq)
            out["notes"][f"{q}_truncation"].append(f"day {day:g}: {noteT}")
            out["notes"][f"{q}_time"].append(f"day {day:g}: {notet}")
    out["ladder"] = {"T0": T0, "dt0": dt0, "T1": T1, "T2": T2}
    return out


def write(reference: Path, out_path: Path, est: dict, ladder_attrs: dict[str, dict]) -> None:
    tmp_dir = out_path.parent
    fd, tmp = tempfile.mkstemp(prefix=f".{out_path.name}.", suffix=".tmp", dir=tmp_dir)
    os.close(fd)
    try:
        shutil.copyfile(reference, tmp)
        with netCDF4.Dataset(tmp, "a") as f:
            if GROUP in f.groups:
                raise BadInput(f"{reference}: already has a group '{GROUP}'; attach to the file as the model wrote it")
            g = f.createGroup(GROUP)
            g.setncattr("comment", "Estimated error of this file's fields h + hs, wind and zeta at each stored day, "
                                   "as Williamson et al. (1992) normalised norms against these fields, from the "
                                   "self-convergence study of reference/spectral/regenerate_references.sh "
                                   "(method: reference/spectral/reference_error.py, docs/user/file_contract.md)")
            lad = est["ladder"]
            g.setncattr("truncations", np.array([lad["T1"], lad["T0"], lad["T2"]]))
            g.setncattr("time_steps", np.array([lad["dt0"], lad["dt0"] / 2, lad["dt0"] / 4]))
            for role, attrs in ladder_attrs.items():
                g.setncattr(f"{role}_command_line", str(attrs.get("command_line", "")))
                g.setncattr(f"{role}_core_seconds", float(attrs.get("core_seconds", float("nan"))))
                g.setncattr(f"{role}_commit", str(attrs.get("git_commit", "")))
            g.createDimension("time", len(est["days"]))
            t = g.createVariable("days", "f8", ("time",))
            t.units, t.long_name = "days", "the stored day each estimate belongs to"
            t[:] = est["days"]
            for part, suffix, what in (("total", "", "estimated error (truncation part + time part)"),
                                       ("truncation", "_truncation", "truncation part"),
                                       ("time", "_time", "time-step part")):
                for key, values in est[part].items():
                    v = g.createVariable(key + suffix, "f8", ("time",))
                    v.units = "1"
                    v.long_name = f"{what} of the stored {key.split('_')[0]}, normalised {key.split('_')[1]}"
                    v[:] = values
            for key, values in est["orders"].items():
                v = g.createVariable(f"{key}_order", "f8", ("time",))
                v.units = "1"
                v.long_name = f"observed {key.split('_')[1]} order of {key.split('_')[0]} (l2; 0: none observed)"
                v[:] = [x if math.isfinite(x) else 0.0 for x in values]  # finite: no NaN in a reference
            for key, notes in est["notes"].items():
                g.setncattr(f"{key}_order_note", "; ".join(notes))
            history = f.getncattr("history") if "history" in f.ncattrs() else ""
            f.setncattr("history", (history + "\n" if history else "") +
                        "reference/spectral/reference_error.py attach: group error_estimate added, values unchanged")
        os.replace(tmp, out_path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def table(est: dict) -> str:
    rows = ["| day | h l2 | wind l2 | zeta l2 | h: truncation / time | order T, dt (h) |", "|---|---|---|---|---|---|"]
    for k, day in enumerate(est["days"]):
        rows.append(f"| {day:g} | {est['total']['h_l2'][k]:.2e} | {est['total']['wind_l2'][k]:.2e} | "
                    f"{est['total']['zeta_l2'][k]:.2e} | {est['truncation']['h_l2'][k]:.2e} / "
                    f"{est['time']['h_l2'][k]:.2e} | {est['orders']['h_truncation'][k]:.2f}, "
                    f"{est['orders']['h_time'][k]:.2f} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="reference_error.py", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("attach", help="estimate the reference's error from its ladder and write it into a copy")
    a.add_argument("reference", type=Path)
    a.add_argument("--truncations", nargs=2, type=Path, required=True, metavar=("COARSER", "FINER"))
    a.add_argument("--time-steps", nargs=2, type=Path, required=True, metavar=("HALF_DT", "QUARTER_DT"))
    a.add_argument("--out", type=Path, help="where the file with the estimate goes (default: REFERENCE itself, "
                                             "replaced only once the new file is complete)")
    a.add_argument("--dry-run", action="store_true", help="print the table, write nothing")
    args = p.parse_args(argv)
    opened = []
    try:
        ref = Run(args.reference)
        opened.append(ref)
        runs = {}
        for role, path in zip(("coarser", "finer", "half_dt", "quarter_dt"), [*args.truncations, *args.time_steps]):
            runs[role] = Run(path)
            opened.append(runs[role])
        check_ladder(ref, runs)
        est = estimate(ref, runs)
        print(table(est))
        if not args.dry_run:
            out = args.out or args.reference
            if not out.parent.is_dir():
                raise BadInput(f"{out.parent}: no such folder")
            ladder_attrs = {role: run.attrs for role, run in runs.items()}
            for r in opened:
                r.close()
            opened = []
            write(args.reference, out, est, ladder_attrs)
            print(f"wrote {out}")
        return 0
    except BadInput as e:
        print(f"reference_error.py: error: {e}", file=sys.stderr)
        return 2
    finally:
        for r in opened:
            r.close()


if __name__ == "__main__":
    sys.exit(main())
