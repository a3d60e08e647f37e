"""Convergence tables over a resolution ladder.

Each rung has a label and a spacing dx. The spacing comes, in the first
way that applies (spacings()):

  - from the rung's own grid (kind "grid"): the mean spacing
    dx = sqrt(sum(A) / n) of the file's n cells of areas A (its
    quadrature: bounds, Gaussian weights, pole half-cells, a cell list's
    areas), i.e. sqrt(4 pi a^2 / n) for any global grid, in km. The label
    ('2deg', 'C96', 'R2B4', 'T42', 'N10242', ...) is then a name only.
    Used when the rungs' grids differ in their number of points;
  - from the label (kinds "particles", "spectral"), when every rung is on
    one grid (sphsw, sphsw-spectral and STSWM write their output on the
    common 1-degree grid, which says nothing of their resolution): 'N10242'
    is an SPH run with N particles, 'T42' a spectral run at triangular
    truncation T, and

        particles:  dx ~ N^(-1/2)       (N particles cover 4 pi a^2)
        spectral:   dx ~ 1 / T

The observed order between neighbouring rungs 1 (coarser) and 2 (finer) is

    p = log(e1 / e2) / log(dx1 / dx2),   i.e. log(e1/e2) / log(sqrt(N2/N1))
                                          or log(e1/e2) / log(T2/T1),

(the same formula with the grids' dx), and the least-squares order is the
slope of log e against log dx over the whole ladder. A NaN order (a NaN, zero or negative error) or an
implausible one (outside [ORDER_MIN, ORDER_MAX]) fails the table.

A rung may carry the floor of its instruments (validate/sphsw_validate/metrics/
uncertainty.py: AT_REFERENCE_FACTOR times the combined uncertainty of its
l2 norm, the reference's own error plus the scoring's): an error at or
below it is "at reference accuracy", a figure the instruments cannot tell
from zero, and like round-off it enters no order. Orders are computed over
the rungs above both.

The verdict of a table (`verdict`):
  - "round-off": fewer than two rungs have an error above ROUNDOFF, i.e. the
    method is exact here to rounding (e.g. the spectral model on W2, 7e-15):
    no order is computed from rounding noise, and the table passes;
  - "at reference accuracy": fewer than two rungs above the floor (and
    round-off): no order can be measured against this reference; passes;
  - "not converging": the least-squares order over the rungs above the
    floor is below NOT_CONVERGING_FRACTION of the expected order, or below
    NOT_CONVERGING_ORDER where none is expected: the error does not fall.
    FAIL, unless the catalog marks the method's ladder of the case as
    expected to saturate ([saturates] table, with the reason): then
    "saturates" and the reason, a pass;
  - with the case's expected order (catalog [thresholds] `order`), "pass"
    when the least-squares order over the rungs above the floor is at least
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

# A ladder "does not converge" when its order is below half the expected
# one (a scheme of order 2 measured below 1 has lost its order, not
# scattered), or below 0.3 with none expected: over the 4x steps in N of
# the campaigns' ladders (dx halved) that is an error falling by less than
# 19 % per rung, which no convergent discretisation shows above its floor
# (the flat ladders of issue 32: 1.320e-3 three times, order 0.0; W5's
# spectral 1.11e-3, 1.07e-3, 0.99e-3 over T42-T85, order 0.16).
NOT_CONVERGING_FRACTION = 0.5
NOT_CONVERGING_ORDER = 0.3

_RESOLUTION = re.compile(r"^\s*([NT])(\d+)\s*$", re.IGNORECASE)


def parse_resolution(resolution: str) -> tuple[str, int]:
    """'N10242' -> ('particles', 10242); 'T42' -> ('spectral', 42)."""
    m = _RESOLUTION.match(str(resolution))
    if not m or int(m.group(2)) <= 0:
        raise ValidationError(
            f"resolution {resolution!r} is neither N<particles> (e.g. N10242) "
            f"nor T<truncation> (e.g. T42)")
    return ("particles" if m.group(1).upper() == "N" else "spectral"), int(m.group(2))


def grid_spacing(area) -> float:
    """The mean spacing [km] of a grid of cells of areas `area` [m^2]: the side of
    the mean cell, sqrt(sum(A) / n) (sqrt(4 pi a^2 / n) for a global grid)."""
    a = np.asarray(area, dtype=float)
    if a.size == 0 or not np.all(np.isfinite(a)) or not np.all(a > 0):
        raise ValidationError("a grid's spacing needs its cells' positive areas")
    return math.sqrt(float(np.sum(a)) / a.size) / 1e3


SPACING_CHOICES = ("auto", "grid", "label")


def spacings(rungs, how: str = "auto") -> dict[str, tuple[int, float]] | None:
    """How a ladder's spacing is measured: rungs are (label, points, grid spacing
    [km]) of each file. Returns {label: (points, dx)} to measure it from the grids
    (table()'s `spacings`), or None to measure it from the labels (N<particles>,
    T<truncation>).

    how: "grid" or "label" as asked; "auto": the grids when their numbers of points
    differ, the labels when every rung is on one grid (then the labels must be N...
    or T...: a common output grid does not say a model's resolution)."""
    rungs = [(str(label).strip(), int(n), float(dx)) for label, n, dx in rungs]
    if how not in SPACING_CHOICES:
        raise ValidationError(f"spacing {how!r}: one of {', '.join(SPACING_CHOICES)}")
    one_grid = len({n for _, n, _ in rungs}) == 1
    if how == "label" or (how == "auto" and one_grid):
        bad = [label for label, _, _ in rungs if not _RESOLUTION.match(label)]
        if bad:
            why = (f"every file is on one grid of {rungs[0][1]} points, which does not say "
                   f"their resolution: label them N<particles> or T<truncation>"
                   if how == "auto" else "--spacing label needs N<particles> or T<truncation>")
            raise ValidationError(f"resolution {', '.join(map(repr, bad))}: {why} "
                                  f"(or give files on their own grids)")
        return None
    return {label: (n, dx) for label, n, dx in rungs}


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


def table(entries, measure: str = "error", expected_order: float | None = None,
          saturates: str | None = None, spacings: dict | None = None) -> dict:
    """Convergence table from (resolution, error) or (resolution, error,
    floor) entries, any order; floor: the error at or below which the rung
    is at reference accuracy (None: unknown). spacings: {resolution:
    (points, dx [km])} of each rung's grid (kind "grid", any labels; see
    spacings()); None: the spacing from the N.../T... labels.

    Returns {"measure", "kind", "rows": [{"resolution", "n", "spacing",
    "error", "floor", "order", "roundoff", "at_reference_accuracy"}...]
    coarse to fine (order vs the previous row, None on the first and where
    either rung is at round-off or at reference accuracy),
    "least_squares_order" (over the rungs above both), "expected_order",
    "converging_below" (the order below which the ladder does not converge),
    "saturates", "verdict", "pass", "reasons"}.
    """
    entries = list(entries)
    if len(entries) < 2:
        raise ValidationError(f"a convergence table needs at least 2 resolutions, got {len(entries)}")
    parsed = []
    for entry in entries:
        resolution, error = str(entry[0]).strip(), entry[1]
        floor = entry[2] if len(entry) > 2 else None
        if spacings is not None:
            if resolution not in spacings:
                raise ValidationError(f"no grid spacing for the rung {resolution!r}")
            n, dx = spacings[resolution]
            kind = "grid"
        else:
            kind, n = parse_resolution(resolution)
            dx = spacing(kind, n)
        parsed.append((kind, n, resolution, float(error),
                       None if floor is None or not math.isfinite(float(floor)) else float(floor),
                       float(dx)))
    kinds = {p[0] for p in parsed}
    if len(kinds) != 1:
        raise ValidationError(f"a ladder mixes particle and spectral resolutions: "
                              f"{', '.join(p[2] for p in parsed)}")
    kind = kinds.pop()
    labels = [p[2] for p in parsed]
    if len(set(labels)) != len(labels) or len({p[5] for p in parsed}) != len(parsed):
        what = "resolution" if len(set(labels)) != len(labels) or kind != "grid" else \
            "grid spacing (two rungs on grids of as many points)"
        raise ValidationError(f"repeated {what} in the ladder: "
                              f"{', '.join(f'{p[2]} ({p[1]})' if kind == 'grid' else p[2] for p in parsed)}")
    parsed.sort(key=lambda p: -p[5])  # coarse to fine

    rows, reasons = [], []
    for i, (_, n, res, err, floor, dx) in enumerate(parsed):
        at_roundoff = math.isfinite(err) and 0 <= err <= ROUNDOFF
        at_floor = floor is not None and math.isfinite(err) and err <= floor and not at_roundoff
        row = {"resolution": res, "n": n, "spacing": dx, "error": err, "floor": floor, "order": None,
               "roundoff": at_roundoff, "at_reference_accuracy": at_floor}
        prev = rows[-1] if i else None
        if prev and not (at_roundoff or at_floor or prev["roundoff"] or prev["at_reference_accuracy"]):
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
    base = {"measure": measure, "kind": kind, "rows": rows, "expected_order": expected_order,
            "converging_below": _converging_below(expected_order), "saturates": saturates}
    above = [r for r in rows if not r["roundoff"] and not r["at_reference_accuracy"]]
    floored = [r["resolution"] for r in rows if r["at_reference_accuracy"]]
    if len(above) < 2 and not reasons:
        if floored:
            return {**base, "least_squares_order": None, "verdict": "at reference accuracy", "pass": True,
                    "reasons": [f"{measure}: {', '.join(floored)} within {_floor_words()}: "
                                f"{len(above)} rung(s) above it, no order"]}
        return {**base, "least_squares_order": None, "verdict": "round-off", "pass": True,
                "reasons": [f"{measure}: errors at round-off (<= {ROUNDOFF:g}) at "
                            f"{len(rows) - len(above)} of {len(rows)} rungs: no order"]}
    ls = least_squares_order([r["error"] for r in above], [r["spacing"] for r in above])
    notes = [f"{measure}: order over the rungs above the floor only ({', '.join(floored)} within "
             f"{_floor_words()})"] if floored else []
    if not plausible(ls):
        reasons.append(f"{measure}: least-squares order {ls:.3g} is NaN or outside "
                       f"[{ORDER_MIN}, {ORDER_MAX}]")
    elif ls < base["converging_below"]:
        why = (f"below {NOT_CONVERGING_FRACTION:g} x the expected {expected_order:g}"
               if expected_order is not None else f"below {NOT_CONVERGING_ORDER:g} (no order expected)")
        words = f"{measure}: not converging: least-squares order {ls:.2f} {why}"
        if saturates:
            return {**base, "least_squares_order": ls, "verdict": "saturates", "pass": True,
                    "reasons": notes + [f"{words}; the catalog expects it to saturate: {saturates}"]}
        return {**base, "least_squares_order": ls, "verdict": "not converging", "pass": False,
                "reasons": [words] + notes}
    if expected_order is not None and not reasons and ls < expected_order - ORDER_SLACK:
        reasons.append(f"{measure}: least-squares order {ls:.2f} is below the expected "
                       f"{expected_order:g} - {ORDER_SLACK:g}")
    if reasons:
        verdict = "FAIL"
    else:
        verdict = "pass" if expected_order is not None else "measured"
    return {**base, "least_squares_order": ls, "verdict": verdict, "pass": not reasons,
            "reasons": reasons + notes}


def _converging_below(expected_order: float | None) -> float:
    return (NOT_CONVERGING_FRACTION * expected_order if expected_order is not None
            else NOT_CONVERGING_ORDER)


def _floor_words() -> str:
    return "the floor of the instruments (twice the reference's and the scoring's error)"
