"""Convergence tables over a resolution ladder.

The resolution attribute names the discretisation: 'N10242' is an SPH run
with N particles, 'T42' a spectral run at triangular truncation T. The
error is measured against the mean spacing dx:

    particles:  dx ~ N^(-1/2)       (N particles cover 4 pi a^2)
    spectral:   dx ~ 1 / T

The observed order between neighbouring rungs 1 (coarser) and 2 (finer) is

    p = log(e1 / e2) / log(dx1 / dx2),   i.e. log(e1/e2) / log(sqrt(N2/N1))
                                          or log(e1/e2) / log(T2/T1),

and the least-squares order is the slope of log e against log dx over the
whole ladder. A NaN order (a NaN, zero or negative error) or an
implausible one (outside [ORDER_MIN, ORDER_MAX]) fails the table.

The verdict of a table (`verdict`):
  - "round-off": fewer than two rungs have an error above ROUNDOFF, i.e. the
    method is exact here to rounding (e.g. the spectral model on W2, 7e-15):
    no order is computed from rounding noise, and the table passes;
  - with the case's expected order (catalog [thresholds] `order`), "pass"
    when the least-squares order over the rungs above round-off is at least
    expected - ORDER_SLACK, else "FAIL";
  - without one, "measured" (the order is shown, not judged), still failing
    on a NaN or implausible order.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..errors import ValidationError

# An order below -0.5 means the error grows clearly with resolution (a
# plateau at the reference's own accuracy gives orders near 0 and is
# allowed); one above 12 is beyond any method here and means the coarse
# error was spurious or the fine one accidentally tiny.
ORDER_MIN = -0.5
ORDER_MAX = 12.0

# Errors at or below this are rounding: double precision (eps 2.2e-16) over
# 1e3-1e4 time steps and a 64800-cell quadrature accumulates up to ~1e-12
# relative; the smallest discretisation error of any catalog run is ~1e-5
# (W2, N = 40962: 9.7e-5; docs/measurements/accuracy.md).
ROUNDOFF = 1e-12

# A ladder of rungs 4x apart in N (dx halved) measures the order of W2 as
# 2.0 (docs/measurements/accuracy.md: 1.61e-3, 3.87e-4, 9.65e-5, orders 2.06, 2.00). 0.5
# below the expected order still passes that scatter and fails a scheme that
# has dropped to first order.
ORDER_SLACK = 0.5

_RESOLUTION = re.compile(r"^\s*([NT])(\d+)\s*$", re.IGNORECASE)


def parse_resolution(resolution: str) -> tuple[str, int]:
    """'N10242' -> ('particles', 10242); 'T42' -> ('spectral', 42)."""
    m = _RESOLUTION.match(str(resolution))
    if not m or int(m.group(2)) <= 0:
        raise ValidationError(
            f"resolution {resolution!r} is neither N<particles> (e.g. N10242) "
            f"nor T<truncation> (e.g. T42)")
    return ("particles" if m.group(1).upper() == "N" else "spectral"), int(m.group(2))


def spacing(kind: str, n: int) -> float:
    """Mean spacing (dimensionless, up to a constant that cancels in orders)."""
    if kind == "particles":
        return n ** -0.5
    if kind == "spectral":
        return 1.0 / n
    raise ValidationError(f"unknown discretisation kind {kind!r}")


def order(e1: float, e2: float, dx1: float, dx2: float) -> float:
    """Observed order between a coarse (e1, dx1) and a fine (e2, dx2) rung; NaN if undefined."""
    if not (e1 > 0 and e2 > 0 and math.isfinite(e1) and math.isfinite(e2)):
        return math.nan
    return math.log(e1 / e2) / math.log(dx1 / dx2)


def least_squares_order(errors, spacings) -> float:
    """Slope of log(error) against log(spacing); NaN if any error is not positive and finite."""
    e = np.asarray(errors, dtype=float)
    dx = np.asarray(spacings, dtype=float)
    if e.size < 2 or not np.all(np.isfinite(e)) or not np.all(e > 0):
        return math.nan
    slope, _ = np.polyfit(np.log(dx), np.log(e), 1)
    return float(slope)


def plausible(p: float) -> bool:
    return math.isfinite(p) and ORDER_MIN <= p <= ORDER_MAX


def table(entries, measure: str = "error", expected_order: float | None = None) -> dict:
    """Convergence table from (resolution, error) pairs, any order.

    Returns {"measure", "kind", "rows": [{"resolution", "n", "spacing",
    "error", "order", "roundoff"}...] coarse to fine (order vs the previous
    row, None on the first and between rungs at round-off),
    "least_squares_order" (over the rungs above round-off), "expected_order",
    "verdict", "pass", "reasons"}.
    """
    entries = list(entries)
    if len(entries) < 2:
        raise ValidationError(f"a convergence table needs at least 2 resolutions, got {len(entries)}")
    parsed = []
    for resolution, error in entries:
        kind, n = parse_resolution(resolution)
        parsed.append((kind, n, str(resolution).strip(), float(error)))
    kinds = {p[0] for p in parsed}
    if len(kinds) != 1:
        raise ValidationError(f"a ladder mixes particle and spectral resolutions: "
                              f"{', '.join(p[2] for p in parsed)}")
    kind = kinds.pop()
    ns = [p[1] for p in parsed]
    if len(set(ns)) != len(ns):
        raise ValidationError(f"repeated resolution in the ladder: {', '.join(p[2] for p in parsed)}")
    parsed.sort(key=lambda p: p[1])  # coarse to fine

    rows, reasons = [], []
    for i, (_, n, res, err) in enumerate(parsed):
        dx = spacing(kind, n)
        at_roundoff = math.isfinite(err) and 0 <= err <= ROUNDOFF
        row = {"resolution": res, "n": n, "spacing": dx, "error": err, "order": None,
               "roundoff": at_roundoff}
        if i and not at_roundoff and not rows[-1]["roundoff"]:
            prev = rows[-1]
            p = order(prev["error"], err, prev["spacing"], dx)
            row["order"] = p
            if not plausible(p):
                reasons.append(f"{measure}: order {p:.3g} between {prev['resolution']} and {res} "
                               f"is NaN or outside [{ORDER_MIN}, {ORDER_MAX}]")
        if not (math.isfinite(err) and err >= 0) or (err == 0 and not at_roundoff):
            reasons.append(f"{measure}: error at {res} is {err!r} (must be finite and >= 0)")
        rows.append(row)
    for a, b in zip(rows[:-1], rows[1:]):
        if a["roundoff"] and not b["roundoff"]:
            reasons.append(f"{measure}: error at {a['resolution']} is at round-off "
                           f"({a['error']:.3g}) but at the finer {b['resolution']} it is not")
    above = [r for r in rows if not r["roundoff"]]
    if len(above) < 2 and not reasons:
        return {"measure": measure, "kind": kind, "rows": rows, "least_squares_order": None,
                "expected_order": expected_order, "verdict": "round-off", "pass": True,
                "reasons": [f"{measure}: errors at round-off (<= {ROUNDOFF:g}) at "
                            f"{len(rows) - len(above)} of {len(rows)} rungs: no order"]}
    ls = least_squares_order([r["error"] for r in above], [r["spacing"] for r in above])
    if not plausible(ls):
        reasons.append(f"{measure}: least-squares order {ls:.3g} is NaN or outside "
                       f"[{ORDER_MIN}, {ORDER_MAX}]")
    if expected_order is not None and not reasons and ls < expected_order - ORDER_SLACK:
        reasons.append(f"{measure}: least-squares order {ls:.2f} is below the expected "
                       f"{expected_order:g} - {ORDER_SLACK:g}")
    if reasons:
        verdict = "FAIL"
    else:
        verdict = "pass" if expected_order is not None else "measured"
    return {"measure": measure, "kind": kind, "rows": rows,
            "least_squares_order": ls, "expected_order": expected_order, "verdict": verdict,
            "pass": not reasons, "reasons": reasons}
