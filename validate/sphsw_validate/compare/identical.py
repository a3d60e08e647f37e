"""Whether two runs of `validate compare` are the same bit for bit
(compare/bitwise.py on their run files), and what the reader must know when
that cannot be said or the runs' settings differ.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ValidationError
from . import bitwise


def same_files(b: dict, h: dict):
    """(True | False | None, note): whether the two runs' files hold the same values."""
    fb, fh = b.get("run_file"), h.get("run_file")
    for row, f in ((b, fb), (h, fh)):
        if not f:
            return None, None
        if not Path(f).exists():
            return None, f"run file {f} is gone: values not compared bitwise"
        stale = rewritten(row, f)
        if stale:
            return None, stale
    try:
        c = bitwise.compare_files(fb, fh, attributes=False)
    except ValidationError as e:
        return None, f"run files not compared bitwise: {e}"
    if c.equal:
        return True, None
    names = [x.split(":")[0] for x in c.differences()]
    more = f" and {len(names) - 4} more" if len(names) > 4 else ""
    return False, f"values differ in {', '.join(names[:4])}{more}"


# Run-file attributes that record a run's scheme settings (sphsw run): a
# difference means the two sides did not run the same settings (e.g. a BASE
# solver that predates the catalog's [solver] settings being applied by the
# solver itself runs with its defaults), which the reader must know.
SETTING_ATTRIBUTES = ("eta", "cfl", "kernel", "pressure_gradient", "viscosity_alpha",
                      "viscosity_beta", "viscosity_switch", "particle_set", "contact_radius",
                      "contact_strength", "skin", "diagnostics_every", "diffusion")


def settings_note(b: dict, h: dict) -> str | None:
    import netCDF4
    values = []
    for row in (b, h):
        f = row.get("run_file")
        if not f or not Path(f).exists():
            return None
        try:
            with netCDF4.Dataset(f) as d:
                values.append({k: d.getncattr(k) for k in SETTING_ATTRIBUTES if k in d.ncattrs()})
        except OSError:
            return None
    diff = [f"{k} {values[0][k]} -> {values[1][k]}" for k in SETTING_ATTRIBUTES
            if k in values[0] and k in values[1] and str(values[0][k]) != str(values[1][k])]
    return f"run settings differ: {', '.join(diff)}" if diff else None


def rewritten(row: dict, path: str) -> str | None:
    """A note if the file is not the one the row was scored from (a later run
    replaced it: its start time differs from the row's provenance)."""
    want = (row.get("provenance") or {}).get("start_utc")
    if not want:
        return None
    import netCDF4
    try:
        with netCDF4.Dataset(path) as d:
            got = d.getncattr("start_utc") if "start_utc" in d.ncattrs() else None
    except OSError:
        return f"run file {path} unreadable"
    if got is not None and str(got) != str(want):
        return f"run file {path} was rewritten after it was scored: values not compared bitwise"
    return None
