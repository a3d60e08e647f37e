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
another's grid (remap.py), the scorer's fallback when the reference cannot
be evaluated at a model's own points.

Besides lon-lat grids (a pole row included: half-cells at the poles), a
cell list: lat(cell), lon(cell) over one dimension (CF auxiliary
coordinates), weighted by its cell_measures areas or vertex bounds. Units
are converted to the contract's (units.py), times decoded with their date
and calendar from the case's start (times.py), and a height is a depth (h)
or a free surface (surface) by --var or its CF standard name.

Non-finite values are *not* an input error: they are recorded (in
FieldFile.nonfinite, for every variable of the root group and of every
group, e.g. particles and diagnostics) so that the run is scored and fails
loudly. Fill values (masked data) count as non-finite.
"""

from __future__ import annotations

import dataclasses
import os
import re
from dataclasses import dataclass, field

import numpy as np

from ..constants import DAY, RADIUS
from ..errors import ValidationError
from . import grid, remap, times, units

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
    cells: bool = False               # a cell list: lat, lon, area (ncells,), fields (nt, ncells)
    notes: list[str] = field(default_factory=list)   # what the reader did (units, areas, time)

    @property
    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """(lat, lon) [deg] of every value, each of the shape of area."""
        if self.cells:
            return self.lat, self.lon
        return np.broadcast_to(self.lat[:, None], self.area.shape), \
            np.broadcast_to(self.lon[None, :], self.area.shape)

    @property
    def height_role(self) -> str | None:
        """'surface' when the file gives the free surface, 'h' a depth, None neither."""
        return "surface" if "surface" in self.fields else ("h" if "h" in self.fields else None)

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
# The contract's names and the --var option: which file variable holds each.
# h is the fluid depth, surface the free-surface height h + hs (Williamson's
# h), hs the bottom topography.
FIELD_KEYS = ("h", "surface", *GRID_FIELDS[1:], "hs")
# What each quantity measures, for its units (units.py).
KINDS = {"h": "length", "surface": "length", "hs": "length", "u": "speed", "v": "speed",
         "zeta": "rate"}
# CF standard names (CF standard name table) that say what a height is. A
# fluid depth: the distance from the free surface down to the bottom. A free
# surface: the height of the fluid's top above the datum the topography is
# measured from (geopotential_height is a shallow-water atmosphere's h + hs:
# the free surface's geopotential over g).
DEPTH_STANDARD_NAMES = {"sea_floor_depth_below_sea_surface", "depth_below_sea_surface",
                        "lwe_thickness_of_atmosphere_mass_content_of_water"}
SURFACE_STANDARD_NAMES = {"sea_surface_height_above_geoid", "sea_surface_height_above_mean_sea_level",
                          "sea_surface_height_above_reference_ellipsoid",
                          "sea_surface_height_above_geopotential_datum", "geopotential_height",
                          "height_above_geoid"}
STANDARD_NAMES = {"u": {"eastward_wind", "eastward_sea_water_velocity"},
                  "v": {"northward_wind", "northward_sea_water_velocity"},
                  "zeta": {"atmosphere_relative_vorticity", "ocean_relative_vorticity"},
                  "hs": {"surface_altitude"}, "h": DEPTH_STANDARD_NAMES,
                  "surface": SURFACE_STANDARD_NAMES}
# Names of a cell list's area variable when no cell_measures names it.
AREA_NAMES = ("cell_area", "area", "areaCell")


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
    if "h" in out and "surface" in out:
        raise ValidationError(f"--var {text!r}: give the depth h or the free surface surface, "
                              f"not both")
    return out


def read(path: str | os.PathLike, names: dict[str, str] | None = None,
         time_days: float | None = None, start_date: str | None = None) -> FieldFile:
    """Read and check one field or run file; raises ValidationError.

    names maps the contract's field names (h, surface, u, v, zeta, hs) to
    the file's (another model's output): when given, only the variables it
    names and the unambiguous u, v, zeta are read, never a topography it
    does not name. time_days is the day of a file without a time coordinate
    (one field per variable); start_date the date of the case's t = 0
    (times.py)."""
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
        return _read_open(path, ds, names, time_days, start_date)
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


def _area_variable(ds, path: str, dims: tuple) -> str | None:
    """The variable CF `cell_measures = "area: NAME"` of a field names (else
    cell_area, or another AREA_NAMES with the grid's dimensions)."""
    for var in ds.variables.values():
        text = str(getattr(var, "cell_measures", ""))
        m = re.search(r"area:\s*(\S+)", text)
        if m:
            name = m.group(1)
            if name not in ds.variables:
                raise ValidationError(f"{path}: {var.name} has cell_measures 'area: {name}' and "
                                      f"there is no variable {name}")
            return name
    for name in AREA_NAMES:
        if name in ds.variables and ds[name].dimensions == dims:
            return name
    return None


class _Layout:
    """Where a lon-lat grid is in the file, and how to turn it south-to-north, east from 0."""

    cells = False

    def __init__(self, ds, path: str, lat_name: str, lon_name: str):
        self.lat_name, self.lon_name = lat_name, lon_name
        latv, lonv = ds[self.lat_name], ds[self.lon_name]
        self.lat_dim, self.lon_dim = latv.dimensions[0], lonv.dimensions[0]
        self.dims = (self.lat_dim, self.lon_dim)
        lat, lon = _as_float(latv), _as_float(lonv)
        if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
            raise ValidationError(f"{path}: lat or lon has non-finite values")
        step = np.diff(lat)
        if lat.size < 2 or not (np.all(step > 0) or np.all(step < 0)):
            raise ValidationError(f"{path}: lat must be strictly monotonic within [-90, 90]")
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
        self.bounds_given = lat_e is not None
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

    def areas(self, ds, path: str, radius: float) -> tuple[np.ndarray, str | None]:
        """The exact cell areas from the edges, checked against the file's
        area variable (cell_measures) when it has one; without bounds the
        file's areas are the model's own and are used (a note says so) where
        they differ from the areas of the edges worked out from the centres."""
        area = grid.exact_cell_areas(self.lat_edges, self.lon_edges, radius)
        name = _area_variable(ds, path, self.dims)
        if name is None:
            return area, None
        stored = ds[name]
        if stored.dimensions != self.dims:
            raise ValidationError(f"{path}: {name} has dimensions {stored.dimensions}, "
                                  f"expected {self.dims!r}")
        stored = self.orient(_as_float(stored))
        if not np.all(np.isfinite(stored)) or np.any(stored <= 0):
            raise ValidationError(f"{path}: {name} has non-finite or non-positive values")
        rel = np.max(np.abs(stored - area) / area)
        if rel <= CELL_AREA_RTOL:
            return area, None
        if not self.bounds_given:
            return stored, (f"{path}: the cell areas are the file's {name} (they differ from the "
                            f"areas of the cells worked out from the centres by {rel:.3g})")
        j = int(np.unravel_index(np.argmax(np.abs(stored - area) / area), area.shape)[0])
        raise ValidationError(
            f"{path}: {name} differs from the exact spherical area (radius {radius:g} m) "
            f"of the cells its bounds give by {rel:.3g} relative (row lat={self.lat[j]:g})")


class _CellLayout:
    """An unstructured cell list (MPAS, ICON, a cubed sphere written as cells):
    CF auxiliary coordinates lat(cell), lon(cell) over one dimension, the
    areas from cell_measures (or cell_area), else from the vertex bounds."""

    cells = True
    flip = False
    lat_edges = lon_edges = None
    bounds_given = False

    def __init__(self, ds, path: str, lat_name: str, lon_name: str):
        self.lat_name, self.lon_name = lat_name, lon_name
        latv, lonv = ds[lat_name], ds[lon_name]
        self.cell_dim = latv.dimensions[0]
        self.dims = (self.cell_dim,)
        lat, lon = _as_float(latv), _as_float(lonv)
        if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))) or np.any(np.abs(lat) > 90.0):
            raise ValidationError(f"{path}: lat or lon of the cells are not finite latitudes in "
                                  f"[-90, 90] and longitudes")
        self.lat, self.lon = lat, np.mod(lon, 360.0)
        self.kind = f"cell list {lat.size}"
        self.latv, self.lonv = latv, lonv

    def orient(self, values: np.ndarray) -> np.ndarray:
        return values

    def areas(self, ds, path: str, radius: float) -> tuple[np.ndarray, str | None]:
        name = _area_variable(ds, path, self.dims)
        if name is not None:
            stored = ds[name]
            if stored.dimensions != self.dims:
                raise ValidationError(f"{path}: {name} has dimensions {stored.dimensions}, "
                                      f"expected ({self.cell_dim!r},)")
            a = _as_float(stored)
            if not np.all(np.isfinite(a)) or np.any(a <= 0):
                raise ValidationError(f"{path}: {name} has non-finite or non-positive values")
            return a, f"{path}: a cell list of {a.size} cells, weighted by its {name}"
        bl, bo = getattr(self.latv, "bounds", None), getattr(self.lonv, "bounds", None)
        if bl and bo and bl in ds.variables and bo in ds.variables:
            vl, vo = _as_float(ds[bl]), _as_float(ds[bo])
            if vl.shape != vo.shape or vl.ndim != 2 or vl.shape[0] != self.lat.size or vl.shape[1] < 3:
                raise ValidationError(f"{path}: {bl} and {bo} are not (cell, vertices) bounds "
                                      f"of the {self.lat.size} cells")
            a = grid.polygon_areas(vl, vo, radius)
            return a, (f"{path}: a cell list of {a.size} cells, weighted by the spherical areas of "
                       f"its vertex bounds {bl}, {bo}")
        raise ValidationError(f"{path}: a cell list (lat and lon over one dimension "
                              f"{self.cell_dim}) needs its cell areas: CF cell_measures "
                              f"'area: NAME' on the fields, a variable cell_area({self.cell_dim}), "
                              f"or vertex bounds on lat and lon")


def _layout(ds, path: str):
    lat_name = _coordinate(ds, path, LAT_NAMES, LAT_UNITS, "latitude")
    lon_name = _coordinate(ds, path, LON_NAMES, LON_UNITS, "longitude")
    if ds[lat_name].dimensions == ds[lon_name].dimensions:
        return _CellLayout(ds, path, lat_name, lon_name)
    return _Layout(ds, path, lat_name, lon_name)


def _values(var, lay, time_dim: str | None, path: str, label: str, with_time: bool) -> np.ndarray:
    """A (time, lat, lon) / (time, cell) field or its (lat, lon) / (cell) form,
    singleton levels dropped, oriented."""
    dims = var.dimensions
    k = len(lay.dims)
    space = "(" + ", ".join(lay.dims) + ")"
    want = f"(time, {space[1:]}" if with_time else space
    if dims[-k:] != lay.dims:
        raise ValidationError(f"{path}: {label} has dimensions {dims}, expected {want}")
    lead = [(d, n) for d, n in zip(dims[:-k], var.shape[:-k])]
    extra = [(d, n) for d, n in lead if d != time_dim and n != 1]
    if extra:
        raise ValidationError(f"{path}: {label} has dimension {extra[0][0]} of size "
                              f"{extra[0][1]} besides time and the grid; select one level "
                              f"first (e.g. cdo sellevidx,1)")
    values = _as_float(var)
    nt = [n for d, n in lead if d == time_dim]
    values = values.reshape(nt + list(values.shape[-k:]))
    return lay.orient(values)


def _time(ds, path: str, time_days: float | None, start_date: str | None, notes: list[str]):
    """(seconds since start, time dimension or None)."""
    if "time" in ds.variables:
        tv = ds["time"]
        if tv.ndim != 1:
            raise ValidationError(f"{path}: time must have one dimension")
        raw = _as_float(tv)
        if not np.all(np.isfinite(raw)):
            raise ValidationError(f"{path}: time has non-finite values")
        time, note = times.seconds_since_start(raw, str(getattr(tv, "units", "seconds")),
                                               getattr(tv, "calendar", None), path, start_date)
        if note:
            notes.append(note)
        if time.size and np.any(np.diff(time) <= 0):
            raise ValidationError(f"{path}: time is not strictly increasing")
        return time, tv.dimensions[0]
    if time_days is not None:
        return np.array([float(time_days) * DAY]), None
    raise ValidationError(f"{path}: no time coordinate; give --time-days D, the day of "
                          f"its fields")


def _find(ds, key: str, names: dict[str, str] | None, lay) -> str | None:
    """The file's variable for a quantity: the one --var names; else the
    contract's name; else one on the grid with the quantity's standard name.
    The contract's h is the depth unless its standard name is a free
    surface's. A file with both a depth and a surface by standard name only
    is read for its surface (nothing to add). hs is never taken unnamed
    when --var names anything: no variable the user did not name is added."""
    if names and key in names:
        return names[key]

    def by_standard_name(k):
        for name, v in ds.variables.items():
            if set(lay.dims) <= set(v.dimensions) and \
                    str(getattr(v, "standard_name", "")) in STANDARD_NAMES[k]:
                return name
        return None

    if key == "hs":
        if names:
            return None
        return "hs" if "hs" in ds.variables else by_standard_name("hs")
    if key in ("h", "surface"):
        if names and ("h" in names or "surface" in names):
            return None
        if "h" in ds.variables:
            is_surface = str(getattr(ds["h"], "standard_name", "")) in SURFACE_STANDARD_NAMES
            return "h" if (key == "surface") == is_surface else None
        surface = by_standard_name("surface")
        if key == "surface":
            return surface
        return None if surface else by_standard_name("h")
    return key if key in ds.variables else by_standard_name(key)


def _read_open(path: str, ds, names: dict[str, str] | None, time_days: float | None,
               start_date: str | None) -> FieldFile:
    attrs = _attrs(ds)
    nonfinite: list[str] = []
    notes: list[str] = []
    lay = _layout(ds, path)
    radius = float(attrs.get("radius", RADIUS))
    area, note = lay.areas(ds, path, radius)
    if note:
        notes.append(note)
    time, time_dim = _time(ds, path, time_days, start_date, notes)
    days = time / DAY
    if "days" in ds.variables and str(getattr(ds["days"], "units", "days")).strip() == "days":
        stored_days = _as_float(ds["days"])
        if stored_days.shape != time.shape or (
                time.size and np.max(np.abs(stored_days - days)) > DAYS_TOL * max(1.0, days.max())):
            raise ValidationError(f"{path}: variable days is not time / 86400")

    fields = {}
    hs = None
    used = {lay.lat_name, lay.lon_name, "time", "days"}
    area_name = _area_variable(ds, path, lay.dims)
    if area_name:
        used.add(area_name)
    for key in FIELD_KEYS:
        name = _find(ds, key, names, lay)
        if name is None:
            continue
        if name not in ds.variables:
            if names and key in names:
                raise ValidationError(f"{path}: no variable '{name}' (--var {key}={name})")
            continue
        var = ds[name]
        sn = str(getattr(var, "standard_name", ""))
        if key == "h" and sn in SURFACE_STANDARD_NAMES:
            raise ValidationError(f"{path}: {name} has standard_name {sn}, a free surface, not a "
                                  f"depth: give --var surface={name}")
        if key == "surface" and sn in DEPTH_STANDARD_NAMES:
            raise ValidationError(f"{path}: {name} has standard_name {sn}, a fluid depth, not a "
                                  f"free surface: give --var h={name}")
        used.add(name)
        label = name if name == key else f"{name} (as {key})"
        if key == "hs":
            values = _values(var, lay, time_dim, path, label, with_time=False)
            if values.ndim == len(lay.dims) + 1:  # constant in time by the contract: keep the first
                if values.shape[0] < 1 or np.any(np.abs(values - values[:1]) > 0):
                    raise ValidationError(f"{path}: hs varies in time")
                values = values[0]
        else:
            values = _values(var, lay, time_dim, path, label, with_time=True)
            if values.ndim == len(lay.dims):
                if time.size != 1:
                    raise ValidationError(f"{path}: {label} has no time dimension")
                values = values[None]
            if values.shape[0] != time.size:
                raise ValidationError(f"{path}: {label} has {values.shape[0]} times, time has "
                                      f"{time.size}")
        values, note = units.convert(values, getattr(var, "units", None), KINDS[key], f"{path}: {label}")
        if note:
            notes.append(note)
        if key == "hs":
            hs = values
            note = _nonfinite_note("hs", hs, None)
        else:
            fields[key] = values
            note = _nonfinite_note(key, values, days)
        if note:
            nonfinite.append(note)
    if names and "hs" not in names and any(
            str(getattr(v, "standard_name", "")) == "surface_altitude" or n == "hs"
            for n, v in ds.variables.items() if n not in used):
        notes.append(f"{path}: its topography variable is not read (--var names no hs): "
                     f"nothing is added to the height named")

    # Any other numeric variable of the root group is scanned too ("anywhere").
    bounds = {getattr(ds[lay.lat_name], "bounds", ""), getattr(ds[lay.lon_name], "bounds", "")}
    for name, var in ds.variables.items():
        if name in used or name.endswith("_bnds") or name in bounds:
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
                     timeless="time" not in ds.variables, cells=lay.cells, notes=notes)


def on_same_grid(a: FieldFile, b: FieldFile) -> bool:
    if a.cells or b.cells:
        return (a.cells and b.cells and a.lat.shape == b.lat.shape
                and np.max(np.abs(a.lat - b.lat)) <= grid.COORD_TOL_DEG
                and np.max(np.abs(np.mod(a.lon - b.lon + 180.0, 360.0) - 180.0)) <= grid.COORD_TOL_DEG)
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
    if a.cells or b.cells:
        if not on_same_grid(a, b):
            raise ValidationError(f"grid mismatch: {a.path} is a {a.grid}, {b.path} a {b.grid}")
        return
    if a.lat.shape != b.lat.shape or a.lon.shape != b.lon.shape:
        raise ValidationError(
            f"grid mismatch: {a.path} is {a.lat.size}x{a.lon.size}, "
            f"{b.path} is {b.lat.size}x{b.lon.size}")
    if (np.max(np.abs(a.lat - b.lat)) > grid.COORD_TOL_DEG
            or np.max(np.abs(a.lon - b.lon)) > grid.COORD_TOL_DEG):
        raise ValidationError(f"grid mismatch: {a.path} and {b.path} have different coordinates")
