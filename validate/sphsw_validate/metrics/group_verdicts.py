"""The verdicts of a run-group tier (campaign/run_groups.py; the hard
tier): each group's rules, from tiers.toml, judged on its scored runs.
Every verdict states its figures, so that a reader sees how near the bound
a run came.

Rules ([[tiers.T.groups]] verdicts = [...]):
    { kind = "survived" }
        every SPH run of the group ran to its end: no stability stop (the
        solver's exit status 3, verdict.EXIT_UNSTABLE), no failure to run,
        finite fields and diagnostics (stability.py).
    { kind = "bounded", measure = M, upper = U, lower = L, particles = N, why = "..." }
        M stays within [L, U] (either may be left out) over the whole run,
        at every output day (a norm of score.py: l2_h, linf_h, l2_wind,
        l2_zeta...), at every diagnostics row (a drift of conservation.py:
        energy_drift, mass_drift, enstrophy_drift, angular_momentum_drift,
        as |drift|; or a diagnostics variable of the run file:
        kernel_sum_rms, first_moment_max, spacing_min_over_mean, h_min...);
        for the runs at N only, with `particles`. The figure is the worst
        value, its day, and the first day it left the bounds.
    { kind = "converged", measure = M, min_order = P, day = D }
        M at day D (default: the last output day) falls with N, at an
        observed order (in the mean spacing, ~ N^-1/2) of at least P between
        every two successive particle counts of the group.
A rule whose runs did not all run and score is not met (met = false) and
says why; one whose runs were all left out (--max-particles) is not judged
(met = null).
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import TIME_TOL_DAYS

DRIFT_MEASURES = ("mass_drift", "energy_drift", "enstrophy_drift", "angular_momentum_drift")


def _fmt(x) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.3g}"


def unstable(row: dict) -> str | None:
    for why in row.get("reasons", []):
        if why.startswith("unstable") or why.startswith("failed to run"):
            return why
    if row["status"] == "ERROR":
        return "; ".join(row.get("reasons", [])) or "ERROR"
    stab = row.get("stability") or {}
    if stab and not stab.get("stable", True):
        return "; ".join(stab.get("reasons", []))
    return None


def series(row: dict, measure: str) -> tuple[np.ndarray, np.ndarray]:
    """(days, values) of a measure over a run."""
    if measure in DRIFT_MEASURES:
        ds = row.get("drift_series") or {}
        name = measure[: -len("_drift")]
        if not ds or name not in ds:
            return np.empty(0), np.empty(0)
        return np.asarray(ds["time_days"], float), np.abs(np.asarray(ds[name], float))
    per = row.get("per_time") or []
    if per and measure in per[0]:
        return (np.array([p["time_days"] for p in per], float),
                np.array([np.nan if p[measure] is None else p[measure] for p in per], float))
    return diagnostics_series(row["run_file"], measure)


def diagnostics_series(run_file: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    import netCDF4
    try:
        with netCDF4.Dataset(run_file) as d:
            g = d.groups.get("diagnostics")
            if g is None or name not in g.variables:
                return np.empty(0), np.empty(0)
            t = np.asarray(g.variables["time"][:], float) / 86400.0
            v = np.ma.filled(np.ma.asarray(g.variables[name][:], float), np.nan)
            return t, v
    except OSError:
        return np.empty(0), np.empty(0)


def _survived(rule: dict, rows: list[dict]) -> dict:
    figures, met = [], True
    for r in rows:
        why = unstable(r)
        if why:
            met = False
            figures.append(f"{r['resolution']}: did not survive ({why})")
        else:
            figures.append(f"{r['resolution']}: ran {r['days']:g} d in {r.get('steps') or '?'} steps")
    return {"met": met, "figures": figures}


def _bounded(rule: dict, rows: list[dict]) -> dict:
    m, lo, hi = rule["measure"], rule.get("lower"), rule.get("upper")
    at_n = rule.get("particles")
    rs = [r for r in rows if at_n is None or r["n"] == int(at_n)]
    figures, met, worst = [], True, {}
    if not rs:
        return {"met": False, "figures": [f"no run at N{at_n}"]}
    for r in rs:
        if unstable(r) and not (r.get("per_time") or r.get("drift_series")):
            met = False
            figures.append(f"{r['resolution']}: not measured ({unstable(r)})")
            continue
        t, v = series(r, m)
        if v.size == 0:
            met = False
            figures.append(f"{r['resolution']}: no {m} in the run (data missing)")
            continue
        bad = np.zeros(v.shape, bool) | ~np.isfinite(v)
        if hi is not None:
            bad |= v > hi
        if lo is not None:
            bad |= v < lo
        lowest = lo is not None and hi is None   # a lower bound only: the minimum is the figure
        if not np.isfinite(v).any():
            i = 0
        else:
            i = int(np.nanargmin(v)) if lowest else int(np.nanargmax(v))
        text = (f"{r['resolution']}: {'min' if lowest else 'max'} "
                f"{_fmt(float(v[i]))} at day {t[i]:.3g}")
        # a run stopped early is judged on what it ran, and says so
        if unstable(r):
            met = False
            text += f" (stopped before day {r['days']:g})"
        if bad.any():
            met = False
            text += f"; out of bounds from day {t[np.argmax(bad)]:.3g}"
        worst[r["resolution"]] = float(v[i])
        figures.append(text)
    return {"met": met, "figures": figures, "values": worst}


def _converged(rule: dict, rows: list[dict]) -> dict:
    m, p = rule.get("measure", "l2_h"), float(rule["min_order"])
    rs = sorted(rows, key=lambda r: r["n"])
    if len(rs) < 2:
        return {"met": False, "figures": ["fewer than two particle counts ran"]}
    day = rule.get("day")
    values = []
    for r in rs:
        t, v = series(r, m)
        d = float(day) if day is not None else (float(t[-1]) if t.size else math.nan)
        k = np.nonzero(np.abs(t - d) <= TIME_TOL_DAYS)[0] if t.size else []
        if len(k) == 0 or unstable(r):
            return {"met": False, "figures": [f"{r['resolution']}: no {m} at day {d:g}"
                                              + (f" ({unstable(r)})" if unstable(r) else "")]}
        values.append((r["n"], float(v[k[0]]), d))
    figures = [f"{m} at day {values[0][2]:g}: " + ", ".join(f"N{n} {_fmt(e)}" for n, e, _ in values)]
    met, orders = True, []
    for (n1, e1, _), (n2, e2, _) in zip(values, values[1:]):
        order = math.log(e1 / e2) / math.log(math.sqrt(n2 / n1)) if e1 > 0 and e2 > 0 else math.nan
        orders.append(order)
        if not order >= p:
            met = False
    figures.append("observed order " + ", ".join(_fmt(o) for o in orders) + f" (at least {p:g})")
    return {"met": met, "figures": figures, "orders": orders}


RULES = {"survived": _survived, "bounded": _bounded, "converged": _converged}


def rule_text(rule: dict) -> str:
    k = rule["kind"]
    if k == "survived":
        return "survived: every run ran to its end without a stability stop"
    if k == "bounded":
        parts = []
        if rule.get("lower") is not None:
            parts.append(f">= {rule['lower']:g}")
        if rule.get("upper") is not None:
            parts.append(f"<= {rule['upper']:g}")
        at = f" at N{rule['particles']}" if rule.get("particles") else ""
        return f"bounded: {rule['measure']} {' and '.join(parts)} over the whole run{at}"
    if k == "converged":
        return (f"converged: {rule.get('measure', 'l2_h')} falls with N at order >= "
                f"{rule['min_order']:g}" + (f" at day {rule['day']:g}" if rule.get("day") else ""))
    return k


def judge(groups: list[dict], rows: list[dict], skipped: list[dict]) -> list[dict]:
    out = []
    for g in groups:
        gid = g["id"]
        rs = [r for r in rows if r.get("group") == gid and r["method"] == "sph"]
        left = [s for s in skipped if s.get("group") == gid]
        if not rs and not left:
            continue   # not selected (--cases)
        res = {"id": gid, "case": g["case"], "variant": g.get("variant"),
               "days": rs[0]["days"] if rs else g.get("days"),
               "options": g.get("options", {}), "resolutions": [r["resolution"] for r in rs],
               "left_out": [s["reason"] for s in left], "about": g.get("about", ""),
               "cost": g.get("cost"), "wave_phase": bool(g.get("wave_phase")),
               "reference": g.get("reference", "catalog"), "verdicts": [],
               # a group of a named scheme measures it: shown, not counted (verdict.py)
               "scheme": g.get("scheme"), "judged": g.get("scheme") is None}
        for rule in g.get("verdicts", []):
            kind = rule.get("kind")
            v = {"kind": kind, "rule": rule_text(rule) if kind in RULES else kind,
                 "why": rule.get("why", "")}
            if kind not in RULES:
                v.update(met=False, figures=[f"unknown verdict kind {kind!r} "
                                             f"(known: {', '.join(RULES)})"])
            elif not rs:
                v.update(met=None, figures=["not run: " + "; ".join(res["left_out"])])
            else:
                v.update(RULES[kind](rule, rs))
            res["verdicts"].append(v)
        out.append(res)
    return out
