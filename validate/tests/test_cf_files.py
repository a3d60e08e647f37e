"""Every kind of field file opens in the tools modellers use (issue 14, item 1):
xarray with its defaults and warnings as errors, and `cdo sinfo` without a
warning. A small run (sphsw run), an analytic reference (sphsw reference), a
spectral run (sphsw-spectral run) and every committed .nc file of the
repository; and in all of them no absolute path of the machine in any
attribute, and no number stored as text.

Needs the programs (build/; tests/run_all.sh builds them first; skipped if
not built), xarray and cdo (Debian python3-xarray, cdo:
tests/install_dependencies.sh installs them). About 10 s.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

ROOT = Path(__file__).resolve().parents[2]
SPHSW = ROOT / "build" / "solver" / "sphsw"
SPECTRAL = ROOT / "build" / "reference" / "spectral" / "sphsw-spectral"
EPOCH = np.datetime64("2000-01-01T00:00:00", "ns")


# Another model's files kept as test data, unchanged as that model wrote
# them (tests/spectral/stswm/README.md): not sphsw's, so not of its contract.
FOREIGN = ("tests/spectral/stswm/",)


def committed_nc_files() -> list[Path]:
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "*.nc"], capture_output=True,
                         text=True, check=True).stdout.split()
    return [ROOT / p for p in out if not p.startswith(FOREIGN)]


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> dict[str, Path]:
    """A file of each writer, written from another folder with absolute paths
    (which must not end up in the files)."""
    if not SPHSW.exists() or not SPECTRAL.exists():
        pytest.skip(f"{SPHSW} or {SPECTRAL} not built (bash tests/build.sh builds them)")
    tmp = tmp_path_factory.mktemp("cf")
    files = {"run": tmp / "run.nc", "reference": tmp / "reference.nc", "spectral": tmp / "spectral.nc"}
    commands = [
        [str(SPHSW), "run", "--case", "W2", "--particles", "642", "--days", "0.1",
         "--output-days", "0.05,0.1", "--out", str(files["run"])],
        [str(SPHSW), "reference", "--case", "W2", "--output-days", "0,1", "--out", str(files["reference"])],
        [str(SPECTRAL), "run", "--case", "W5", "--truncation", "10", "--dt", "1800", "--days", "0.5",
         "--output-days", "0.25,0.5", "--quiet", "--out", str(files["spectral"])],
    ]
    for cmd in commands:
        p = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, " ".join(cmd) + "\n" + p.stdout + p.stderr
    return files


def all_files(written) -> list[Path]:
    return list(written.values()) + committed_nc_files()


def groups(ds, prefix=""):
    yield prefix or "/", ds
    for name, g in ds.groups.items():
        yield from groups(g, f"{prefix}/{name}")


# A machine path: a slash that starts a word, then a folder and another
# slash (/tmp/x, /work/main/...). Units ("m s-1") and formulas ("a / b")
# have no such word.
ABSOLUTE_PATH = re.compile(r"(?<![\w.~-])/[\w.+-]+/")


def test_committed_files_exist():
    files = committed_nc_files()
    # the analytic and spectral references, and the spectral rerun test file
    assert any("reference/analytic/" in str(p) for p in files)
    assert any("reference/data/" in str(p) for p in files)


def test_xarray_opens_every_file_with_defaults_and_decodes_time(written):
    xr = pytest.importorskip("xarray", reason="python3-xarray (tests/install_dependencies.sh)")
    for path in all_files(written):
        with netCDF4.Dataset(path) as raw:
            seconds = np.asarray(raw["time"][:], dtype=float)
            group_names = [name for name, _ in groups(raw) if name != "/"]
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with xr.open_dataset(path) as ds:
                assert np.issubdtype(ds["time"].dtype, np.datetime64), path
                # The nominal date is the case's t = 0: decoded time minus it
                # is the stored seconds since start (to the nanosecond of
                # datetime64[ns]; the seconds are whole or near it).
                since = (ds["time"].values - EPOCH) / np.timedelta64(1, "s")
                np.testing.assert_allclose(since, seconds, rtol=0, atol=1e-6, err_msg=str(path))
                for name in ("h", "u", "v"):
                    assert ds[name].attrs["cell_methods"] == "time: point area: point", (path, name)
                    assert ds[name].dims == ("time", "lat", "lon")
                assert ds.attrs["Conventions"] == "CF-1.8"
                for key in ("history", "references", "source", "title"):
                    assert ds.attrs.get(key), (path, key)
            for g in group_names:  # particles, diagnostics, restart of a run file
                with xr.open_dataset(path, group=g) as ds:
                    assert ds.sizes, (path, g)


def test_cdo_sinfo_reads_grid_and_dates_without_warning(written):
    cdo = shutil.which("cdo")
    if cdo is None:
        pytest.fail("cdo not installed (Debian cdo: bash tests/install_dependencies.sh)")
    for path in all_files(written):
        p = subprocess.run([cdo, "sinfo", str(path)], capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr
        text = p.stdout + p.stderr
        # cdo reads no netCDF-4 groups and says so for a run file's
        # particles, diagnostics and restart groups (which stay: issue 14);
        # it reads the root group's fields all the same. Any other warning
        # is a complaint about the file.
        with netCDF4.Dataset(path) as raw:
            n_groups = len(raw.groups)
        # (cdo's own grammar: "1 root group.", "3 root groups.")
        groups_note = ("Warning (cdfInqContents): NetCDF4 groups not supported! Found "
                       f"{n_groups} root group{'s' if n_groups != 1 else ''}.")
        if n_groups:
            assert groups_note in text, (path, text)
            text = text.replace(groups_note, "")
        assert "warning" not in text.lower(), (path, text)
        assert "points=64800 (360x180)" in text, (path, text)
        assert "RefTime =  2000-01-01 00:00:00" in text and "Calendar = standard" in text, (path, text)
        with netCDF4.Dataset(path) as raw:
            first_day = float(raw["time"][0]) / 86400.0
        stamp = np.datetime64("2000-01-01") + np.timedelta64(int(round(first_day * 86400)), "s")
        assert str(stamp).replace("T", " ") in text, (path, stamp, text)


def test_no_machine_path_and_no_number_as_text_in_any_attribute(written):
    def is_number_text(value: str) -> bool:
        words = value.split()
        try:
            [float(w) for w in words]
        except ValueError:
            return False
        return bool(words)

    for path in all_files(written):
        with netCDF4.Dataset(path) as raw:
            for where, g in groups(raw):
                owners = [("", g)] + [(name, v) for name, v in g.variables.items()]
                for owner, obj in owners:
                    for key in obj.ncattrs():
                        value = obj.getncattr(key)
                        if not isinstance(value, str):
                            continue
                        label = f"{path.relative_to(ROOT) if ROOT in path.parents else path.name}" \
                                f" {where} {owner}:{key} = {value!r}"
                        assert not ABSOLUTE_PATH.search(value), label
                        # units "1" is CF's dimensionless unit, not a number
                        assert key == "units" or not is_number_text(value), label


def test_run_file_records_portable_paths_and_per_rank_numbers(written):
    with netCDF4.Dataset(written["run"]) as ds:
        # written with absolute paths from another folder: the program,
        # under the source tree, relative to it; the output, outside it, by
        # its file name alone
        assert ds.getncattr("command_line").split()[0] == "build/solver/sphsw"
        assert "--out run.nc" in ds.getncattr("command_line")
        assert ds.getncattr("history").endswith(ds.getncattr("command_line"))
        owned = ds.getncattr("rank_owned_particles")
        assert np.asarray(owned).dtype.kind == "f" and np.asarray(owned).sum() == 642
        assert "Capecelatro" in ds.getncattr("references")
        assert "not eastward" in ds["particles"]["u"].getncattr("long_name")


def test_time_dependent_variables_are_deflated_one_chunk_per_time(written):
    # A reader of one time (ncview, cdo seltimestep, xarray isel) inflates
    # that time alone (docs/user/file_contract.md); every writer's file, groups
    # included. Each file has two output times, so a whole-variable chunk
    # (the netCDF default) would fail.
    for kind, path in written.items():
        with netCDF4.Dataset(path) as ds:
            seen = 0
            for gname, g in groups(ds):
                for name, var in g.variables.items():
                    if len(var.dimensions) < 2 or var.dimensions[0] != "time":
                        continue
                    label = f"{kind}: {gname} {name}"
                    assert var.shape[0] == 2, label
                    assert var.chunking() == [1, *var.shape[1:]], label
                    assert var.filters()["zlib"] and var.filters()["shuffle"], label
                    seen += 1
            assert seen >= 3, kind  # h, u, v at least


def test_validate_reads_new_and_old_time_units_alike(written, tmp_path):
    """Files written before the reference date (units 'seconds since
    0000-01-01 00:00:00', calendar 'none') still read, with the same times."""
    from sphsw_validate.files import fields
    old = tmp_path / "old.nc"
    shutil.copyfile(written["run"], old)
    with netCDF4.Dataset(old, "a") as ds:
        ds["time"].setncattr("units", "seconds since 0000-01-01 00:00:00")
        ds["time"].setncattr("calendar", "none")
    a, b = fields.read(written["run"]), fields.read(old)
    np.testing.assert_array_equal(a.time, b.time)
    np.testing.assert_allclose(a.days, [0.05, 0.1], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(a.days, b.days)
