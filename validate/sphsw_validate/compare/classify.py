"""The class of each run when two campaigns are compared (`validate compare`).

A run is one (case, variant, method, resolution, days) of a campaign's
metrics.json. Matched across BASE and HEAD, each gets one class; the first
rule that applies wins:

    new         in HEAD's campaign only
    removed     in BASE's campaign only
    identical   both run files hold the same values bit for bit (every
                variable of every group: fields, particles, diagnostics,
                restart state; the wall-clock column and the attributes,
                which hold provenance, aside; validate.bitwise)
    failed      did not run, or could not be scored, on either side
                (no verdict: status ERROR or NOREF)
    regressed   the status got worse (PASS/XPASS -> FAIL/XFAIL), or, with
                the same status, some error norm or drift got worse beyond
                the round-off tolerance (also when others got better: a
                mixed run is `regressed` both ways, with a note, for a look)
    improved    the status got better, or some error norm or drift got
                better beyond the tolerance and none worse
    roundoff    every error norm and drift within the tolerance

Error norms are compared at every output time both runs were scored at,
drifts (final and largest absolute) at the end; smaller magnitude is
better for all of them.

The round-off tolerance. Every metric here is dimensionless (norms are
normalised by the reference, drifts by the initial invariant), so one rule
serves all: base b and head h agree to round-off when

    |h - b| <= RELATIVE * max(|b|, |h|) + ABSOLUTE.

Both were set from a measurement (docs/user/compare.md): one commit built with
and without FMA contraction (SPHSW_NATIVE=ON), every run of the smoke and
standard tiers, every metric compared. ABSOLUTE is a floor for metrics
that are round-off themselves (the SPH mass drift, ~1e-15; the spectral
model's errors on W2, which it represents exactly, ~1e-14 to 1e-12): the
largest change of such a metric was 2.3e-13. RELATIVE covers every run whose
flow does not amplify round-off much (largest: 4.3e-8, GAL's
angular-momentum drift at N40962). Flows that do (W5, W6 at N >= 10242 over
two weeks: the difference grows exponentially, to 2e-2 in W6's linf(zeta)
at day 14) widen it in their catalog file, for the whole case or per
resolution:

    [compare]
    roundoff_relative = 1e-6          # the case (optional)
    roundoff_absolute = 1e-11
    [compare.N10242]                  # runs at that resolution
    roundoff_relative = 1e-3

Speed is kept apart from the class (it never fails a comparison):
core-seconds HEAD/BASE, the ratio of the medians over the --repeat K runs
of each side, flagged `slower` (`faster`) only when every HEAD run took
longer (shorter) than every BASE run, i.e. when the ratio's noise band
[min HEAD / max BASE, max HEAD / min BASE] excludes 1. With K = 1 there is
no band and nothing is flagged.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field

from ..metrics.conservation import INVARIANTS
from ..metrics.score import NORM_KEYS

# Measured (docs/user/compare.md, FMA on/off, smoke and standard tiers): the largest
# change of a round-off-sized metric, 2.3e-13 (44x below ABSOLUTE), and the
# largest relative change outside the catalog's wider entries, 4.3e-8 (23x
# below RELATIVE).
RELATIVE = 1e-6
ABSOLUTE = 1e-11

DRIFT_KEYS = tuple(f"{p}{n}_drift" for n in INVARIANTS for p in ("", "max_abs_"))
CLASSES = ("regressed", "failed", "improved", "new", "removed", "roundoff", "identical")
CHANGED = ("regressed", "failed", "improved", "new", "removed")
FAILING_CLASSES = ("regressed", "failed")
GOOD_STATUS = ("PASS", "XPASS")
BAD_STATUS = ("FAIL", "XFAIL")
# Metrics copied per side into the comparison (and the JSON's "base"/"head").
ROW_KEYS = ("status", "verdict", "time_days", *NORM_KEYS, *DRIFT_KEYS, "core_seconds",
            "wall_seconds", "steps", "reasons", "run_file", "reference")


def run_key(r: dict) -> tuple:
    """(case, variant, method, resolution, days); the method of a named scheme's SPH
    run (tiers.toml `schemes`) is "sph <scheme>", so that it never meets the
    default's run of the same rung (a row without `scheme` is the default's)."""
    method = str(r["method"]) + (f" {r['scheme']}" if r.get("scheme") else "")
    return (str(r["case"]), str(r["variant"]), method, str(r["resolution"]),
            f"{float(r['days']):g}")


@dataclass(frozen=True)
class Tolerance:
    relative: float = RELATIVE
    absolute: float = ABSOLUTE

    def allows(self, b: float, h: float) -> bool:
        return abs(h - b) <= self.relative * max(abs(b), abs(h)) + self.absolute


@dataclass
class Change:
    metric: str
    day: float | None          # output day of a norm; None for drifts
    base: float
    head: float
    direction: str             # better | worse | roundoff

    @property
    def label(self) -> str:
        return self.metric if self.day is None else f"{self.metric} (day {self.day:g})"

    @property
    def relative(self) -> float:
        scale = max(abs(self.base), abs(self.head))
        return 0.0 if scale == 0 else (self.head - self.base) / scale

    @property
    def ratio(self) -> float | None:
        return None if self.base == 0 else self.head / self.base

    def jsonable(self) -> dict:
        return {"metric": self.metric, "day": self.day, "base": self.base, "head": self.head,
                "ratio": self.ratio, "relative_change": self.relative,
                "direction": self.direction}


@dataclass
class Speed:
    base: list[float]
    head: list[float]

    @property
    def ratio(self) -> float | None:
        if not self.base or not self.head or statistics.median(self.base) <= 0:
            return None
        return statistics.median(self.head) / statistics.median(self.base)

    @property
    def band(self) -> tuple[float, float] | None:
        """The ratio's noise band; None without repeats (or without timings)."""
        if len(self.base) < 2 or len(self.head) < 2 or min(self.base) <= 0:
            return None
        return min(self.head) / max(self.base), max(self.head) / min(self.base)

    @property
    def flag(self) -> str | None:
        b = self.band
        if b is None:
            return None
        return "slower" if b[0] > 1 else "faster" if b[1] < 1 else None

    def jsonable(self) -> dict:
        return {"base": self.base, "head": self.head, "ratio": self.ratio,
                "band": None if self.band is None else list(self.band), "flag": self.flag}


@dataclass
class RunComparison:
    key: tuple
    cls: str
    base: dict | None
    head: dict | None
    changes: list[Change] = field(default_factory=list)   # beyond the tolerance
    largest: Change | None = None     # the largest relative change of any metric
    speed: Speed | None = None
    notes: list[str] = field(default_factory=list)
    tolerance: Tolerance | None = None

    @property
    def case(self) -> str:
        return self.key[0]

    def label(self) -> str:
        c, v, m, res, d = self.key
        return f"{c} {v} {m} {res} {d}d"

    def jsonable(self) -> dict:
        c, v, m, res, d = self.key
        return {"case": c, "variant": v, "method": m, "resolution": res, "days": float(d),
                "class": self.cls, "base": slim(self.base), "head": slim(self.head),
                "core_seconds_ratio": None if self.speed is None else self.speed.ratio,
                "speed": None if self.speed is None else self.speed.jsonable(),
                "changes": [x.jsonable() for x in self.changes],
                "largest_change": None if self.largest is None else self.largest.jsonable(),
                "tolerance": None if self.tolerance is None else {
                    "relative": self.tolerance.relative, "absolute": self.tolerance.absolute},
                "notes": self.notes}


def slim(r: dict | None) -> dict | None:
    if r is None:
        return None
    out = {k: r.get(k) for k in ROW_KEYS}
    out["git_commit"] = (r.get("provenance") or {}).get("git_commit")
    return out


def scored(r: dict) -> bool:
    return r.get("verdict") is not None


def metric_pairs(b: dict, h: dict):
    """(metric, day, base value, head value) of every metric both runs have."""
    pb = {round(float(p["time_days"]), 6): p for p in b.get("per_time") or []}
    ph = {round(float(p["time_days"]), 6): p for p in h.get("per_time") or []}
    common = sorted(set(pb) & set(ph))
    if common:
        for d in common:
            for k in NORM_KEYS:
                yield k, d, pb[d].get(k), ph[d].get(k)
    else:   # rows without per-time norms: the headline ones
        d = b.get("time_days")
        for k in NORM_KEYS:
            yield k, d, b.get(k), h.get(k)
    for k in DRIFT_KEYS:
        yield k, None, b.get(k), h.get(k)


def compare_metrics(b: dict, h: dict, tol: Tolerance) -> tuple[list[Change], Change | None,
                                                               list[str]]:
    """(changes beyond the tolerance, the largest relative change, notes)."""
    changes, notes, largest = [], [], None
    for metric, day, x, y in metric_pairs(b, h):
        if x is None and y is None:
            continue
        if x is None or y is None:
            notes.append(f"{metric} only {'in HEAD' if x is None else 'in BASE'}")
            continue
        x, y = float(x), float(y)
        if not (math.isfinite(x) and math.isfinite(y)):
            continue   # a non-finite metric makes the verdict FAIL: the status says it
        direction = "roundoff" if tol.allows(x, y) else ("worse" if abs(y) > abs(x) else "better")
        c = Change(metric, day, x, y, direction)
        if direction != "roundoff":
            changes.append(c)
        if largest is None or abs(c.relative) > abs(largest.relative):
            largest = c
    return changes, largest, notes


def classify(b: dict | None, h: dict | None, tol: Tolerance, same_files=None) -> RunComparison:
    """One run's class. same_files(b, h) -> (True | False | None, note): whether the two
    run files hold the same values (None: cannot tell, e.g. a file is gone)."""
    key = run_key(b or h)
    if b is None:
        return RunComparison(key, "new", None, h)
    if h is None:
        return RunComparison(key, "removed", b, None)
    rc = RunComparison(key, "", b, h)
    same, note = (None, None) if same_files is None else same_files(b, h)
    if note:
        rc.notes.append(note)
    if same:
        rc.cls = "identical"
        if b.get("status") != h.get("status"):
            why = "; ".join(h.get("reasons") or b.get("reasons") or [])
            rc.notes.append(f"status {b.get('status')} -> {h.get('status')} with the same "
                            f"values: from the files' attributes or the rulers, not the "
                            f"values" + (f" ({why})" if why else ""))
        return rc
    if not scored(b) or not scored(h):
        rc.cls = "failed"
        for side, r in (("BASE", b), ("HEAD", h)):
            if not scored(r):
                why = "; ".join(r.get("reasons") or r.get("notes") or []) or "not scored"
                rc.notes.append(f"{side} {r.get('status')}: {why}")
        return rc
    rc.changes, rc.largest, notes = compare_metrics(b, h, tol)
    rc.notes += notes
    sb, sh = b.get("status"), h.get("status")
    worse = [c for c in rc.changes if c.direction == "worse"]
    better = [c for c in rc.changes if c.direction == "better"]
    if sb in GOOD_STATUS and sh in BAD_STATUS:
        rc.cls = "regressed"
        rc.notes.append(f"status {sb} -> {sh}: {'; '.join(h.get('reasons') or [])}")
    elif sb in BAD_STATUS and sh in GOOD_STATUS:
        rc.cls = "improved"
        rc.notes.append(f"status {sb} -> {sh}")
    elif worse:
        rc.cls = "regressed"
        if better:
            rc.notes.append(f"mixed: {len(worse)} metric values worse, {len(better)} better")
    elif better:
        rc.cls = "improved"
    else:
        rc.cls = "roundoff"
    return rc


def tolerance_for(case: str, resolution: str, catalog: dict[str, dict],
                  default: Tolerance) -> Tolerance:
    """The catalog's [compare] values for the case, then for its resolution."""
    t = (catalog.get(str(case).upper()) or {}).get("compare") or {}
    tol = default
    for table in (t, t.get(resolution) or {}):
        tol = Tolerance(float(table.get("roundoff_relative", tol.relative)),
                        float(table.get("roundoff_absolute", tol.absolute)))
    return tol


def core_seconds(r: dict | None) -> float | None:
    if r is None:
        return None
    v = r.get("core_seconds")
    if v is None and r.get("wall_seconds_measured") is not None:
        v = float(r["wall_seconds_measured"]) * float(r.get("ranks") or 1)
    return None if v is None else float(v)


@dataclass
class Comparison:
    runs: list[RunComparison]
    tolerance: Tolerance          # the default; a run may have the catalog's wider one
    side_failed: bool = False     # a side did not build: its runs are `failed`, exit 1

    def counts(self) -> dict[str, int]:
        out = {c: 0 for c in CLASSES}
        for r in self.runs:
            out[r.cls] += 1
        return {k: v for k, v in out.items() if v}

    @property
    def failing(self) -> list[RunComparison]:
        return [r for r in self.runs if r.cls in FAILING_CLASSES]

    @property
    def in_common(self) -> int:
        """Runs both sides have: with none, nothing was compared."""
        return sum(1 for r in self.runs if r.base is not None and r.head is not None)

    @property
    def exit_status(self) -> int:
        """1 when a run regressed or failed; 2 when the sides have no run in
        common (nothing was compared: two baselines of other cases or tiers;
        issue 37, defect 8: it was PASS)."""
        if not self.in_common and not self.side_failed:
            return 2
        return 1 if self.failing else 0

    def total_core_seconds(self) -> dict:
        """Sum of the median core-seconds over the runs both sides timed."""
        sb = sh = 0.0
        n = 0
        for r in self.runs:
            if r.speed and r.speed.base and r.speed.head:
                sb += statistics.median(r.speed.base)
                sh += statistics.median(r.speed.head)
                n += 1
        return {"runs": n, "base": sb, "head": sh, "ratio": sh / sb if sb > 0 else None}


def compare(base_rows: list[dict], head_rows: list[dict], tol: Tolerance = Tolerance(),
            same_files=None, catalog: dict[str, dict] | None = None,
            base_repeats: list[list[dict]] = (), head_repeats: list[list[dict]] = ()) -> Comparison:
    """Every run of either side, classified, changed runs first (CLASSES order), then in
    the campaigns' order. *_repeats: the rows of the extra --repeat campaigns (timings)."""
    catalog = catalog or {}
    b = {run_key(r): r for r in base_rows}
    h = {run_key(r): r for r in head_rows}
    order = list(h) + [k for k in b if k not in h]

    def times(key, first, repeats):
        out = [core_seconds(first.get(key))]
        for rows in repeats:
            out.append(core_seconds(next((r for r in rows if run_key(r) == key), None)))
        return [x for x in out if x is not None]

    runs = []
    for k in order:
        t = tolerance_for(k[0], k[3], catalog, tol)
        rc = classify(b.get(k), h.get(k), t, same_files)
        rc.tolerance = t
        if rc.base is not None and rc.head is not None:
            rc.speed = Speed(times(k, b, base_repeats), times(k, h, head_repeats))
        runs.append(rc)
    runs.sort(key=lambda r: CLASSES.index(r.cls))   # stable: campaign order within a class
    return Comparison(runs, tol)
