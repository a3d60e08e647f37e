"""A campaign's verdicts from its scored runs: each case's status and
headline, and the campaign's overall verdict, worked out here once and
written into metrics.json (the summary printed and the report only read
them). Each run's own status comes first (campaign/run_status.py).

Statuses of a run (kept apart in the summary):
    PASS    valid (metrics/score.py's verdict) and within every applicable threshold
    FAIL    scored, and invalid or over a threshold (a missed threshold)
    ERROR   failed to run or to score (non-zero exit, no output, bad or corrupt
            file), or nothing scored: no reference covers its output days
            (issue 37: this was NOREF, and a campaign of NOREF runs said PASS).
            NOREF rows of older metrics.json files are read as ERROR.
    XFAIL   FAIL of a case the catalog marks expected_failure (a run that
            crashed or could not be scored is ERROR, always: issue 13)
    XPASS   PASS of such a case where its thresholds applied (noted; does
            not fail the campaign)

A case is FAIL or ERROR if one of its runs is, or if a convergence table of
its (campaign/tables.py) fails and the case is not an expected failure; the
campaign is FAIL if any case is FAIL or ERROR, or a run group's verdict
(metrics/group_verdicts.py) is not met.

Runs of a named scheme preset (tiers.toml `schemes`: the seed paper's
`paper`; rows with `judged: false`, campaign/run_status.py) are measured,
not judged: their FAIL (a blow-up, exit status 3, or an invalid result), a
convergence table of theirs that does not converge or saturates, and a
verdict of a run group of theirs not met fail neither their case nor the
campaign; each is shown (case "measured" notes, the report's "Schemes"
section). Their ERROR (failed to run or to score: the test-bed's fault, not
the scheme's) counts like any other.
"""

from __future__ import annotations

from . import score

NORMS = score.NORM_KEYS
DRIFTS = tuple(f"{p}{n}_drift" for n in score.DRIFT_NAMES for p in ("", "max_abs_"))
FAILING = ("FAIL", "ERROR")
# Every row has these keys, None until scored, so that a row of a run that
# failed to run reads like any other (the report, the CSV).
# The instruments' error beside the l2 norms (metrics/uncertainty.py).
UNCERTAINTY = tuple(f"{k}_{q}" for q in ("h", "wind", "zeta")
                    for k in ("reference_error_l2", "uncertainty_l2", "at_reference_accuracy"))
SCORED_KEYS = ("reference", "time_days", "height_measure", *NORMS, *UNCERTAINTY, *DRIFTS, "wall_seconds",
               "core_seconds", "steps", "verdict", "stability", "per_time", "drift_series",
               "provenance")


def series_name(method: str, scheme: str | None, default_scheme: str | None = None) -> str:
    """The name of a run's series in tables and plots: "spectral", "SPH paper"
    for a named scheme, "SPH <the run file's scheme>" (e.g. "SPH remapped") or
    plain "SPH" (a solver older than the presets) for the default's runs."""
    if method != "sph":
        return method
    name = scheme or default_scheme
    return f"SPH {name}" if name else "SPH"


def row_series(r: dict) -> str:
    """series_name() of a metrics.json row (the default's scheme as its run file
    records it, provenance `scheme`)."""
    return series_name(r.get("method", ""), r.get("scheme"),
                       (r.get("provenance") or {}).get("scheme"))


def judged(r: dict) -> bool:
    """A row the verdicts count (not a named scheme's, measured only)."""
    return r.get("judged", True) is not False


def headline_run(rs: list[dict]) -> dict | None:
    """The run a case's verdict judged: an SPH run the catalog's thresholds applied to
    (one that missed them first), else the scored SPH run with the most particles
    (longest first); never a measured scheme's run. The summary's headline and the
    report's maps are this run."""
    sph = [r for r in rs if r["method"] == "sph" and r.get("l2_h") is not None and judged(r)]
    with_thresholds = [r for r in sph if r.get("thresholds")]
    pool = with_thresholds or sph
    return max(pool, key=lambda r: (bool(r.get("thresholds_missed")), r["n"], r["days"]),
               default=None)


def case_summary(rows: list[dict], conv: list[dict], skipped: list[dict]) -> list[dict]:
    out = []
    order = []
    for r in rows:
        if r["case"] not in order:
            order.append(r["case"])
    for cid in order:
        rs = [r for r in rows if r["case"] == cid]
        counts, measured = {}, {}
        for r in rs:
            st = "ERROR" if r["status"] == "NOREF" else r["status"]
            if judged(r) or st == "ERROR":
                counts[st] = counts.get(st, 0) + 1
            else:
                measured[st] = measured.get(st, 0) + 1
        conv_fail = [c for c in conv if c["case"] == cid and not c["pass"]]
        xfail = any(r.get("expected_failure") for r in rs)
        if counts.get("ERROR"):
            status = "ERROR"
        elif counts.get("FAIL") or (conv_fail and not xfail):
            status = "FAIL"
        elif counts.get("XFAIL") or (conv_fail and xfail):
            status = "XFAIL"
        elif counts.get("PASS") or counts.get("XPASS"):
            status = "PASS"
        elif measured:   # only measured runs (a group of a named scheme): nothing judged failed
            status = "PASS"
        else:   # nothing scored: never a PASS
            status = "ERROR"
        head = headline_run(rs)
        out.append({
            "case": cid, "status": status, "runs": len(rs), "counts": counts,
            "wall_seconds": sum(r.get("wall_seconds_measured") or 0.0 for r in rs),
            "core_seconds": sum(r.get("core_seconds") or 0.0 for r in rs),
            "headline": None if head is None else {
                "resolution": head["resolution"], "variant": head["variant"],
                "days": head["days"], "time_days": head["time_days"], "l2_h": head["l2_h"],
                "energy_drift": head.get("energy_drift"),
                "judged": bool(head.get("thresholds")),
                "thresholds": head.get("thresholds") or {}},
            "convergence_failures": [x for c in conv_fail for x in c["reasons"]],
            "reasons": sorted({x for r in rs if judged(r) or r["status"] in ("ERROR", "NOREF")
                               for x in r["reasons"]}
                              | {x for r in rs if r["status"] == "NOREF" for x in r["notes"]}),
            # the measured schemes' runs (not judged): their statuses and what happened
            "measured_counts": measured,
            "measured": [f"{r.get('scheme')} {r['resolution']}: {x}" for r in rs
                         if not judged(r) and r["status"] not in ("ERROR", "NOREF")
                         for x in r["reasons"]]
                        + [f"{c.get('scheme')} ladder, day {c['time_days']:g}: {x}"
                           for c in conv if c["case"] == cid and c.get("judged") is False
                           and c.get("verdict") not in ("pass", "measured", "round-off",
                                                        "at reference accuracy")
                           for x in c["reasons"]],
        })
    for s in skipped:
        if s.get("group") or s.get("scheme"):
            continue   # a left-out group (listed with the groups) or scheme (with the schemes)
        out.append({"case": s["case"], "status": "SKIP", "runs": 0, "counts": {},
                    "wall_seconds": 0.0, "core_seconds": 0.0, "headline": None,
                    "convergence_failures": [], "reasons": [s["reason"]]})
    return out


def overall(cases: list[dict], runs: list[dict], groups: list[dict] | None = None) -> dict:
    """The campaign's verdict: FAIL when a case is FAIL or ERROR or a run
    group's verdict (group_verdicts.py) is not met, else PASS; the number of
    runs by status, the failing cases and groups."""
    counts: dict[str, int] = {}
    measured: dict[str, int] = {}
    for r in runs:
        into = counts if judged(r) or r["status"] in ("ERROR", "NOREF") else measured
        into[r["status"]] = into.get(r["status"], 0) + 1
    failing = [s["case"] for s in cases if s["status"] in FAILING]
    unmet = [f"{g['id']}: {v['kind']}" for g in groups or [] for v in g["verdicts"]
             if v["met"] is False and g.get("judged", True) is not False]
    out = {"status": "FAIL" if failing or unmet else "PASS",
           "run_counts": dict(sorted(counts.items())), "failing_cases": failing}
    if measured:
        # the runs of the measured schemes, not judged (counted apart)
        out["measured_run_counts"] = dict(sorted(measured.items()))
    if groups:
        out["unmet_verdicts"] = unmet
    return out
