#!/usr/bin/python3
"""Brings the metadata of a field file written before issue 14 to the file
contract of today (docs/user/file_contract.md), without touching a value:

- time: units `seconds since 2000-01-01 00:00:00` (was `... 0000-01-01 ...`),
  `calendar = standard` (was `none`), `axis = T`, and the comment naming the
  nominal date; the stored seconds are unchanged;
- `axis` of lat and lon, `cell_methods` of every field;
- global `references` (the case's paper and the method's) and `history`;
- `command_line` and `restart_from` without absolute paths of the machine:
  a path under one of the --root folders (the source tree and the
  repository the file was written from) relative to it, any other by its
  file name (as format::portable_path does for new files);
- per-rank attributes stored as text (`rank_owned_particles = "321 321"`)
  as numbers.

It is how the stored spectral references reference/data/{W5,W6}_T213.nc and
GAL_perturbed1_T256.nc were brought up to date: rerunning them takes about
an hour (reference/spectral/regenerate_references.sh). Only attributes are
written (netCDF-4 attributes live apart from the data), on a copy that is
renamed over the file when complete; `validate/sphsw-validate bitwise OLD NEW
--ignore-attributes` shows the data unchanged.

    reference/upgrade_metadata.py [--root DIR ...] FILE.nc ...
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from datetime import datetime, timezone
from pathlib import PurePosixPath

import netCDF4

TIME_UNITS = "seconds since 2000-01-01 00:00:00"
TIME_COMMENT = "the case's t = 0 is placed at the nominal date 2000-01-01 00:00:00"
# The same words as solver/file_contract/run_attributes.cpp method_reference().
METHOD_REFERENCES = {
    "sph": "Capecelatro, J. Comput. Phys. 356 (2018) 123-143 (SPH on the sphere; sphsw docs/design/method.md)",
    "spectral": "sphsw spectral transform model (docs/design/spectral_model.md), transforms by libsharp: "
                "Reinecke and Seljebotn, Astron. Astrophys. 554 (2013) A112",
    "analytic": "the case's exact solution at the cell centres",
}
FIELDS = ("h", "u", "v", "zeta")


def portable_path(word: str, roots: list[str]) -> str:
    p = PurePosixPath(word)
    if not p.is_absolute():
        return word
    normal = PurePosixPath(os.path.normpath(word))
    for root in roots:
        try:
            return str(normal.relative_to(PurePosixPath(os.path.normpath(root))))
        except ValueError:
            continue
    return normal.name


def portable_argument(word: str, roots: list[str]) -> str:
    if word.startswith("--"):
        if "=" in word:
            key, value = word.split("=", 1)
            return key + "=" + portable_path(value, roots)
        return word
    return portable_path(word, roots)


def upgrade(ds: netCDF4.Dataset, roots: list[str], note: str) -> None:
    t = ds["time"]
    t.setncattr("units", TIME_UNITS)
    t.setncattr("calendar", "standard")
    t.setncattr("axis", "T")
    t.setncattr("comment", TIME_COMMENT)
    ds["lat"].setncattr("axis", "Y")
    ds["lon"].setncattr("axis", "X")
    for name in FIELDS:
        if name in ds.variables:
            ds[name].setncattr("cell_methods", "time: point area: point")
    if "hs" in ds.variables:
        ds["hs"].setncattr("cell_methods", "area: point")
    method = ds.getncattr("method") if "method" in ds.ncattrs() else ""
    source = ds.getncattr("source") if "source" in ds.ncattrs() else ""
    ds.setncattr("references", f"{source}; {METHOD_REFERENCES.get(method, method)}")
    command = " ".join(portable_argument(w, roots) for w in str(ds.getncattr("command_line")).split())
    ds.setncattr("command_line", command)
    if "restart_from" in ds.ncattrs():
        ds.setncattr("restart_from", portable_path(ds.getncattr("restart_from"), roots))
    for key in [k for k in ds.ncattrs() if k.startswith("rank_")]:
        value = ds.getncattr(key)
        if isinstance(value, str):
            ds.setncattr(key, [float(w) for w in value.split()])
    end = ds.getncattr("end_utc") if "end_utc" in ds.ncattrs() else ""
    ds.setncattr("history", f"{end} {command}\n{note}")


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="reference/upgrade_metadata.py",
                                description="Bring a field file's metadata to today's file contract, "
                                            "values untouched (see the file's docstring).")
    p.add_argument("files", nargs="+", metavar="FILE.nc")
    p.add_argument("--root", action="append", default=[],
                   help="a folder whose paths are recorded relative to it (repeatable)")
    a = p.parse_args(argv)
    now = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    note = f"{now} reference/upgrade_metadata.py: CF metadata of the file contract (issue 14), values unchanged"
    for path in a.files:
        tmp = f"{path}.partial.{os.getpid()}"
        try:
            shutil.copyfile(path, tmp)
            with netCDF4.Dataset(tmp, "a") as ds:
                upgrade(ds, a.root, note)
            os.replace(tmp, path)
        except (OSError, KeyError, RuntimeError) as e:
            if os.path.exists(tmp):
                os.remove(tmp)
            print(f"upgrade_metadata.py: error: {path}: {e}", file=sys.stderr)
            return 2
        print(f"{path}: metadata upgraded")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
