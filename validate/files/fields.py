"""Reading field files and run files (docs/user/file_contract.md).

read(path) returns a FieldFile with everything the scorers need, checked:
the file exists and is netCDF; latitude and longitude coordinates (lat/lon,
latitude/longitude, or by CF units) of a global regular lon-lat or
Gaussian grid, in either direction and from any first longitude (turned
south to north, east from 0); cell edges from the bounds variables if
present, else worked out from the centres (grid.py); time strictly
increasing, in seconds, minutes, hours or days since the start, and `days`
consistent with it (a file without time has the one day given); h, u, v,
zeta shaped (time, lat, lon), hs (lat, lon) (singleton levels dropped;
other names through `names`, the --var option); cell_area, if present,
equal to the exact areas recomputed from the edges. Any violation raises
ValidationError with one line naming the file. `remapped` puts a file on
another's grid (remap.py), so that another model's output is scored on the
reference's 1-degree grid.

Non-finite values are *not* an input error: they are recorded (in
FieldFile.nonfinite, for every variable of the root group and of every
group, e.g. particles and diagnostics) so that the run is scored and fails
loudly. Fill values (masked data) count as non-finite.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field

import numpy as np

from ..constants import DAY, RADIUS
from ..errors import ValidationError
from . import grid, remap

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
    lat_edges: np.ndarray | None = None   # cell edges [deg], south to north
    lon_edges: np.ndarray | None = None   # cell edges [deg], increasing, spanning 360
    grid: str = ""                    # "regular 180x360", "Gaussian 64x128", ...
    timeless: bool = False            # no time coordinate: one state at the given day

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


# Names of the coordinates in other models' files (CF: by units or standard_name).
LAT_NAMES, LON_NAMES = ("lat", "latitude", "nav_lat", "y"), ("lon", "longitude", "nav_lon", "x")
LAT_UNITS = {"degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn"}
LON_UNITS = {"degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese"}
# Time units to seconds ("<unit> since <date>": the date is the start of the run).
TIME_UNIT_SECONDS = {"second": 1.0, "sec": 1.0, "s": 1.0, "minute": 60.0, "min": 60.0,
                     "hour": 3600.0, "hr": 3600.0, "h": 3600.0, "day": DAY, "d": DAY}
# The contract's names and the --var option: which file variable holds each.
FIELD_KEYS = (*GRID_FIELDS, "hs")


def parse_names(text: str | None) -> dict[str, str]:
    """'h=height,u=ucomp' -> {'h': 'height', 'u': 'ucomp'} (the --var option)."""
    out: dict[str, str] = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        key, sep, name = item.partition("=")
        key, name = key.strip(), name.strip()
        if not sep or not name or key not in FIELD_KEYS:
            raise ValidationError(f"--var {text!r}: {item.strip()!r} is not KEY=NAME with KEY one "
                                  f"of {', '.join(FIELD_KEYS)}")
        if key in out:
            raise ValidationError(f"--var {text!r}: {key} given twice")
        out[key] = name
    return out


def read(path: str | os.PathLike, names: dict[str, str] | None = None,
         time_days: float | None = None) -> FieldFile:
    """Read and check one field or run file; raises ValidationError.

    names maps the contract's field names (h, u, v, zeta, hs) to the file's
    (another model's output); time_days is the day of a file without a time
    coordinate (one field per variable)."""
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
        return _read_open(path, ds, names or {}, time_days)
    finally:
        ds.close()


def _coordinate(ds, path: str, names, units, standard: str) -> str:
    for n in names:
        if n in ds.variables and ds[n].ndim == 1:
            return n
    for n, v in ds.variables.items():
        if v.ndim == 1 and (str(getattr(v, "units", "")).strip().lower() in units
                            or str(getattr(v, "standard_name", "")) == standard):
            return n
    raise ValidationError(f"{path}: no variable '{names[0]}' (no {standard} coordinate: a 1-d "
                          f"variable named {'/'.join(names[:2])} or with units {sorted(units)[0]})")


def _seconds_per_unit(units: str, path: str) -> float:
    word = units.strip().lower().split(" since ")[0].strip()
    for w in (word, word[:-1] if word.endswith("s") else word):
        if w in TIME_UNIT_SECONDS:
            return TIME_UNIT_SECONDS[w]
    raise ValidationError(f"{path}: time units are {units!r}; expected seconds, minutes, hours "
                          f"or days (since the start)")


def _bounds_rows(ds, var, n: int, path: str) -> np.ndarray | None:
    """The (n, 2) bounds of a coordinate (CF `bounds`, or <coord>_bnds), each row
    sorted; None when the file has none."""
    bname = getattr(var, "bounds", None) or f"{var.name}_bnds"
    if bname not in ds.variables:
        return None
    b = _as_float(ds[bname])
    if b.shape != (n, 2):
        raise ValidationError(f"{path}: {bname} has shape {b.shape}, expected ({n}, 2)")
    return np.sort(b, axis=1)


def _edges(rows: np.ndarray, centres: np.ndarray, path: str, what: str) -> np.ndarray:
    """n + 1 edges from bounds rows in increasing order, checked against the centres."""
    if (np.max(np.abs(rows[1:, 0] - rows[:-1, 1])) > grid.COORD_TOL_DEG
            or np.any(centres < rows[:, 0] - grid.COORD_TOL_DEG)
            or np.any(centres > rows[:, 1] + grid.COORD_TOL_DEG)):
        raise ValidationError(f"{path}: {what} bounds are not contiguous cells around the "
                              f"{what} centres")
    return np.concatenate([rows[:, 0], rows[-1:, 1]])


class _Layout:
    """Where the grid is in the file, and how to turn it south-to-north, east from 0."""

    def __init__(self, ds, path: str):
        self.lat_name = _coordinate(ds, path, LAT_NAMES, LAT_UNITS, "latitude")
        self.lon_name = _coordinate(ds, path, LON_NAMES, LON_UNITS, "longitude")
        latv, lonv = ds[self.lat_name], ds[self.lon_name]
        self.lat_dim, self.lon_dim = latv.dimensions[0], lonv.dimensions[0]
        lat, lon = _as_float(latv), _as_float(lonv)
        if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
            raise ValidationError(f"{path}: lat or lon has non-finite values")
        step = np.diff(lat)
        if lat.size < 2 or not (np.all(step > 0) or np.all(step < 0)):
            raise ValidationError(f"{path}: lat must be strictly monotonic inside (-90, 90)")
        self.flip = lat[0] > lat[-1]
        lat_rows = _bounds_rows(ds, latv, lat.size, path)
        lon_rows = _bounds_rows(ds, lonv, lon.size, path)
        if self.flip:
            lat = lat[::-1]
            lat_rows = None if lat_rows is None else lat_rows[::-1]
        lat_e = None if lat_rows is None else _edges(lat_rows, lat, path, "lat")
        wrapped = np.mod(lon, 360.0)
        self.order = np.argsort(wrapped, kind="stable")
        lon_e = None
        if lon_rows is not None:
            rows = (lon_rows + (wrapped - lon)[:, None])[self.order]   # shifted by 360s
            lon_e = _edges(rows, wrapped[self.order], path, "lon")
        lon = wrapped[self.order]
        if lat_e is None:
            lat_e, kind = grid.latitude_bounds(lat, path)
        else:
            kind = "regular" if (np.max(np.abs(lat_e - grid.regular_bounds(lat.size, -90, 90)))
                                 <= grid.COORD_TOL_DEG) else "irregular latitudes (bounds given)"
            if abs(lat_e[0] + 90.0) > grid.COORD_TOL_DEG or abs(lat_e[-1] - 90.0) > grid.COORD_TOL_DEG:
                raise ValidationError(f"{path}: lat bounds span {lat_e[0]:g} .. {lat_e[-1]:g}, "
                                      f"not the globe (-90 .. 90)")
        if lon_e is None:
            lon_e = grid.longitude_bounds(lon, path)
        elif abs(lon_e[-1] - lon_e[0] - 360.0) > grid.COORD_TOL_DEG:
            raise ValidationError(f"{path}: lon bounds span {lon_e[-1] - lon_e[0]:g} degrees, "
                                  f"not the globe")
        if np.any(np.diff(lat_e) <= 0) or np.any(np.diff(lon_e) <= 0):
            raise ValidationError(f"{path}: cell bounds must increase")
        self.lat, self.lon, self.lat_edges, self.lon_edges = lat, lon, lat_e, lon_e
        self.kind = f"{kind} {lat.size}x{lon.size}"

    def orient(self, values: np.ndarray) -> np.ndarray:
        """(..., lat, lon) as the file stores it -> south to north, east from 0."""
        if self.flip:
            values = values[..., ::-1, :]
        return values[..., self.order]


def _grid_values(var, lay: _Layout, time_dim: str | None, path: str, label: str,
                 with_time: bool) -> np.ndarray:
    """A (time, lat, lon) or (lat, lon) field, singleton levels dropped, oriented."""
    dims = var.dimensions
    want = f"(time, {lay.lat_dim}, {lay.lon_dim})" if with_time else f"({lay.lat_dim}, {lay.lon_dim})"
    if dims[-2:] != (lay.lat_dim, lay.lon_dim):
        raise ValidationError(f"{path}: {label} has dimensions {dims}, expected {want}")
    lead = [(d, n) for d, n in zip(dims[:-2], var.shape[:-2])]
    extra = [(d, n) for d, n in lead if d != time_dim and n != 1]
    if extra:
        raise ValidationError(f"{path}: {label} has dimension {extra[0][0]} of size "
                              f"{extra[0][1]} besides time and the grid; select one level "
                              f"first (e.g. cdo sellevidx,1)")
    values = _as_float(var)
    nt = [n for d, n in lead if d == time_dim]
    values = values.reshape(nt + list(values.shape[-2:]))
    return lay.orient(values)


def _read_open(path: str, ds, names: dict[str, str], time_days: float | None) -> FieldFile:
    attrs = _attrs(ds)
    nonfinite: list[str] = []
    lay = _Layout(ds, path)
    radius = float(attrs.get("radius", RADIUS))
    area = grid.exact_cell_areas(lay.lat_edges, lay.lon_edges, radius)

    if "cell_area" in ds.variables:
        stored = ds["cell_area"]
        if stored.dimensions != (lay.lat_dim, lay.lon_dim):
            raise ValidationError(f"{path}: cell_area has dimensions {stored.dimensions}, "
                                  f"expected ({lay.lat_dim!r}, {lay.lon_dim!r})")
        stored = lay.orient(_as_float(stored))
        if not np.all(np.isfinite(stored)):
            raise ValidationError(f"{path}: cell_area has non-finite values")
        rel = np.max(np.abs(stored - area) / area)
        if rel > CELL_AREA_RTOL:
            j = int(np.unravel_index(np.argmax(np.abs(stored - area) / area), area.shape)[0])
            raise ValidationError(
                f"{path}: cell_area differs from the exact spherical area (radius {radius:g} m) "
                f"by {rel:.3g} relative (row lat={lay.lat[j]:g})")

    time_dim = None
    if "time" in ds.variables:
        tv = ds["time"]
        if tv.ndim != 1:
            raise ValidationError(f"{path}: time must have one dimension")
        time_dim = tv.dimensions[0]
        units = str(getattr(tv, "units", "seconds"))
        time = _as_float(tv) * _seconds_per_unit(units, path)
        if not np.all(np.isfinite(time)):
            raise ValidationError(f"{path}: time has non-finite values")
        if time.size and np.any(np.diff(time) <= 0):
            raise ValidationError(f"{path}: time is not strictly increasing")
    elif time_days is not None:
        time = np.array([float(time_days) * DAY])
    else:
        raise ValidationError(f"{path}: no time coordinate; give --time-days D, the day of "
                              f"its fields")
    days = time / DAY
    if "days" in ds.variables:
        stored_days = _as_float(ds["days"])
        if stored_days.shape != time.shape or (
                time.size and np.max(np.abs(stored_days - days)) > DAYS_TOL * max(1.0, days.max())):
            raise ValidationError(f"{path}: variable days is not time / 86400")

    fields = {}
    hs = None
    used = {lay.lat_name, lay.lon_name, "time", "cell_area", "days"}
    for key in FIELD_KEYS:
        name = names.get(key, key)
        if name not in ds.variables:
            if key in names:
                raise ValidationError(f"{path}: no variable '{name}' (--var {key}={name})")
            continue
        used.add(name)
        label = name if name == key else f"{name} (as {key})"
        var = ds[name]
        if key == "hs":
            values = _grid_values(var, lay, time_dim, path, label, with_time=False)
            if values.ndim == 3:  # constant in time by the contract: keep the first
                if values.shape[0] < 1 or np.any(np.abs(values - values[:1]) > 0):
                    raise ValidationError(f"{path}: hs varies in time")
                values = values[0]
            hs = values
            note = _nonfinite_note("hs", hs, None)
        else:
            values = _grid_values(var, lay, time_dim, path, label, with_time=True)
            if values.ndim == 2:
                if time.size != 1:
                    raise ValidationError(f"{path}: {label} has no time dimension")
                values = values[None]
            if values.shape[0] != time.size:
                raise ValidationError(f"{path}: {label} has {values.shape[0]} times, time has "
                                      f"{time.size}")
            fields[key] = values
            note = _nonfinite_note(key, values, days)
        if note:
            nonfinite.append(note)

    # Any other numeric variable of the root group is scanned too ("anywhere").
    for name, var in ds.variables.items():
        if name in used or name.endswith("_bnds") or name == getattr(ds[lay.lat_name], "bounds", "") \
                or name == getattr(ds[lay.lon_name], "bounds", ""):
            continue
        if var.dimensions and var.dtype.kind in "fiu":
            note = _nonfinite_note(name, _as_float(var), None)
            if note:
                nonfinite.append(note)

    groups = _read_group(ds, "", nonfinite)
    if time.size == 0 and fields:
        raise ValidationError(f"{path}: no output times")
    return FieldFile(path=path, attrs=attrs, time=time, days=days, lat=lay.lat, lon=lay.lon,
                     area=area, fields=fields, hs=hs, groups=groups, nonfinite=nonfinite,
                     lat_edges=lay.lat_edges, lon_edges=lay.lon_edges, grid=lay.kind,
                     timeless="time" not in ds.variables)


def on_same_grid(a: FieldFile, b: FieldFile) -> bool:
    return (a.lat.shape == b.lat.shape and a.lon.shape == b.lon.shape
            and np.max(np.abs(a.lat_edges - b.lat_edges)) <= grid.COORD_TOL_DEG
            and np.max(np.abs(a.lon_edges - b.lon_edges)) <= grid.COORD_TOL_DEG)


def remapped(f: FieldFile, to: FieldFile) -> FieldFile:
    """f's fields on to's grid by the first-order conservative remap (remap.py)."""
    r = remap.Remap(f.lat_edges, f.lon_edges, to.lat_edges, to.lon_edges)
    return dataclasses.replace(
        f, lat=to.lat, lon=to.lon, area=to.area, lat_edges=to.lat_edges,
        lon_edges=to.lon_edges, grid=f"{to.grid} (remapped from {f.grid})",
        fields={k: r(v) for k, v in f.fields.items()},
        hs=None if f.hs is None else r(f.hs))


def same_grid(a: FieldFile, b: FieldFile) -> None:
    """Raise unless a and b are on the same lat-lon grid."""
    if a.lat.shape != b.lat.shape or a.lon.shape != b.lon.shape:
        raise ValidationError(
            f"grid mismatch: {a.path} is {a.lat.size}x{a.lon.size}, "
            f"{b.path} is {b.lat.size}x{b.lon.size}")
    if (np.max(np.abs(a.lat - b.lat)) > grid.COORD_TOL_DEG
            or np.max(np.abs(a.lon - b.lon)) > grid.COORD_TOL_DEG):
        raise ValidationError(f"grid mismatch: {a.path} and {b.path} have different coordinates")
