"""The campaign's fourth step: convergence tables over the resolution
ladders, and metrics.csv (the scalar columns of metrics.json's runs).
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

from ..metrics import convergence, score, uncertainty
from ..metrics.verdict import DRIFTS, NORMS, row_series


def convergence_tables(rows: list[dict]) -> list[dict]:
    """One table per (case, variant, method, scheme, group) with >= 2 scored
    resolutions, per norm of h and wind, at the last output day every rung has: a
    ladder never mixes two schemes. A named scheme's table (measured, not judged:
    run_status.py) keeps its verdict but never fails (`judged: false`); the rungs of
    its series that blew up or were not scored are listed (`missing`)."""
    groups: dict[tuple, list[dict]] = {}
    everyone: dict[tuple, list[dict]] = {}
    for r in rows:
        key = (r["case"], r["variant"], r["method"], r.get("group"), r.get("scheme"))
        everyone.setdefault(key, []).append(r)
        if r.get("per_time"):
            groups.setdefault(key, []).append(r)
    out = []
    for (case, variant, method, group, scheme), rs in groups.items():
        scored = {r["n"] for r in rs}
        missing = [f"{r['resolution']}: " + (blow_up_words(r) if r.get("blow_up") else
                                             "; ".join(r.get("reasons") or []) or r["status"])
                   for r in everyone[(case, variant, method, group, scheme)]
                   if r["n"] not in scored]
        by_res = {}
        for r in sorted(rs, key=lambda r: (r["n"], -r["days"])):
            by_res.setdefault(r["n"], r)  # the longest run at each rung
        rs = list(by_res.values())
        if len(rs) < 2:
            continue
        common = set.intersection(*[{round(p["time_days"], 6) for p in r["per_time"]} for r in rs])
        if not common:
            continue
        day = max(common)
        expected = rs[0].get("expected_order")
        saturates = rs[0].get("saturates")
        t = {"case": case, "variant": variant, "method": method, "group": group, "time_days": day,
             "scheme": scheme, "series": row_series(rs[0]), "judged": scheme is None,
             "missing": missing,
             "expected_order": expected, "tables": {}, "pass": True, "reasons": []}
        for m in ("l1_h", "l2_h", "linf_h", "l2_wind"):
            entries = []
            for r in rs:
                p = next(p for p in r["per_time"] if round(p["time_days"], 6) == day)
                entries.append((r["resolution"], math.nan if p[m] is None else p[m], uncertainty.floor(p, m)))
            # the verdict is on l2(h); the other norms are shown against the same order
            tab = score.jsonable(convergence.table(entries, m, expected, saturates))
            t["tables"][m] = tab
            if m == "l2_h":
                t["verdict"] = tab["verdict"]
            if m == "l2_h" and not tab["pass"]:
                t["pass"] = False
                t["reasons"] += tab["reasons"]
        t["core_seconds"] = [r.get("core_seconds") for r in sorted(rs, key=lambda r: r["n"])]
        if scheme is not None:
            t["pass"] = True     # measured: the verdict is shown, never counted
        out.append(t)
    return out


def blow_up_words(r: dict) -> str:
    from .run_status import blow_up_text
    return blow_up_text(r["blow_up"])


CSV_COLUMNS = (["case", "variant", "alpha", "perturbed", "method", "scheme", "judged", "resolution", "n", "ranks",
                "days", "time_days", "status", "verdict", *NORMS, *DRIFTS, "wall_seconds",
                "core_seconds", "steps", "wall_seconds_measured", "reused", "thresholds_missed",
                "reasons", "git_commit", "git_dirty", "compiler", "compiler_flags",
                "build_type", "mpi_library", "netcdf_library", "host", "start_utc", "end_utc",
                "run_file", "reference"])


def write_csv(path: Path, rows: list[dict]) -> None:
    tmp = path.with_name(path.name + ".partial")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for r in rows:
            prov = r.get("provenance") or {}
            flat = {**prov, **r, **r.get("variant_parameters", {})}
            vals = []
            for c in CSV_COLUMNS:
                v = flat.get(c)
                if isinstance(v, list):
                    v = "; ".join(map(str, v))
                elif isinstance(v, float):
                    v = repr(v)
                vals.append("" if v is None else v)
            w.writerow(vals)
    os.replace(tmp, path)
