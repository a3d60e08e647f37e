"""Every figure of the campaigns and comparisons kept under report folders,
as points against the commit they measured (what `validate history` prints
and plots, as asv does for benchmarks).

A campaign's metrics.json (reports/<tier>-<commit>/, reports/example-*/)
gives, at its commit and tier:

    <tier> wall_seconds          the campaign's wall time (runs and report)
    <tier> core_seconds          the core-seconds of its runs, as the run files
                                 record them (a reused run: as measured then)
    <tier> runs                  its number of runs, and by status:
    <tier> runs PASS             (FAIL, ERROR, NOREF, XFAIL, XPASS)
    <run> l2_h                   each scored run's l2(h) at its scored day,
    <run> core_seconds           and its core-seconds

with <run> = "<case> <variant> <resolution> <days>d", and the group's id
after it for a run of a tier of run groups (the hard tier). A campaign of a
subset of its tier (--cases, --particles, --days, --max-particles: a
default campaign id longer than <tier>-<commit>) is told apart by that
subset: "smoke (cases-W2)". A comparison's compare.json gives, at HEAD's
commit:

    compare <tier> core_seconds_ratio   HEAD/BASE over the runs timed on both
    compare <tier> runs <class>         its runs by class (identical, ...)

and, at each side's commit, its runs' l2_h and core_seconds (the same
figures as a campaign's). A point read twice (a compare's baseline that is
also kept as a campaign) counts once.
"""

from __future__ import annotations

import datetime as dt
import json
import os
from dataclasses import dataclass, replace
from pathlib import Path

from .. import git
from ..errors import ValidationError
from ..locations import ROOT

CAMPAIGN_FILE, COMPARE_FILE = "metrics.json", "compare.json"
# The figures of each run (metrics.json's rows, compare.json's sides).
RUN_MEASURES = ("l2_h", "core_seconds")


@dataclass(frozen=True)
class Point:
    figure: str
    value: int | float      # a count is an int
    commit: str             # the full sha, or "" where the file does not say
    key: str                # <commit12>[-dirty], or a compare side's state
    tier: str               # the tier, with a campaign's subset
    measured: str           # when the campaign (or comparison) started, UTC
    machine: str            # host: cpu, cores (and runs at a time, for a campaign)
    source: str             # the report folder it was read from
    committed: str | None = None   # the commit's date, where git knows it

    @property
    def order(self) -> tuple:
        """Commit date, else the measurement's; then the measurement's."""
        return (instant(self.committed) or instant(self.measured), instant(self.measured),
                self.source)


def instant(text: str | None) -> dt.datetime | None:
    """An ISO 8601 time (UTC where it has no offset); None when there is none."""
    if not text:
        return None
    try:
        t = dt.datetime.fromisoformat(text)
    except ValueError:
        return None
    return t if t.tzinfo else t.replace(tzinfo=dt.timezone.utc)


def run_name(case, variant, resolution, days, group=None, scheme=None) -> str:
    """A run's name; a named scheme's SPH run (tiers.toml `schemes`) has it after
    its resolution ("W2 alpha=0 N2562 paper 5d"), the default's has none."""
    scheme = f" {scheme}" if scheme else ""
    return f"{case} {variant} {resolution}{scheme} {float(days):g}d" + (f" {group}" if group else "")


def machine_text(m: dict | None, jobs=None) -> str:
    if not m:
        return ""
    text = f"{m.get('host', '')}: {m.get('cpu', '')}, {m.get('cores', '')} cores"
    return text + (f", {jobs} at a time" if jobs else "")


def find_files(paths: list[Path]) -> list[tuple[Path, Path]]:
    """(file, the folder it is reported under) for every metrics.json and
    compare.json under the paths (or the paths themselves when they are such
    files), in a stable order; temporary folders (.name.partial.pid) are left out."""
    found = []
    for path in paths:
        if path.is_file():
            found.append((path, path.parent.parent))
            continue
        if not path.is_dir():
            raise ValidationError(f"{path}: no such folder or file")
        for folder, dirs, files in os.walk(path):
            dirs[:] = sorted(d for d in dirs if not d.startswith("."))
            for name in sorted(files):
                if name in (CAMPAIGN_FILE, COMPARE_FILE):
                    found.append((Path(folder) / name, path))
    return found


def read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ValidationError(f"{path}: not a readable JSON file ({e})") from None
    if not isinstance(data, dict):
        raise ValidationError(f"{path}: not a campaign's metrics.json nor a compare.json")
    return data


def is_campaign(d: dict) -> bool:
    return isinstance(d.get("campaign"), dict) and isinstance(d.get("runs"), list)


def is_comparison(d: dict) -> bool:
    return all(isinstance(d.get(k), dict) for k in ("base", "head", "overall")) \
        and isinstance(d.get("runs"), list)


def campaign_tier(c: dict) -> str:
    """The tier, and the subset of it a default campaign id names."""
    tier, key, cid = str(c.get("tier", "?")), str(c.get("commit_key", "")), str(c.get("id", ""))
    stem = f"{tier}-{key}-"
    return f"{tier} ({cid[len(stem):]})" if key and cid.startswith(stem) else tier


def campaign_points(m: dict, source: str) -> list[Point]:
    c = m["campaign"]
    tier = campaign_tier(c)
    at = dict(commit=str(c.get("commit") or ""), key=str(c.get("commit_key") or "unknown"),
              tier=tier, measured=str(c.get("start_utc") or ""),
              machine=machine_text(c.get("machine"), c.get("jobs")), source=source)
    points = []
    if isinstance(c.get("wall_seconds"), (int, float)):
        points.append(Point(f"{tier} wall_seconds", float(c["wall_seconds"]), **at))
    cores = [r.get("core_seconds") for r in m["runs"] if isinstance(r.get("core_seconds"),
                                                                  (int, float))]
    if cores:
        points.append(Point(f"{tier} core_seconds", float(sum(cores)), **at))
    points.append(Point(f"{tier} runs", len(m["runs"]), **at))
    counts = (m.get("overall") or {}).get("run_counts") or {}
    points += [Point(f"{tier} runs {status}", int(n), **at) for status, n in sorted(counts.items())]
    for r in m["runs"]:
        points += run_points(r, r.get("group"), at)
    return points


def run_points(row: dict, group, at: dict) -> list[Point]:
    try:
        name = run_name(row["case"], row["variant"], row["resolution"], row["days"], group,
                        row.get("scheme"))
    except (KeyError, TypeError, ValueError):
        raise ValidationError(f"{at['source']}: a run without case, variant, resolution, "
                              f"days") from None
    return [Point(f"{name} {k}", float(row[k]), **at) for k in RUN_MEASURES
            if isinstance(row.get(k), (int, float)) and not isinstance(row.get(k), bool)]


def comparison_points(res: dict, source: str) -> list[Point]:
    tier = str(res.get("tier", "?"))
    if res.get("cases"):
        tier += f" (cases-{'-'.join(res['cases'])})"
    measured = str((res.get("timing") or {}).get("start_utc") or "")
    machine = machine_text(res.get("machine"))

    def at(side: dict) -> dict:
        return dict(commit=str(side.get("commit") or ""),
                    key=str(side.get("state") or (side.get("commit") or "unknown")[:12]),
                    tier=tier, measured=measured, machine=machine, source=source)

    head = at(res["head"])
    points = []
    ratio = ((res["overall"].get("core_seconds") or {}).get("ratio"))
    if isinstance(ratio, (int, float)):
        points.append(Point(f"compare {tier} core_seconds_ratio", float(ratio), **head))
    points += [Point(f"compare {tier} runs {cls}", int(n), **head)
               for cls, n in sorted((res["overall"].get("counts") or {}).items())]
    for r in res["runs"]:
        for role in ("base", "head"):
            if r.get(role):
                method = str(r.get("method") or "")     # "sph paper": classify.run_key
                scheme = method.split(" ", 1)[1] if method.startswith("sph ") else None
                points += run_points({**r[role], **{k: r.get(k) for k in
                                                    ("case", "variant", "resolution", "days")},
                                      "scheme": scheme}, None, at(res[role]))
    return points


def collect(paths: list[Path]) -> list[Point]:
    """Every point of the files under paths, with the commits' dates, in order;
    a ValidationError for a file that is neither kind, and for finding none."""
    points = []
    for path, root in find_files(paths):
        d = read_json(path)
        source = os.path.relpath(path.parent, root) if path.parent != root else path.parent.name
        if path.name == COMPARE_FILE or (path.name != CAMPAIGN_FILE and is_comparison(d)):
            if not is_comparison(d):
                raise ValidationError(f"{path}: not a compare.json (no 'base', 'head', "
                                      f"'overall' and 'runs')")
            points += comparison_points(d, source)
        else:
            if not is_campaign(d):
                raise ValidationError(f"{path}: not a campaign's metrics.json (no 'campaign' "
                                      f"and 'runs')")
            points += campaign_points(d, source)
    if not points:
        raise ValidationError(f"no campaign metrics.json or compare.json with figures under "
                              f"{', '.join(str(p) for p in paths)}")
    return ordered(dated(unique(points)))


def unique(points: list[Point]) -> list[Point]:
    seen, out = set(), []
    for p in points:
        k = (p.figure, p.key, p.tier, p.value)
        if k not in seen:
            seen.add(k)
            out.append(p)
    return out


def dated(points: list[Point], repo: Path = ROOT) -> list[Point]:
    """The points with their commits' dates (one git call per commit)."""
    dates = {c: git.commit_date(repo, c) for c in {p.commit for p in points if p.commit}}
    return [replace(p, committed=dates.get(p.commit)) for p in points]


def ordered(points: list[Point]) -> list[Point]:
    far = dt.datetime.max.replace(tzinfo=dt.timezone.utc)
    return sorted(points, key=lambda p: tuple(far if x is None else x for x in p.order))
