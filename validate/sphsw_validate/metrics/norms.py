"""Normalised error norms of Williamson et al. (1992), section 4.

With I[q] the global area integral, approximated on the lat-lon grid by
sum(q * A) with A the exact cell areas (grid.exact_cell_areas), and hT the
reference ("true") field:

    l1   = I[|h - hT|] / I[|hT|]                         W92 eq. (82)
    l2   = sqrt(I[(h - hT)^2]) / sqrt(I[hT^2])           W92 eq. (83)
    linf = max |h - hT| / max |hT|                       W92 eq. (84)

and for the wind the same with the pointwise vector difference
|v - vT| = sqrt((u - uT)^2 + (v - vT)^2) and the scale |vT| (W92 sec. 4,
the vector forms of (82)-(84)). Vorticity uses the scalar form.

Nothing is skipped: a NaN or Inf anywhere in either field makes the norm
NaN (no nan-aware reductions are used), so it cannot pass.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError


def integral(q: np.ndarray, area: np.ndarray) -> float:
    """I[q] = sum over cells of q * A (not divided by 4 pi a^2: norms are ratios)."""
    q = np.asarray(q, dtype=float)
    if q.shape != area.shape:
        raise ValidationError(f"field shape {q.shape} does not match the grid {area.shape}")
    return float(np.sum(q * area))


def _ratio(num: float, den: float, what: str) -> float:
    if den == 0.0:
        raise ValidationError(f"{what}: the reference is identically zero, "
                              f"so the normalised error is undefined")
    return num / den


def from_difference(diff: np.ndarray, scale: np.ndarray, area: np.ndarray,
                    what: str = "field") -> dict[str, float]:
    """l1, l2, linf from the pointwise |error| and |reference| (both >= 0)."""
    return {
        "l1": _ratio(integral(diff, area), integral(scale, area), what),
        "l2": float(np.sqrt(_ratio(integral(diff * diff, area),
                                   integral(scale * scale, area), what))),
        "linf": _ratio(float(np.max(diff)), float(np.max(scale)), what),
    }


def scalar(h: np.ndarray, h_ref: np.ndarray, area: np.ndarray,
           what: str = "h") -> dict[str, float]:
    """Williamson's l1, l2, linf of a scalar field h against h_ref."""
    h = np.asarray(h, dtype=float)
    h_ref = np.asarray(h_ref, dtype=float)
    return from_difference(np.abs(h - h_ref), np.abs(h_ref), area, what)


def vector(u: np.ndarray, v: np.ndarray, u_ref: np.ndarray, v_ref: np.ndarray,
           area: np.ndarray, what: str = "wind") -> dict[str, float]:
    """Williamson's l1, l2, linf of the wind (u, v) against (u_ref, v_ref)."""
    u, v, u_ref, v_ref = (np.asarray(x, dtype=float) for x in (u, v, u_ref, v_ref))
    return from_difference(np.hypot(u - u_ref, v - v_ref), np.hypot(u_ref, v_ref), area, what)
