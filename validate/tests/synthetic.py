"""Synthetic field and run files for the tests, in the layout of
docs/user/file_contract.md and of reference/format/field_file.cpp (the C++
writer): dims time/lat/lon/bnds, time, days, lat, lon, lat_bnds, lon_bnds,
cell_area, h/u/v[/zeta] (time, lat, lon), hs (lat, lon), global
attributes, and for run files the groups particles and diagnostics.
"""

from __future__ import annotations

import numpy as np
import netCDF4

from sphsw_validate.files import grid
from sphsw_validate.constants import DAY, RADIUS


def writer_cell_area(lat_b, lon_b, radius=RADIUS):
    """cell_area as the C++ writer computes it: a^2 dlon (sin th_n - sin th_s)."""
    tb, lb = np.radians(lat_b), np.radians(lon_b)
    return radius ** 2 * np.outer(np.sin(tb[1:]) - np.sin(tb[:-1]), np.diff(lb))


def coords(degrees=1.0):
    nlat, nlon = int(round(180 / degrees)), int(round(360 / degrees))
    return (grid.regular_centres(nlat, -90.0, 90.0), grid.regular_centres(nlon, 0.0, 360.0),
            grid.regular_bounds(nlat, -90.0, 90.0), grid.regular_bounds(nlon, 0.0, 360.0))


def lat_lon_mesh(degrees=1.0):
    """(lat, lon) in radians, each (nlat, nlon)."""
    lat, lon, _, _ = coords(degrees)
    return np.meshgrid(np.radians(lat), np.radians(lon), indexing="ij")


def constant_fields(ntime, value=1000.0, u=10.0, v=5.0, degrees=1.0):
    lat, lon, _, _ = coords(degrees)
    shape = (ntime, lat.size, lon.size)
    return {"h": np.full(shape, value), "u": np.full(shape, u), "v": np.full(shape, v)}


def diagnostics(nsteps=11, days=5.0, mass=1.0, energy=2.0, enstrophy=3.0,
                lvec=(0.0, 0.0, 4.0), h_min=900.0, h_max=1100.0):
    t = np.linspace(0.0, days * DAY, nsteps)
    ones = np.ones(nsteps)
    return {"time": t, "mass": mass * ones, "energy": energy * ones,
            "enstrophy": enstrophy * ones, "angular_momentum_x": lvec[0] * ones,
            "angular_momentum_y": lvec[1] * ones, "angular_momentum_z": lvec[2] * ones,
            "h_min": h_min * ones, "h_max": h_max * ones, "cfl_max": 0.3 * ones,
            "wall_seconds": np.linspace(0.0, 12.0, nsteps)}


def write(path, days, fields, attrs=None, hs=None, diag=None, steps=None,
          particles=True, degrees=1.0, cell_area=None, lat=None, write_days=True):
    """Write a field file; diag (dict of series) makes it a run file."""
    lat_c, lon_c, lat_b, lon_b = coords(degrees)
    if lat is not None:
        lat_c = lat
    days = np.asarray(days, dtype=float)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.createDimension("time", days.size)
        ds.createDimension("lat", lat_c.size)
        ds.createDimension("lon", lon_c.size)
        ds.createDimension("bnds", 2)
        ds.createVariable("time", "f8", ("time",))[:] = days * DAY
        ds["time"].units = "seconds since 0000-01-01 00:00:00"
        if write_days:
            ds.createVariable("days", "f8", ("time",))[:] = days
        ds.createVariable("lat", "f8", ("lat",))[:] = lat_c
        ds.createVariable("lon", "f8", ("lon",))[:] = lon_c
        ds.createVariable("lat_bnds", "f8", ("lat", "bnds"))[:] = np.c_[lat_b[:-1], lat_b[1:]]
        ds.createVariable("lon_bnds", "f8", ("lon", "bnds"))[:] = np.c_[lon_b[:-1], lon_b[1:]]
        ds.createVariable("cell_area", "f8", ("lat", "lon"))[:] = (
            writer_cell_area(lat_b, lon_b) if cell_area is None else cell_area)
        for name, values in fields.items():
            ds.createVariable(name, "f8", ("time", "lat", "lon"))[:] = values
        if hs is not None:
            ds.createVariable("hs", "f8", ("lat", "lon"))[:] = hs
        base = {"Conventions": "CF-1.8", "case": "W2", "alpha": 0.0, "method": "analytic",
                "resolution": "analytic"}
        base.update(attrs or {})
        for k, v in base.items():
            ds.setncattr(k, v)
        if diag is not None:
            g = ds.createGroup("diagnostics")
            g.createDimension("step", diag["time"].size)
            for k, v in diag.items():
                g.createVariable(k, "f8", ("step",))[:] = v
            g.steps = int(steps if steps is not None else diag["time"].size - 1)
            if particles:
                p = ds.createGroup("particles")
                p.createDimension("particle", 12)
                rng = np.random.default_rng(0)
                for k in ("id", "x", "y", "z", "u", "v", "w", "h", "m"):
                    p.createVariable(k, "f8", ("time", "particle"))[:] = rng.random((days.size, 12))
    return path


def run_attrs(**extra):
    a = {"case": "W2", "alpha": 0.0, "method": "sph", "resolution": "N2562",
         "git_commit": "abc123", "git_dirty": 0, "ranks": 2, "wall_seconds": 12.5,
         "core_seconds": 25.0, "host": "test", "run_days": 5.0}
    a.update(extra)
    return a
