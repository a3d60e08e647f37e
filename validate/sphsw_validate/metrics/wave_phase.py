"""The phase speed of W6's wavenumber-4 Rossby-Haurwitz wave, measured on a
field file, against the analytic angular speed of the wave.

Williamson et al. (1992, eq. 142; Haurwitz 1940) give the angular speed of
the non-divergent wave, nu = (R (3 + R) omega - 2 Omega) / ((1 + R)(2 + R))
with R = 4 and omega = 7.848e-6 1/s: 2.4634e-6 rad/s, 12.20 degrees a day
eastward. On the shallow-water sphere the wave moves a little slower; a
model's speed is judged against the reference model run on the same case
(the stored T213 file), and the analytic figure shows how far both are
from the non-divergent value.

The phase and amplitude at each output time come from the projection of h
on cos 4 lambda and sin 4 lambda over the band 20-60 degrees of each
hemisphere (area-weighted): the wave's depth signal is largest there. The
amplitude ratio against the reference is the measure that separates a
phase error (ratio ~1, phase off) from a wave that is damped or destroyed
(ratio falling), which is how the W6 study of docs/measurements/accuracy.md read the
summation scheme's error.
"""
from __future__ import annotations

import json
import math

import numpy as np

from ..constants import DAY
from ..errors import ValidationError
from ..files import fields

OMEGA_EARTH = 7.292e-5
W6_R, W6_OMEGA = 4, 7.848e-6
ANALYTIC_SPEED = (W6_R * (3 + W6_R) * W6_OMEGA - 2 * OMEGA_EARTH) / ((1 + W6_R) * (2 + W6_R))  # rad/s
BAND = (20.0, 60.0)  # degrees of latitude, both hemispheres


def wave_component(f: fields.FieldFile, k: int = W6_R) -> tuple[np.ndarray, np.ndarray]:
    """Phase [rad, of the wave's crest in longitude] and amplitude [m] of the
    zonal wavenumber-k part of h at each output time."""
    h = f.require("h")
    lat = np.abs(f.lat)
    rows = (lat >= BAND[0]) & (lat <= BAND[1])
    if not rows.any():
        raise ValidationError(f"{f.path}: no grid rows between {BAND[0]} and {BAND[1]} degrees")
    lam = np.radians(f.lon)
    w = f.area[rows]
    c = np.cos(k * lam)[None, :]
    s = np.sin(k * lam)[None, :]
    phases, amplitudes = [], []
    for t in range(h.shape[0]):
        band = h[t][rows]
        a = 2 * np.sum(w * band * c) / np.sum(w)
        b = 2 * np.sum(w * band * s) / np.sum(w)
        # h ~ A cos(k (lambda - phase)): a = A cos(k phase), b = A sin(k phase).
        phases.append(math.atan2(b, a) / k)
        amplitudes.append(math.hypot(a, b))
    return np.array(phases), np.array(amplitudes)


def _crest(phase: np.ndarray, days: np.ndarray, k: int = W6_R) -> np.ndarray:
    """The crest's longitude travelled since day 0 [rad]. A crest is known
    modulo 2 pi / k only and output days are far apart (the wave moves ~45
    degrees in 4 days), so each is put on the branch nearest the previous
    crest moved on by the analytic motion nu dt since it: right as long as a
    model drifts less than 45 degrees from the analytic motion between two
    output days (not over the whole run: a long run whose wave lags by more
    than 45 degrees in all stays on its branch; the hard tier's W6 to day 40)."""
    period = 2 * math.pi / k
    out = np.empty(len(phase))
    last, t_last = 0.0, 0.0     # the crest starts at longitude 0 at day 0
    for i, (p, t) in enumerate(zip(phase, np.asarray(days, float))):
        predicted = last + ANALYTIC_SPEED * DAY * (t - t_last)
        out[i] = p + period * np.round((predicted - p) / period)
        last, t_last = out[i], t
    return out


def _wrapped(angle: float, k: int = W6_R) -> float:
    period = 2 * math.pi / k
    return (angle + period / 2) % period - period / 2


def measure(run_path: str, reference_path: str | None = None) -> dict:
    run = fields.read(run_path)
    if run.case and run.case != "W6":
        raise ValidationError(f"{run_path} is case {run.case}; the wave phase is W6's")
    phase, amplitude = wave_component(run)
    days = run.days
    if len(days) < 1 or days[-1] <= 0:
        raise ValidationError(f"{run_path}: no output time after the start")
    # The wave's initial crest is at longitude 0 (Williamson's h has cos(4 lambda)).
    crest = _crest(phase, days)
    out = {"run": run_path, "analytic_speed_deg_per_day": math.degrees(ANALYTIC_SPEED) * DAY,
           "times": []}
    # Least-squares speed through the crests and the start (crest 0 at day 0).
    t = np.concatenate([[0.0], days])
    speed = float(np.polyfit(t, np.concatenate([[0.0], crest]), 1)[0])
    out["speed_deg_per_day"] = math.degrees(speed)
    out["speed_over_analytic"] = speed / (ANALYTIC_SPEED * DAY)
    ref = None
    if reference_path:
        ref = fields.read(reference_path)
        rphase, ramp = wave_component(ref)
        rcrest = _crest(rphase, ref.days)
        rt = np.concatenate([[0.0], ref.days])
        rspeed = float(np.polyfit(rt, np.concatenate([[0.0], rcrest]), 1)[0])
        out["reference"] = reference_path
        out["reference_speed_deg_per_day"] = math.degrees(rspeed)
    for t, d in enumerate(days):
        row = {"day": float(d), "crest_deg": math.degrees(crest[t]), "amplitude_m": float(amplitude[t])}
        if ref is not None:
            match = np.nonzero(np.abs(ref.days - d) < 1e-6)[0]
            if match.size:
                r = match[0]
                row["phase_error_deg"] = math.degrees(_wrapped(crest[t] - rcrest[r]))
                row["amplitude_ratio"] = float(amplitude[t] / ramp[r])
        out["times"].append(row)
    return out


def add_parser(sub) -> None:
    p = sub.add_parser(
        "wave-phase", help="W6: the wavenumber-4 wave's phase, speed and amplitude",
        description="Measure the phase speed and amplitude of W6's wavenumber-4 wave on a field "
                    "file (run, reference or another model's output), against the analytic "
                    "angular speed and, with --reference, against a reference file's wave at "
                    "the same days. Prints JSON.",
        epilog="Exit status: 0 measured, 2 bad input.")
    p.add_argument("run", metavar="RUN.nc")
    p.add_argument("--reference", metavar="REF.nc", help="a reference file of W6 (e.g. reference/data/W6_T213.nc)")
    p.add_argument("--indent", type=int, default=2)


def main(a) -> int:
    print(json.dumps(measure(a.run, a.reference), indent=a.indent))
    return 0
