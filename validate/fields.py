"""Reading field files and run files (docs/file_contract.md).

read(path) returns a FieldFile with everything the scorers need, checked:
the file exists and is netCDF; dimensions time, lat, lon; coordinates lat
and lon on a regular cell-centred global grid; time strictly increasing
and `days` consistent with it; h, u, v, zeta shaped (time, lat, lon), hs
shaped (lat, lon); cell_area present and equal to the exact areas
recomputed from the lat/lon bounds. Any violation raises ValidationError
with one line naming the file.

Non-finite values are *not* an input error: they are recorded (in
FieldFile.nonfinite, for every variable of the root group and of every
group, e.g. particles and diagnostics) so that the run is scored and fails
loudly. Fill values (masked data) count as non-finite.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from . import grid
from .constants import DAY, RADIUS
from .errors import ValidationError

try:
    import netCDF4
except ImportError as e:  # pragma: no cover - Debian's python3-netcdf4
    raise SystemExit(f"validate: needs python3-netcdf4 ({e})")

GRID_FIELDS = ("h", "u", "v", "zeta")

# The writer computes cell_area as a^2 dlon (sin th_n - sin th_s) in double
# precision; next to the poles the difference of sines loses ~4 digits to
# cancellation (relative error up to ~1e-12). 1e-10 is well above that and
# far below any real mistake (a wrong radius or a half-cell shift is >1e-3).
CELL_AREA_RTOL = 1e-10

# days is written as time / 86400; the two agree to rounding (~1e-16 rel).
# 1e-9 days (86 microseconds) is above rounding, far below a time step.
DAYS_TOL = 1e-9

# Group variables up to this many values are kept in memory (and the whole
# diagnostics group, always); larger ones (particles at high N: 9 variables x
# outputs x N) are only scanned for NaN/Inf, a slice at a time.
KEEP_MAX_VALUES = 2_000_000


@dataclass
class Group:
    """A netCDF group read whole: numeric variables and attributes."""
    name: str
    variables: dict[str, np.ndarray] = field(default_factory=dict)
    attrs: dict[str, object] = field(default_factory=dict)


@dataclass
class FieldFile:
    path: str
    attrs: dict[str, object]
    time: np.ndarray            # seconds since start, shape (nt,)
    days: np.ndarray            # time / 86400
    lat: np.ndarray             # degrees, cell centres
    lon: np.ndarray
    area: np.ndarray            # exact cell areas [m^2], recomputed, (nlat, nlon)
    fields: dict[str, np.ndarray]     # h, u, v, zeta present: (nt, nlat, nlon)
    hs: np.ndarray | None             # (nlat, nlon) or None
    groups: dict[str, Group]
    nonfinite: list[str]              # "h: 3 non-finite values, first at day 2"

    def has(self, name: str) -> bool:
        return name in self.fields

    def require(self, name: str) -> np.ndarray:
        if name not in self.fields:
            raise ValidationError(f"{self.path}: no variable '{name}'")
        return self.fields[name]

    @property
    def diagnostics(self) -> Group | None:
        return self.groups.get("diagnostics")

    @property
    def case(self) -> str:
        return str(self.attrs.get("case", ""))


def _python(value):
    """netCDF attribute -> plain Python (numbers stay numbers)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
        return value[0] if isinstance(value, list) and len(value) == 1 else value
    if isinstance(value, np.generic):
        return value.item()
    return value


def _attrs(obj) -> dict[str, object]:
    return {k: _python(obj.getncattr(k)) for k in obj.ncattrs()}


def _as_float(var) -> np.ndarray:
    data = var[...]
    if np.ma.isMaskedArray(data):
        return np.ma.filled(data.astype(float), np.nan)
    return np.asarray(data, dtype=float)


def _nonfinite_note(name: str, values: np.ndarray, days: np.ndarray | None) -> str | None:
    bad = ~np.isfinite(values)
    n = int(np.count_nonzero(bad))
    if n == 0:
        return None
    where = ""
    if days is not None and values.ndim >= 1 and values.shape[0] == days.size:
        first = int(np.argmax(bad.reshape(values.shape[0], -1).any(axis=1)))
        where = f", first at day {days[first]:g}"
    return f"{name}: {n} non-finite value{'s' if n > 1 else ''}{where}"


def _scan_nonfinite(name: str, var) -> str | None:
    """Count non-finite values of a large variable one leading-index slice at a time."""
    n, first = 0, None
    for i in range(var.shape[0] if var.ndim else 1):
        values = _as_float(var) if var.ndim == 0 else np.asarray(
            np.ma.filled(np.ma.asarray(var[i]).astype(float), np.nan))
        k = int(np.count_nonzero(~np.isfinite(values)))
        if k and first is None:
            first = i
        n += k
    if n == 0:
        return None
    return f"{name}: {n} non-finite value{'s' if n > 1 else ''}, first at index {first}"


def _read_group(g, prefix: str, nonfinite: list[str]) -> dict[str, Group]:
    out: dict[str, Group] = {}
    for name, sub in g.groups.items():
        path = f"{prefix}{name}"
        grp = Group(path, attrs=_attrs(sub))
        big = []
        for vname, var in sub.variables.items():
            if var.dtype.kind not in "fiu":
                continue
            if path == "diagnostics" or var.size <= KEEP_MAX_VALUES:
                grp.variables[vname] = _as_float(var)
            else:
                big.append((vname, var))
        t = grp.variables["time"] / DAY if "time" in grp.variables else None
        for vname, values in grp.variables.items():
            note = _nonfinite_note(f"{path}/{vname}", values, t)
            if note:
                nonfinite.append(note)
        for vname, var in big:  # e.g. particles at high N: scanned slice by slice, not kept
            note = _scan_nonfinite(f"{path}/{vname}", var)
            if note:
                nonfinite.append(note)
        out[path] = grp
        out.update(_read_group(sub, path + "/", nonfinite))
    return out


def read(path: str | os.PathLike) -> FieldFile:
    """Read and check one field or run file; raises ValidationError."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise ValidationError(f"{path}: no such file")
    if os.path.isdir(path):
        raise ValidationError(f"{path}: is a directory, not a field file")
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as e:
        raise ValidationError(f"{path}: not a readable netCDF file ({e})") from None
    try:
        return _read_open(path, ds)
    finally:
        ds.close()


def _read_open(path: str, ds) -> FieldFile:
    for dim in ("time", "lat", "lon"):
        if dim not in ds.dimensions:
            raise ValidationError(f"{path}: no dimension '{dim}'")
    for name in ("time", "lat", "lon", "cell_area"):
        if name not in ds.variables:
            raise ValidationError(f"{path}: no variable '{name}'")
    attrs = _attrs(ds)
    nonfinite: list[str] = []

    lat = _as_float(ds["lat"])
    lon = _as_float(ds["lon"])
    grid.check_global_regular(lat, lon, path)
    lat_b = _bounds(ds, "lat_bnds", lat, -90.0, 90.0, path)
    lon_b = _bounds(ds, "lon_bnds", lon, 0.0, 360.0, path)
    radius = float(attrs.get("radius", RADIUS))
    area = grid.exact_cell_areas(lat_b, lon_b, radius)

    stored = ds["cell_area"]
    if stored.dimensions != ("lat", "lon"):
        raise ValidationError(f"{path}: cell_area has dimensions {stored.dimensions}, "
                              f"expected ('lat', 'lon')")
    stored = _as_float(stored)
    if not np.all(np.isfinite(stored)):
        raise ValidationError(f"{path}: cell_area has non-finite values")
    rel = np.max(np.abs(stored - area) / area)
    if rel > CELL_AREA_RTOL:
        j = int(np.unravel_index(np.argmax(np.abs(stored - area) / area), area.shape)[0])
        raise ValidationError(
            f"{path}: cell_area differs from the exact spherical area (radius {radius:g} m) "
            f"by {rel:.3g} relative (row lat={lat[j]:g})")

    time = _as_float(ds["time"])
    if ds["time"].dimensions != ("time",):
        raise ValidationError(f"{path}: time must have dimension (time,)")
    units = str(getattr(ds["time"], "units", "seconds")).strip().lower()
    if not (units.startswith("second") or units == "s" or units.startswith("s since")):
        raise ValidationError(f"{path}: time units are {units!r}; the contract is seconds since start")
    if not np.all(np.isfinite(time)):
        raise ValidationError(f"{path}: time has non-finite values")
    if time.size and np.any(np.diff(time) <= 0):
        raise ValidationError(f"{path}: time is not strictly increasing")
    days = time / DAY
    if "days" in ds.variables:
        stored_days = _as_float(ds["days"])
        if stored_days.shape != time.shape or (
                time.size and np.max(np.abs(stored_days - days)) > DAYS_TOL * max(1.0, days.max())):
            raise ValidationError(f"{path}: variable days is not time / 86400")

    fields = {}
    nt = time.size
    for name in GRID_FIELDS:
        if name not in ds.variables:
            continue
        var = ds[name]
        if var.dimensions != ("time", "lat", "lon"):
            raise ValidationError(f"{path}: {name} has dimensions {var.dimensions}, "
                                  f"expected ('time', 'lat', 'lon')")
        values = _as_float(var)
        fields[name] = values
        note = _nonfinite_note(name, values, days)
        if note:
            nonfinite.append(note)

    hs = None
    if "hs" in ds.variables:
        var = ds["hs"]
        if var.dimensions == ("lat", "lon"):
            hs = _as_float(var)
        elif var.dimensions == ("time", "lat", "lon") and var.shape[0] >= 1:
            values = _as_float(var)  # constant in time by the contract: keep the first
            if np.any(np.abs(values - values[:1]) > 0):
                raise ValidationError(f"{path}: hs varies in time")
            hs = values[0]
        else:
            raise ValidationError(f"{path}: hs has dimensions {var.dimensions}, "
                                  f"expected ('lat', 'lon')")
        note = _nonfinite_note("hs", hs, None)
        if note:
            nonfinite.append(note)

    # Any other numeric variable of the root group is scanned too ("anywhere").
    for name, var in ds.variables.items():
        if name in GRID_FIELDS or name in ("hs", "time", "lat", "lon", "cell_area", "days"):
            continue
        if var.dimensions and var.dtype.kind in "fiu":
            note = _nonfinite_note(name, _as_float(var), None)
            if note:
                nonfinite.append(note)

    groups = _read_group(ds, "", nonfinite)
    if nt == 0 and fields:
        raise ValidationError(f"{path}: no output times")
    return FieldFile(path=path, attrs=attrs, time=time, days=days, lat=lat, lon=lon,
                     area=area, fields=fields, hs=hs, groups=groups, nonfinite=nonfinite)


def _bounds(ds, name: str, centres: np.ndarray, start: float, stop: float,
            path: str) -> np.ndarray:
    """Cell edges: from the bounds variable when present (checked), else rebuilt."""
    want = grid.bounds_from_centres(centres, start, stop)
    if name not in ds.variables:
        return want
    b = _as_float(ds[name])
    if b.shape != (centres.size, 2):
        raise ValidationError(f"{path}: {name} has shape {b.shape}, expected ({centres.size}, 2)")
    edges = np.concatenate([b[:, 0], b[-1:, 1]])
    if np.any(b[1:, 0] != b[:-1, 1]) or np.max(np.abs(edges - want)) > grid.COORD_TOL_DEG:
        raise ValidationError(f"{path}: {name} are not the edges of the regular cell-centred grid")
    return edges


def same_grid(a: FieldFile, b: FieldFile) -> None:
    """Raise unless a and b are on the same lat-lon grid."""
    if a.lat.shape != b.lat.shape or a.lon.shape != b.lon.shape:
        raise ValidationError(
            f"grid mismatch: {a.path} is {a.lat.size}x{a.lon.size}, "
            f"{b.path} is {b.lat.size}x{b.lon.size}")
    if (np.max(np.abs(a.lat - b.lat)) > grid.COORD_TOL_DEG
            or np.max(np.abs(a.lon - b.lon)) > grid.COORD_TOL_DEG):
        raise ValidationError(f"grid mismatch: {a.path} and {b.path} have different coordinates")
