"""The campaign's fourth step: convergence tables over the resolution
ladders, and metrics.csv (the scalar columns of metrics.json's runs).
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

from ..metrics import convergence, score, uncertainty
from ..metrics.verdict import DRIFTS, NORMS


def convergence_tables(rows: list[dict]) -> list[dict]:
    """One table per (case, variant, method) with >= 2 scored resolutions, per norm of h
    and wind, at the last output day every rung has."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        if r.get("per_time"):
            groups.setdefault((r["case"], r["variant"], r["method"], r.get("group")),
                              []).append(r)
    out = []
    for (case, variant, method, group), rs in groups.items():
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
        out.append(t)
    return out


CSV_COLUMNS = (["case", "variant", "alpha", "perturbed", "method", "resolution", "n", "ranks",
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
