"""`sphsw-validate compare BASE HEAD`: two revisions' campaigns, run by run.

    sphsw-validate compare BASE HEAD [--tier T] [--cases IDS] [--repeat K]
                            [--json FILE] [--markdown FILE] [--report-dir DIR]
                            [--launcher local|slurm [--slurm-partition P ...]]

BASE and HEAD are each
  - a git revision of this repository (branch, tag, sha, HEAD~3, main): it is
    checked out in its own worktree and built in its own build folder, both
    cached per commit (revisions.py);
  - a directory: a working tree as it is, uncommitted edits included (`.`);
    a clean one is its commit;
  - a campaign's metrics.json: a stored baseline, compared as it was scored.

Each side that is not a baseline runs the tier (smoke by default) with the
campaign's command line (`sphsw-validate campaign`), its own sphsw and
sphsw-spectral, and HEAD's ruler: HEAD's validate/ package (scoring,
statuses), tiers.toml, catalog (cases/, also as $SPHSW_CATALOG_DIR for the
solvers, which read it; the runs are planned from HEAD's solver's reading of
it, --catalog-sphsw) and stored references (reference/). The analytic
references are HEAD's too: where BASE's `sphsw reference` made a different
file, HEAD's is put in its place and BASE is rescored. When HEAD is a
baseline, BASE is judged by the checkout this command runs in.

An option the ruler's campaign passes that BASE's solver does not know
makes each such run fail on BASE's side (the solver exits with a usage
error): those runs are `failed`, with the solver's message.

Runs are kept under <cache>/runs/<state>-<catalog digest>/ (state: the
commit, or commit-dirty-hash for a working tree; the digest of the ruler's
catalog, which the solver reads) and reused, so comparing the same pair
again runs nothing (it only rescores). --launcher slurm and the --slurm-*
options go to both campaigns (their runs Slurm jobs; the builds stay
here). A ruler whose campaign predates
--runs-key (446f0d6) keys its run folders by its own commit: then
<cache>/runs-legacy/<state>-<digest>/<ruler commit>/.

Exit status: 0 nothing regressed or failed, 1 something did, 2 the
comparison could not be made (unknown revision, file or case, a dirty
working tree where it matters, a campaign that refused its arguments).

The steps, one module each: sides.py (what BASE and HEAD are), ruler.py,
revisions.py (worktrees and builds), campaigns.py, identical.py and
classify.py (each run's class), result.py (the comparison as a dict) and
what is written from it: terminal.py, report.py (index.md, index.html).
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from .. import git
from ..campaign import slurm
from ..errors import ValidationError
from ..locations import ROOT
from . import classify, report, result, revisions, terminal
from .campaigns import harmonise_references, reference_notes, run_campaign
from .identical import same_files, settings_note
from .ruler import Ruler, read_catalog, read_ruler
from .sides import Side, parse_side

DEFAULT_TIER = "smoke"


def main(a) -> int:
    t_start = time.monotonic()
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    log = (lambda s: None) if a.quiet else (lambda s: print(f"compare: {s}", file=sys.stderr,
                                                           flush=True))
    if a.repeat < 1:
        raise ValidationError(f"--repeat {a.repeat}: needs at least 1")
    launcher_args = slurm.checked_forwarded_args(a)
    repo = git.toplevel(ROOT)
    cache = revisions.cache_root(repo or ROOT)
    base = parse_side(a.base, "base", repo, cache)
    head = parse_side(a.head, "head", repo, cache)
    check_out(base, head, repo, log)
    ruler = choose_ruler(base, head, repo)
    tier = choose_tier(a.tier, base, head)
    cases = choose_cases(a.cases, tier, ruler, base, head)
    build(base, head, a.jobs or (os.cpu_count() or 1), log)
    run_campaigns(base, head, ruler, cache, tier, cases, a.jobs, a.repeat, log, launcher_args)
    comparison = classify_runs(base, head, ruler)
    res = result.result(comparison, base, head, ruler, tier, cases, a.repeat, repo, started,
                        time.monotonic() - t_start)
    write_outputs(res, a.json, a.markdown, a.report_dir)
    return res["overall"]["exit_status"]


def check_out(base: Side, head: Side, repo: Path | None, log) -> None:
    """Each revision's worktree in the cache (made once, reused)."""
    for s in (base, head):
        if s.kind == "revision":
            s.source = s.folder / "src"
            with revisions.locked(s.folder / "worktree.lock"):
                revisions.worktree(repo, s.commit, s.source, log)


def choose_ruler(base: Side, head: Side, repo: Path | None) -> Ruler | None:
    """HEAD's ruler; this checkout's when HEAD is a stored baseline; none when
    both sides are baselines (nothing runs)."""
    if all(s.kind == "baseline" for s in (base, head)):
        return None
    if head.kind != "baseline":
        return read_ruler(head.source, head.state, f"HEAD's ({head.spec}, {head.state})")
    state, _ = revisions.tree_state(repo) if repo else ("unknown", False)
    ruler = read_ruler(ROOT, state, f"this checkout's ({ROOT}, {state}): HEAD is a "
                                    f"stored baseline")
    base.notes.append("HEAD is a stored baseline: BASE is judged by the ruler of the "
                      "checkout that ran the comparison")
    return ruler


def choose_tier(asked: str | None, base: Side, head: Side) -> str:
    """--tier, else a baseline's tier, else the default; a note on a baseline of
    another tier."""
    baseline_tiers = [s.metrics["campaign"].get("tier") for s in (head, base)
                      if s.kind == "baseline"]
    tier = asked or next((t for t in baseline_tiers if t), None) or DEFAULT_TIER
    for s in (base, head):
        if s.kind == "baseline" and s.metrics["campaign"].get("tier") not in (None, tier):
            s.notes.append(f"the baseline is of tier {s.metrics['campaign']['tier']}, "
                           f"not {tier}: runs of one side only are new/removed")
    return tier


def choose_cases(asked: str | None, tier: str, ruler: Ruler | None, base: Side,
                 head: Side) -> list[str] | None:
    """The --cases (upper case), checked against the ruler's catalog (or the
    baselines' runs), with the tier; the baselines' rows cut to them."""
    cases = [c.strip().upper() for c in asked.split(",") if c.strip()] if asked else None
    if ruler is not None:
        if tier not in ruler.tiers:
            raise ValidationError(f"unknown tier {tier!r}; {ruler.root}/validate/tiers.toml "
                                  f"has {', '.join(ruler.tiers)}")
        known = set(ruler.catalog)
    else:
        known = {str(r["case"]).upper() for s in (base, head) for r in s.rows}
    if cases:
        unknown = [c for c in cases if c not in known]
        if unknown:
            raise ValidationError(f"unknown case(s) {', '.join(unknown)}; the catalog has "
                                  f"{', '.join(sorted(known))}")
    for s in (base, head):
        if s.kind == "baseline" and cases:
            s.metrics["runs"] = [r for r in s.rows if str(r["case"]).upper() in cases]
    return cases


def build(base: Side, head: Side, jobs: int, log) -> None:
    """Each side that runs built (or its build reused); a failed build is the
    side's error, and its runs are `failed`."""
    for s in (base, head):
        if s.kind != "baseline":
            state = s.state if s.kind == "tree" else s.commit[:12]
            s.build = revisions.build(s.source, s.folder, state, jobs, log)
            if s.build.error:
                s.error = s.build.error
                log(f"[{s.role}] {s.error} (log {s.build.log})")


def run_campaigns(base: Side, head: Side, ruler: Ruler | None, cache: Path, tier: str,
                  cases: list[str] | None, jobs: int, repeat: int, log,
                  launcher_args: list[str] | None = None) -> None:
    """Each side's campaign, --repeat times, HEAD first: BASE gets HEAD's
    analytic references (and is rescored if they differ from its own)."""
    planner = head.build.sphsw if head.build and not head.error else None
    for i in range(1, repeat + 1):
        for s in (head, base):
            if s.kind == "baseline" or s.error:
                continue
            m = run_campaign(s, ruler, cache, tier, cases, jobs, i, log, planner,
                             launcher_args)
            if i == 1:
                s.metrics, s.metrics_path = m, Path(m["_path"])
                s.made = sum(1 for r in m["runs"] if not r.get("reused"))
                s.reused = len(m["runs"]) - s.made
            else:
                s.repeats.append(m)
            s.campaign_seconds += m["_seconds"]
    if base.kind != "baseline" and not base.error and head.metrics is not None:
        if harmonise_references(base, head, log):
            m = run_campaign(base, ruler, cache, tier, cases, jobs, 1, log, planner,
                             launcher_args)
            base.metrics, base.metrics_path = m, Path(m["_path"])
            base.campaign_seconds += m["_seconds"]


def classify_runs(base: Side, head: Side, ruler: Ruler | None) -> classify.Comparison:
    """Every run matched across the sides and given its class, with its notes,
    the changed classes first."""
    tol = classify.Tolerance()
    # two stored baselines: the round-off tolerances of this checkout's catalog
    comparison = classify.compare(base.rows, head.rows, tol, same_files,
                                  ruler.catalog if ruler else read_catalog(ROOT),
                                  [m["runs"] for m in base.repeats],
                                  [m["runs"] for m in head.repeats])
    comparison.side_failed = bool(base.error or head.error)
    for rc in comparison.runs:
        note = not_available_note(rc, base, head)
        if note:
            rc.notes.append(note)
        for s in (base, head):
            if s.error:
                rc.cls = "failed"
                rc.notes.append(f"{s.role.upper()}: {s.error}")
        if rc.base and rc.head:
            rc.notes += reference_notes(rc.base, rc.head)
            note = settings_note(rc.base, rc.head)
            if note:
                rc.notes.append(note)
    comparison.runs.sort(key=lambda r: classify.CLASSES.index(r.cls))
    return comparison


def not_available_note(rc: classify.RunComparison, base: Side, head: Side) -> str | None:
    """A run of a named scheme on one side only because the other side's solver
    has no --scheme (before 190bf6f): its campaign listed it as skipped, "not
    available" (campaign/command.py), and the note says so."""
    if rc.cls not in ("new", "removed"):
        return None
    row, other = (rc.head, base) if rc.cls == "new" else (rc.base, head)
    if not row or not row.get("scheme"):
        return None
    for s in (other.metrics or {}).get("skipped") or []:
        if s.get("scheme") == row["scheme"] and s.get("case") == row["case"] \
                and s.get("n") in (None, row.get("n")):
            return f"not available in {other.role.upper()}: {s['reason']}"
    return None


def write_outputs(res: dict, json_path: str | None, markdown_path: str | None,
                  report_dir: str | None) -> None:
    """The table on stdout; --json, --markdown and --report-dir as asked."""
    print(terminal.terminal(res))
    if json_path:
        write_atomic(Path(json_path), json.dumps(res, indent=1, allow_nan=False) + "\n")
    if markdown_path:
        write_atomic(Path(markdown_path), report.markdown(res))
    if report_dir:
        report.write_report(Path(report_dir), res)
        print(f"report: {Path(report_dir) / 'index.html'}")


def write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + f".partial.{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "compare", help="compare two revisions' campaigns run by run (a regression gate)",
        description="Run a campaign tier for BASE and HEAD (git revisions, each checked out "
                    "and built once in the compare cache; a working tree such as '.'; or a "
                    "campaign's metrics.json) on HEAD's ruler (validate/, tiers, catalog, "
                    "references) and give each run a class: identical, roundoff, improved, "
                    "regressed, failed, new, removed. Speed is reported apart.",
        epilog="Exit status: 0 nothing regressed or failed, 1 something did, 2 the comparison "
               "could not be made (unknown revision or case, dirty working tree where it "
               "matters, ...). Cache: build/compare/ or $SPHSW_COMPARE_CACHE.")
    p.add_argument("base", metavar="BASE", help="revision, working tree (.) or metrics.json")
    p.add_argument("head", metavar="HEAD", help="revision, working tree (.) or metrics.json")
    p.add_argument("--tier", help=f"campaign tier (default {DEFAULT_TIER}, or a baseline's)")
    p.add_argument("--cases", help="comma-separated case ids (default: the whole tier)")
    p.add_argument("--repeat", type=int, default=1, metavar="K",
                   help="run each side K times for the speed's noise band (default 1: no band)")
    p.add_argument("--jobs", type=int, default=0,
                   help="build jobs and runs in parallel (default: the cores)")
    p.add_argument("--json", metavar="FILE", help="write the comparison as JSON")
    p.add_argument("--markdown", metavar="FILE", help="write a pull-request comment (Markdown)")
    p.add_argument("--report-dir", metavar="DIR",
                   help="write an HTML report (index.html, index.md, compare.json, figures)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    slurm.add_options(p)
