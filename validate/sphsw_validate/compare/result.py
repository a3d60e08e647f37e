"""The comparison of `validate compare` as one JSON-able dict: the sides,
the ruler, every run's class and figures, the overall verdict, timings and
provenance. It is compare.json (and --json); every renderer (terminal.py,
report.py) reads only this dict, so a report can be redrawn from compare.json.
"""

from __future__ import annotations

import shlex
import sys

from .. import git
from ..locations import ROOT
from . import classify, revisions


def side_info(s, repo) -> dict:
    info = {"spec": s.spec, "kind": s.kind, "commit": s.commit, "state": s.state,
            "subject": git.subject(repo, s.commit) if s.kind != "baseline" else "",
            "metrics": None if s.metrics_path is None else str(s.metrics_path),
            "error": s.error, "notes": s.notes}
    if s.kind == "baseline":
        c = s.metrics["campaign"]
        info.update(campaign_id=c.get("id"), tier=c.get("tier"), dirty=c.get("dirty"),
                    scored_utc=c.get("end_utc"))
    else:
        b = s.build
        info.update(source=str(s.source), build=None if b is None else {
            "sphsw": b.sphsw and str(b.sphsw), "spectral": b.spectral and str(b.spectral),
            "seconds": b.seconds, "reused": b.reused, "error": b.error,
            "log": b.log and str(b.log)},
            campaign_seconds=s.campaign_seconds, runs_made=s.made, runs_reused=s.reused,
            repeats=[m["_path"] for m in s.repeats])
    return info


def binaries(rows: list[dict]) -> dict:
    """Compiler, flags, build type, ranks as the run files record them."""
    out = {}
    for r in rows:
        p = r.get("provenance") or {}
        for k in ("compiler", "compiler_flags", "build_type", "mpi_library", "host"):
            v = p.get(k)
            if v is not None and str(v) not in out.setdefault(k, []):
                out[k].append(str(v))
    return out


def result(comparison: classify.Comparison, base, head, ruler, tier, cases, repeat, repo,
           started: str, seconds: float) -> dict:
    counts = comparison.counts()
    status = comparison.exit_status
    machine = next((s.metrics["campaign"].get("machine") for s in (head, base)
                    if s.metrics and s.metrics.get("campaign", {}).get("machine")), None)
    tool = revisions.tree_state(repo)[0] if repo else None
    return {
        "base": side_info(base, repo), "head": side_info(head, repo),
        "ruler": None if ruler is None else {
            "root": str(ruler.root), "state": ruler.state, "what": ruler.what,
            "catalog_digest": ruler.digest, "legacy_runs_key": ruler.legacy},
        "tier": tier, "cases": cases, "repeat": repeat,
        "tolerance": {"relative": comparison.tolerance.relative,
                      "absolute": comparison.tolerance.absolute,
                      "rule": "|head - base| <= relative * max(|base|, |head|) + absolute"},
        "runs": [r.jsonable() for r in comparison.runs],
        "overall": {
            "result": "FAIL" if status else "PASS", "exit_status": status, "counts": counts,
            "summary": summary_line(counts, status),
            "runs_in_common": comparison.in_common,
            "core_seconds": comparison.total_core_seconds(),
            "speed_flags": {f: sum(1 for r in comparison.runs if r.speed and r.speed.flag == f)
                            for f in ("slower", "faster")},
        },
        "binaries": {"base": binaries(base.rows), "head": binaries(head.rows)},
        "machine": machine,
        "timing": {"start_utc": started, "wall_seconds": seconds,
                   "build_seconds": {s.role: (s.build.seconds if s.build else 0.0)
                                     for s in (base, head)},
                   "campaign_seconds": {s.role: s.campaign_seconds for s in (base, head)},
                   "runs_made": {s.role: s.made for s in (base, head)}},
        "tool": {"root": str(ROOT), "state": tool,
                 "command_line": shlex.join([sys.executable, "-m", "sphsw_validate", *sys.argv[1:]])},
    }


def summary_line(counts: dict, status: int) -> str:
    total = sum(counts.values())
    if status == 2:
        return (f"FAIL (no run in common: nothing was compared): BASE and HEAD share none of "
                f"their {total} runs (case, variant, method, resolution, days); compare "
                f"campaigns of the same tier and cases")
    parts = ", ".join(f"{counts[c]} {c}" for c in classify.CLASSES if counts.get(c))
    verdict = "FAIL" if status else "PASS"
    bad = [c for c in classify.FAILING_CLASSES if counts.get(c)]
    why = f"{' and '.join(bad)} runs" if bad else "nothing regressed or failed"
    return f"{verdict} ({why}): {total} runs: {parts or 'none'}"
