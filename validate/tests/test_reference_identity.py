"""Which reference, at which day (issue 37, defects 5 and 13).

Defect 13: the stored-reference lookup matched case, alpha and perturbed only,
so W2's default variant (alpha = 0) and its "u0 doubled" variant (also
alpha = 0) were ambiguous and a default run could not find its reference
without --reference. It now matches the variant's name and the case's
parameters exactly and refuses a real ambiguity with what each file is.

Defect 5: a file whose time is "seconds since 2000-01-04" (not the case's
start, the contract's 2000-01-01) is scored at its true day or refused;
the lookup decodes the reference's times the same way.
"""

from __future__ import annotations

import json
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from sphsw_validate.__main__ import main
from sphsw_validate.errors import ValidationError
from sphsw_validate.files import reference

from . import synthetic as syn


def w2(path, days, err=0.0, attrs=None, run=False, units=None, values=None):
    th, _ = syn.lat_lon_mesh(3.0)
    shape = (len(days),) + th.shape
    fl = {"h": np.broadcast_to(1000 + 200 * np.cos(th) ** 2 * (1 + err * np.sin(th)),
                               shape).copy(),
          "u": np.broadcast_to(20 * np.cos(th), shape).copy(), "v": np.zeros(shape)}
    a = syn.run_attrs(case="W2", alpha=0.0, resolution="N642", run_days=max(days), completed=1) \
        if run else {"case": "W2", "alpha": 0.0, "method": "analytic"}
    a.update(attrs or {})
    syn.write(path, days, fl, attrs=a, degrees=3.0, write_days=units is None,
              diag=syn.diagnostics(days=max(days), h_min=1000, h_max=1200) if run else None)
    if units is not None:
        with netCDF4.Dataset(path, "a") as d:
            d["time"].units = units
            d["time"][:] = values
    return path


def test_default_variant_finds_its_reference_beside_u0_doubled(tmp_path):
    refs = tmp_path / "refs"
    refs.mkdir()
    a0 = w2(refs / "W2_alpha0.nc", [1.0], attrs={"u0": 38.61068276698372})
    u0 = w2(refs / "W2_u0_doubled.nc", [1.0], attrs={"variant": "u0 doubled",
                                                     "u0": 77.2213655339674})
    run = {"case": "W2", "alpha": 0.0, "u0": 38.6106827669837}
    # before: "several references for W2 alpha=0.0 ...: W2_alpha0.nc, W2_u0_doubled.nc"
    assert reference.find(run, refs, run_days=[1.0]) == a0
    assert reference.find({**run, "variant": "u0 doubled", "u0": 77.22136553396744}, refs,
                          run_days=[1.0]) == u0
    # parameters compared exactly (to rounding) when named: another u0 is no match
    with pytest.raises(ValidationError, match="no reference for W2"):
        reference.find({**run, "u0": 40.0}, refs, run_days=[1.0], parameters=["u0", "gh0"])
    # a real ambiguity: refused, saying what each file is
    w2(refs / "W2_copy.nc", [1.0], attrs={"u0": 38.61068276698372})
    with pytest.raises(ValidationError, match=r"several references for W2 alpha=0.0 \(default "
                                              r"variant\).*W2_alpha0.nc \(alpha=0.0 the default "
                                              r"variant\)"):
        reference.find(run, refs, run_days=[1.0])


def score(capsys, *args):
    rc = main(["score", *map(str, args)])
    out, err = capsys.readouterr()
    return rc, json.loads(out) if out else None, err


def test_time_since_another_date_is_scored_at_its_day_or_refused(tmp_path, capsys):
    ref = w2(tmp_path / "ref.nc", [1.0, 4.0])
    # the reference's own numbers (86400 s) counted from 2000-01-04: day 4, not day 1
    run = w2(tmp_path / "run.nc", [1.0], err=1e-3, run=True,
             units="seconds since 2000-01-04 00:00:00", values=[86400.0])
    rc, s, err = score(capsys, run, "--reference", ref)
    assert rc in (0, 1) and s["time_days"] == pytest.approx(4.0, abs=1e-12), (err, s)
    # the same instants as the reference's day 1 (-2 days from 2000-01-04): day 1
    run1 = w2(tmp_path / "run1.nc", [1.0], err=1e-3, run=True,
              units="seconds since 2000-01-04 00:00:00", values=[-2 * 86400.0])
    rc, s1, err = score(capsys, run1, "--reference", ref)
    assert s1["time_days"] == pytest.approx(1.0, abs=1e-12), err
    # a reference without that day: refused, never scored at another day
    ref1 = w2(tmp_path / "ref1.nc", [1.0])
    rc, s, err = score(capsys, run, "--reference", ref1)
    assert rc == 2 and s is None and "has no output at day 4" in err, err


def test_lookup_decodes_the_references_time(tmp_path):
    """A stored reference written 'days since 2000-01-02' at value 0 is day 1; the
    lookup's coverage check read it as day 0 (raw time / 86400)."""
    refs = tmp_path / "refs"
    refs.mkdir()
    good = w2(refs / "W2_a.nc", [1.0], units="days since 2000-01-02 00:00:00", values=[0.0])
    w2(refs / "W2_b.nc", [1.0], units="days since 2000-01-01 00:00:00", values=[3.0])
    assert reference._header(good)[1] == [1.0]
    assert reference.find({"case": "W2", "alpha": 0.0}, refs, run_days=[1.0]) == good


def test_the_stored_references_sums_are_their_files():
    """reference/data/SHA256SUMS lists every stored reference with its content's
    digest (regenerate_references.sh rewrites it): a stale line would make every
    score against that reference an ERROR, a missing one would leave a changed
    file unchecked."""
    from sphsw_validate.files import integrity
    data = Path(__file__).resolve().parents[2] / "reference" / "data"
    sums = integrity.read_sums(data)
    assert sorted(sums) == sorted(p.name for p in data.glob("*.nc"))
    for name, sha in sums.items():
        assert integrity.sha256_file(data / name) == sha, name
