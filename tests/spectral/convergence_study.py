#!/usr/bin/python3
"""Long verification runs of the spectral reference model (issue 5), not a
ctest: truncation and time-step convergence of W5 (day 15) and W6 (day 14),
time-step convergence of LSB (T63, day 5), and the comparison with the
STSWM peer fields. Prints markdown tables; docs/design/spectral_model.md
quotes them.

  nice -n 10 /usr/bin/python3 tests/spectral/convergence_study.py \
      --binary build-spectral/reference/spectral/sphsw-spectral --work /tmp/spectral-study \
      --scheme rk4 --highest reference/data --peers DIR_OF_STSWM_PEER_FIELDS

--scheme rk4 runs every truncation with the Lawson RK4 at its default time
step and takes T213 from the stored references (--highest DIR holding
W5_T213.nc and W6_T213.nc); --scheme si-leapfrog runs the
semi-implicit leapfrog series at the W5_DT / W6_DT steps, T213 included.

Normalised l2 as in W section 4 (validate/sphsw_validate/metrics/norms.py), area-weighted on the
1-degree grid: l2(h) of the free surface h + hs against the highest
truncation. --peers names the directory of the STSWM peer fields
(stswm_case<N>_T<T>_day<D>_1deg.nc), which the repository does not hold.
"""
import argparse
import math
import os
import subprocess
import sys
import time

import netCDF4
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validate"))
from sphsw_validate.metrics import norms  # noqa: E402  (the project's one implementation of the norms)

# Time steps per truncation: roughly dt ~ 1/T, small enough that the time
# error stays below the truncation error (the study measures it at T213).
W5_DT = {42: 900, 63: 600, 85: 450, 106: 360, 170: 225, 213: 180}
W6_DT = {42: 600, 63: 400, 85: 300, 106: 240, 170: 150, 213: 120}
PEERS = None  # --peers


SCHEME = "si-leapfrog"
HIGHEST = None
NO_NEW_RUNS = False  # --no-new-runs: tabulate only what --work already holds


def run(binary, work, case, T, days, dt, extra=(), output_days=None):
    if SCHEME == "rk4" and T == 213 and HIGHEST and case in ("W5", "W6"):
        path = os.path.join(HIGHEST, f"{case}_T213.nc")
        return path, attrs(path, ["wall_seconds"])[0]
    tag = f"{case}_T{T}_{SCHEME}_dt{dt or 'default'}_d{days:g}.nc"
    out = os.path.join(work, tag)
    if not os.path.exists(out) and NO_NEW_RUNS:
        return None
    if not os.path.exists(out):
        cmd = [binary, "run", "--case", case, "--truncation", str(T), "--days", str(days), "--scheme", SCHEME,
               "--threads", "1", "--out", out, "--quiet", *extra]
        if dt:
            cmd += ["--dt", str(dt)]
        if output_days:
            cmd += ["--output-days", ",".join(str(d) for d in output_days)]
        subprocess.run(cmd, check=True)
    with netCDF4.Dataset(out) as f:
        wall = float(f.getncattr("wall_seconds"))
    return out, wall


def surface(path, day):
    with netCDF4.Dataset(path) as f:
        k = int(np.argmin(abs(f["days"][:] - day)))
        assert abs(f["days"][k] - day) < 1e-9, (path, day)
        h = f["h"][k].astype(float)
        hs = f["hs"][:].astype(float) if "hs" in f.variables else 0.0
        return h + hs, f["u"][k].astype(float), f["v"][k].astype(float), f["cell_area"][:].astype(float)


def l2(a, b, area):
    return norms.scalar(a, b, area)["l2"]


def l2_wind(u, v, ur, vr, area):
    return norms.vector(u, v, ur, vr, area)["l2"]


def attrs(path, names):
    with netCDF4.Dataset(path) as f:
        return [float(f.getncattr(n)) for n in names]


def truncation_study(binary, work, case, day, dts, peer_day_file):
    print(f"\n### {case} day {day:g}: truncation convergence against T213\n")
    if SCHEME == "rk4":
        dts = {T: None for T in dts}
    runs = {T: run(binary, work, case, T, day, dt) for T, dt in dts.items()}
    runs = {T: r for T, r in runs.items() if r is not None}
    ref_h, ref_u, ref_v, area = surface(runs[213][0], day)
    peer = netCDF4.Dataset(os.path.join(PEERS, peer_day_file))
    peer_h = peer["h_surface"][:].astype(float)
    print("| T | dt [s] | l2(h+hs) vs T213 | l2(v) vs T213 | l2(h+hs) vs STSWM T213 | mass drift | energy drift | pot. enstrophy drift | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for T, (path, wall) in runs.items():
        h, u, v, _ = surface(path, day)
        md, ed, zd = attrs(path, ["mass_drift", "energy_drift", "potential_enstrophy_drift"])
        eh = l2(h, ref_h, area) if T != 213 else float("nan")
        ev = l2_wind(u, v, ref_u, ref_v, area) if T != 213 else float("nan")
        (dt_used,) = attrs(path, ["dt"])
        print(f"| {T} | {dt_used:g} | {eh:.3e} | {ev:.3e} | {l2(h, peer_h, area):.3e} | {md:.1e} | {ed:.2e} | {zd:.2e} | {wall:.1f} |")
    return runs


def time_study(binary, work, case, T, day, dts):
    print(f"\n### {case} T{T} day {day:g}: time-step convergence\n")
    runs = [(dt, run(binary, work, case, T, day, dt)) for dt in dts]
    if SCHEME == "rk4":
        print(f"(Lawson RK4; the last row's run is the comparison standard)\n")
    finest_h, finest_u, finest_v, area = surface(runs[-1][1][0], day)
    print("| dt [s] | l2(h+hs) vs finest dt | ratio | wall [s] |")
    print("|---|---|---|---|")
    prev = None
    for dt, (path, wall) in runs[:-1]:
        h, _, _, _ = surface(path, day)
        e = l2(h, finest_h, area)
        ratio = f"{prev / e:.2f}" if prev else ""
        print(f"| {dt} | {e:.3e} | {ratio} | {wall:.1f} |")
        prev = e
    print(f"| {runs[-1][0]} | (finest) | | {runs[-1][1][1]:.1f} |")


def time_study_both(binary, work, case, T, day, leapfrog_dts, rk4_dts):
    global SCHEME
    saved = SCHEME
    SCHEME = "rk4"
    runs = [("rk4", dt, run(binary, work, case, T, day, dt)) for dt in rk4_dts]
    SCHEME = "si-leapfrog"
    runs += [("si-leapfrog", dt, run(binary, work, case, T, day, dt)) for dt in leapfrog_dts]
    SCHEME = saved
    standard = runs[len(rk4_dts) - 1][2][0]
    ref, _, _, area = surface(standard, day)
    print(f"\n### {case} T{T} day {day:g}: time error against RK4 at dt = {rk4_dts[-1]} s\n")
    print("| scheme | dt [s] | l2(h+hs) | wall [s] |")
    print("|---|---|---|---|")
    for scheme, dt, (path, wall) in runs:
        if path == standard:
            continue
        h, _, _, _ = surface(path, day)
        print(f"| {scheme} | {dt} | {l2(h, ref, area):.2e} | {wall:.1f} |")


def lsb_exact(path):
    a, Om, g = 6.37122e6, 7.292e-5, 9.80616
    v0, k1, alpha = 2 * math.pi * a / (12 * 86400), 133681.0, math.pi / 4
    with netCDF4.Dataset(path) as f:
        lat = np.radians(f["lat"][:])[:, None]
        lon = np.radians(f["lon"][:])[None, :]
        area = f["cell_area"][:]
        t = float(f["time"][-1])
        h, u, v = f["h"][-1], f["u"][-1], f["v"][-1]
    n = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat) + 0 * lon])
    w = Om * t
    c = np.array([-math.sin(alpha) * math.cos(w), math.sin(alpha) * math.sin(w), math.cos(alpha)])
    s = v0 * np.tensordot(c, n, 1) + Om * a * n[2]
    hT = (k1 - 0.5 * s ** 2) / g
    V = v0 * np.cross(c[:, None, None] * np.ones_like(n), n, axis=0)
    east = np.array([-np.sin(lon) + 0 * lat, np.cos(lon) + 0 * lat, 0 * lat + 0 * lon])
    north = np.array([-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat) + 0 * lon])
    uT, vT = (V * east).sum(0), (V * north).sum(0)
    return l2(h, hT, area), l2_wind(u, v, uT, vT, area)


def lsb_study(binary, work):
    print("\n### LSB T63 day 5: error against the exact solution as dt halves\n")
    print("| dt [s] | l2(h) | ratio | l2(v) | ratio | wall [s] |")
    print("|---|---|---|---|---|---|")
    prev = None
    for dt in [1200, 600, 300, 150, 75]:
        path, wall = run(binary, work, "LSB", 63, 5, dt)
        eh, ev = lsb_exact(path)
        rh = f"{prev[0] / eh:.2f}" if prev else ""
        rv = f"{prev[1] / ev:.2f}" if prev else ""
        print(f"| {dt} | {eh:.3e} | {rh} | {ev:.3e} | {rv} | {wall:.2f} |")
        prev = (eh, ev)


def peer_study(work):
    print("\n### Against the STSWM peer fields (same truncation, l2 of h+hs)\n")
    print("| case | T | sphsw dt [s] | STSWM dt [s] | l2(h+hs) | l2(h+hs), mountain area excluded |")
    print("|---|---|---|---|---|---|")
    for case, day, dts, num in [("W5", 15, W5_DT, 5), ("W6", 14, W6_DT, 6)]:
        for T in [42, 85, 213]:
            path, _ = run(None, work, case, T, day, None if SCHEME == "rk4" else dts[T])
            peer = netCDF4.Dataset(os.path.join(PEERS, f"stswm_case{num}_T{T}_day{day}_1deg.nc"))
            h, _, _, area = surface(path, day)
            ph = peer["h_surface"][:].astype(float)
            lat = peer["lat"][:][:, None] + 0 * peer["lon"][:][None, :]
            lon = peer["lon"][:][None, :] + 0 * lat
            far = np.hypot(lon - 270, lat - 30) > 30
            (dt_used,) = attrs(path, ["dt"])
            print(f"| {case} | {T} | {dt_used:g} | {float(peer.getncattr('time_step_s')):g} | {l2(h, ph, area):.3e} | "
                  f"{l2(h[far], ph[far], area[far]):.3e} |")


def gal_study(binary, work):
    """Perturbed GAL: the stored T256 reference against T170 (RK4)."""
    print("\n### GAL (perturbed) convergence: T170 against the stored T256\n")
    ref = os.path.join(HIGHEST, "GAL_perturbed1_T256.nc")
    low, wall = run(binary, work, "GAL", 170, 6, None, extra=["--perturbed"], output_days=[4, 5, 6])
    print("| day | l2(h) | l2(zeta) | max abs zeta T256 [1/s] | T170 wall [s] |")
    print("|---|---|---|---|---|")
    with netCDF4.Dataset(ref) as r, netCDF4.Dataset(low) as f:
        area = r["cell_area"][:].astype(float)
        for k, day in enumerate(r["days"][:]):
            hr, hl = r["h"][k].astype(float), f["h"][k].astype(float)
            zr, zl = r["zeta"][k].astype(float), f["zeta"][k].astype(float)
            print(f"| {day:g} | {l2(hl, hr, area):.3e} | {l2(zl, zr, area):.3e} | {abs(zr).max():.3e} | {wall:.0f} |")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--binary", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--only", choices=["lsb", "w5", "w6", "time", "peers", "gal"], action="append")
    p.add_argument("--scheme", choices=["si-leapfrog", "rk4"], default="si-leapfrog")
    p.add_argument("--highest", help="directory of the stored T213 references (with --scheme rk4)")
    p.add_argument("--no-new-runs", action="store_true", help="tabulate only runs already in --work")
    p.add_argument("--peers", help="directory of the STSWM peer fields (w5, w6 and peers parts)")
    o = p.parse_args()
    global SCHEME, HIGHEST, NO_NEW_RUNS, PEERS
    SCHEME, HIGHEST, NO_NEW_RUNS, PEERS = o.scheme, o.highest, o.no_new_runs, o.peers
    os.makedirs(o.work, exist_ok=True)
    parts = o.only or ["lsb", "w5", "w6", "time", "peers"]
    if PEERS is None and {"w5", "w6", "peers"} & set(parts):
        p.error("the w5, w6 and peers parts compare with the STSWM peer fields: give --peers DIR")
    if "lsb" in parts:
        lsb_study(o.binary, o.work)
    if "w5" in parts:
        truncation_study(o.binary, o.work, "W5", 15, W5_DT, "stswm_case5_T213_day15_1deg.nc")
    if "w6" in parts:
        truncation_study(o.binary, o.work, "W6", 14, W6_DT, "stswm_case6_T213_day14_1deg.nc")
    if "time" in parts:
        # Both schemes at T85 against RK4 at 90 s (run last, the standard).
        for case, day in [("W5", 15), ("W6", 14)]:
            time_study_both(o.binary, o.work, case, 85, day, [720, 360, 180, 90], [360, 180, 90])
    if "gal" in parts:
        gal_study(o.binary, o.work)
    if "peers" in parts:
        peer_study(o.work)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
