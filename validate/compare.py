"""`python3 -m validate compare BASE HEAD`: two revisions' campaigns, run by run.

    python3 -m validate compare BASE HEAD [--tier T] [--cases IDS] [--repeat K]
                            [--json FILE] [--markdown FILE] [--report-dir DIR]

BASE and HEAD are each
  - a git revision of this repository (branch, tag, sha, HEAD~3, main): it is
    checked out in its own worktree and built in its own build folder, both
    cached per commit (revisions.py);
  - a directory: a working tree as it is, uncommitted edits included (`.`);
    a clean one is its commit;
  - a campaign's metrics.json: a stored baseline, compared as it was scored.

Each side that is not a baseline runs the tier (smoke by default) with the
campaign's command line (`python3 -m validate campaign`), its own sphsw and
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
again runs nothing (it only rescores). A ruler whose campaign predates
--runs-key (446f0d6) keys its run folders by its own commit: then
<cache>/runs-legacy/<state>-<digest>/<ruler commit>/.

Exit status: 0 nothing regressed or failed, 1 something did, 2 the
comparison could not be made (unknown revision, file or case, a dirty
working tree where it matters, a campaign that refused its arguments).
"""

from __future__ import annotations

import hashlib
import json
import os
import shlex
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from . import bitwise, classify, revisions
from .errors import ValidationError

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_TIER = "smoke"
# Catalog tables no solver reads: left out of the catalog digest of the run key.
JUDGING_TABLES = ("title", "source", "reference", "resolution", "thresholds", "compare")


@dataclass
class Side:
    role: str                       # base | head
    spec: str                       # as given
    kind: str                       # revision | tree | baseline
    commit: str | None = None
    state: str | None = None        # commit12 | commit12-dirty-hash8
    source: Path | None = None      # the tree built (and, for HEAD, the ruler)
    folder: Path | None = None      # its cache folder
    build: revisions.Build | None = None
    metrics: dict | None = None
    metrics_path: Path | None = None
    repeats: list[dict] = field(default_factory=list)
    error: str | None = None
    campaign_seconds: float = 0.0
    made: int = 0
    reused: int = 0
    notes: list[str] = field(default_factory=list)

    @property
    def rows(self) -> list[dict]:
        return [] if self.metrics is None else self.metrics.get("runs", [])

    @property
    def short(self) -> str:
        if self.kind == "baseline":
            return str(self.metrics_path)
        return self.state or self.spec


# ---------------------------------------------------------------- sides

def load_metrics(path: Path) -> dict:
    try:
        m = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ValidationError(f"{path}: not a readable JSON file ({e})")
    if not isinstance(m, dict) or not isinstance(m.get("runs"), list) or "campaign" not in m:
        raise ValidationError(f"{path}: not a campaign's metrics.json (no 'campaign' and 'runs')")
    for r in m["runs"]:
        if not all(k in r for k in ("case", "variant", "method", "resolution", "days")):
            raise ValidationError(f"{path}: a run without case, variant, method, resolution, days")
    from . import metrics_paths
    # its paths are relative to its folder; a baseline kept apart finds its runs in
    # runs/ or in the comparison cache
    root = Path(__file__).resolve().parent.parent
    search = [root / "runs", revisions.cache_root(root) / "runs"]
    return metrics_paths.resolve(m, path.parent, search)


def parse_side(spec: str, role: str, repo: Path | None, cache: Path) -> Side:
    p = Path(spec)
    if p.is_file():
        s = Side(role, spec, "baseline", metrics_path=p.resolve())
        s.metrics = load_metrics(p)
        c = s.metrics["campaign"]
        s.commit, s.state = c.get("commit"), c.get("commit_key")
        return s
    if p.is_dir():
        top = revisions.repository(p)
        if top is None:
            raise ValidationError(f"{spec}: a directory but not a git working tree")
        state, dirty = revisions.tree_state(top)
        commit = revisions.head_commit(top)
        if not dirty:     # a clean tree is its commit
            return Side(role, spec, "revision", commit, commit[:12], folder=cache / commit[:12])
        return Side(role, spec, "tree", commit, state, top, revisions.tree_folder(cache, top))
    if repo is None:
        raise ValidationError(f"{spec}: no such file or directory (and {ROOT} is not in a git "
                              f"repository, so revisions cannot be compared)")
    commit = revisions.resolve(repo, spec)
    if commit is None:
        raise ValidationError(f"unknown revision {spec!r}: not a commit of {repo}, nor a "
                              f"metrics.json or a working tree")
    if commit == revisions.head_commit(repo):
        changed = revisions.relevant_changes(repo)
        if changed:
            more = f" and {len(changed) - 3} more" if len(changed) > 3 else ""
            raise ValidationError(
                f"{spec} is the commit checked out in {repo}, whose working tree has "
                f"uncommitted changes ({', '.join(changed[:3])}{more}) that {spec} does not "
                f"include: commit or stash them, or compare the working tree as it is with '.'")
    return Side(role, spec, "revision", commit, commit[:12], folder=cache / commit[:12])


def subject(repo: Path | None, commit: str | None) -> str:
    if repo is None or not commit:
        return ""
    return revisions.git(repo, "log", "-1", "--format=%s", commit, check=False)[:100]


# ---------------------------------------------------------------- ruler

@dataclass
class Ruler:
    root: Path
    state: str
    what: str                        # for the reader: whose ruler this is
    tiers: dict
    catalog: dict[str, dict]         # case id -> catalog table
    digest: str                      # of the parsed catalog
    legacy: bool = False             # campaign without --runs-key
    catalog_sphsw: bool = False      # campaign with --catalog-sphsw


def read_catalog(root: Path) -> dict[str, dict]:
    """Case id (upper case) -> the parsed cases/<id>.toml of a tree."""
    catalog = {}
    for path in sorted((root / "cases").glob("*.toml")):
        try:
            with open(path, "rb") as f:
                c = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise ValidationError(f"{path}: {e}")
        catalog[str(c.get("id", path.stem)).upper()] = c
    return catalog


def read_ruler(root: Path, state: str, what: str) -> Ruler:
    try:
        with open(root / "validate" / "tiers.toml", "rb") as f:
            tiers = tomllib.load(f)["tiers"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        raise ValidationError(f"{root}/validate/tiers.toml: cannot read the tiers ({e})")
    catalog = read_catalog(root)
    if not catalog:
        raise ValidationError(f"no case catalog in {root}/cases")
    # What a solver could read from the catalog: everything but the tables that only
    # plan runs (the command line carries the run's N and days) or judge them.
    inputs = {k: {t: v for t, v in c.items() if t not in JUDGING_TABLES}
              for k, c in catalog.items()}
    digest = hashlib.sha256(json.dumps(inputs, sort_keys=True, default=str).encode()).hexdigest()
    help_text = subprocess.run([sys.executable, "-m", "validate", "campaign", "--help"],
                               cwd=root, env=campaign_env(root), capture_output=True,
                               text=True).stdout
    if "--tier" not in help_text:
        raise ValidationError(f"{root}: `python3 -m validate campaign --help` does not run there")
    return Ruler(root, state, what, tiers, catalog, digest[:8], "--runs-key" not in help_text,
                 "--catalog-sphsw" in help_text)


def campaign_env(ruler_root: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ruler_root)
    env["SPHSW_CATALOG_DIR"] = str(ruler_root / "cases")
    return env


# ---------------------------------------------------------------- campaigns

def run_campaign(side: Side, ruler: Ruler, cache: Path, tier: str, cases: list[str] | None,
                 jobs: int, repeat: int, log, planner: Path | None = None) -> dict:
    """Run (or reuse) the tier for one side; returns its metrics. planner: the solver
    whose reading of the catalog plans the runs (HEAD's), where the campaign has
    --catalog-sphsw (since the campaign reads the catalog through the solver)."""
    key = f"{side.state}-{ruler.digest}" + ("" if repeat == 1 else f"-r{repeat}")
    cid = f"{key}-{tier}" + (f"-{'+'.join(cases)}" if cases else "")
    report_dir = cache / "campaigns" / ruler.state
    report_dir.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "validate", "campaign", "--tier", tier,
           "--sphsw", str(side.build.sphsw), "--report-dir", str(report_dir),
           "--campaign-id", cid, "--no-report"]
    if ruler.legacy:
        cmd += ["--out", str(cache / "runs-legacy" / key)]
    else:
        cmd += ["--out", str(cache / "runs"), "--runs-key", key]
    cmd += ["--spectral", str(side.build.spectral)] if side.build.spectral else ["--no-spectral"]
    if planner is not None and ruler.catalog_sphsw:
        cmd += ["--catalog-sphsw", str(planner)]
    if cases:
        cmd += ["--cases", ",".join(cases)]
    if jobs:
        cmd += ["--jobs", str(jobs)]
    logf = report_dir / f"{cid}.log"
    tag = f"[{side.role}{'' if repeat == 1 else f' repeat {repeat}'}]"
    t0 = time.monotonic()
    with revisions.locked(cache / "runs" / f"{key}.lock"), open(logf, "w") as out:
        out.write(f"$ {shlex.join(cmd)}\n")
        out.flush()
        p = subprocess.Popen(cmd, cwd=ruler.root, env=campaign_env(ruler.root),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for line in p.stdout:
            out.write(line)
            if line.startswith("  run "):
                log(f"{tag} {line.strip()}")
        err = p.stderr.read()
        out.write(err)
        rc = p.wait()
    seconds = time.monotonic() - t0
    path = report_dir / cid / "metrics.json"
    if rc not in (0, 1) or not path.exists():
        why = err.strip().splitlines()[-1] if err.strip() else f"exit status {rc}"
        raise ValidationError(f"the {side.role} campaign ({side.short}) did not run: {why} "
                              f"(log {logf})")
    m = load_metrics(path)
    m["_path"] = str(path)
    m["_seconds"] = seconds
    made = sum(1 for r in m["runs"] if not r.get("reused"))
    log(f"{tag} campaign {tier}: {len(m['runs'])} runs ({made} made, "
        f"{len(m['runs']) - made} reused) in {seconds:.0f} s")
    return m


def harmonise_references(base: Side, head: Side, log) -> int:
    """Where BASE's run was scored against an analytic reference file that its own
    `sphsw reference` made and that differs from HEAD's, put HEAD's in its place
    (the campaign reuses a reference file that exists). Returns how many."""
    import shutil
    h = {classify.run_key(r): r for r in head.rows}
    runs_dir = Path(base.metrics["campaign"].get("runs_dir") or "/nonexistent")
    n = 0
    for r in base.rows:
        o = h.get(classify.run_key(r))
        if not o or not r.get("reference") or not o.get("reference"):
            continue
        fb, fh = Path(r["reference"]), Path(o["reference"])
        if fb == fh or not fb.exists() or not fh.exists() or runs_dir not in fb.parents:
            continue
        if not same_values(fb, fh):
            tmp = fb.with_name(fb.name + ".partial")
            shutil.copyfile(fh, tmp)
            os.replace(tmp, fb)
            n += 1
    if n:
        log(f"[base] {n} analytic reference file(s) differ from HEAD's: HEAD's put in their "
            f"place, rescoring")
    return n


def same_values(a, b) -> bool:
    """Two reference files with the same values (their provenance aside)."""
    try:
        return bitwise.compare_files(a, b, skip=(), attributes=False).equal
    except ValidationError:
        return False


def reference_notes(base_row: dict, head_row: dict) -> list[str]:
    a, b = base_row.get("reference"), head_row.get("reference")
    if not a or not b or a == b or not Path(a).exists() or not Path(b).exists():
        return []
    if same_values(a, b):
        return []
    return [f"scored against different reference files ({a} and {b})"]


# ---------------------------------------------------------------- identical

def same_files(b: dict, h: dict):
    """(True | False | None, note): whether the two runs' files hold the same values."""
    fb, fh = b.get("run_file"), h.get("run_file")
    for row, f in ((b, fb), (h, fh)):
        if not f:
            return None, None
        if not Path(f).exists():
            return None, f"run file {f} is gone: values not compared bitwise"
        stale = rewritten(row, f)
        if stale:
            return None, stale
    try:
        c = bitwise.compare_files(fb, fh, attributes=False)
    except ValidationError as e:
        return None, f"run files not compared bitwise: {e}"
    if c.equal:
        return True, None
    names = [x.split(":")[0] for x in c.differences()]
    more = f" and {len(names) - 4} more" if len(names) > 4 else ""
    return False, f"values differ in {', '.join(names[:4])}{more}"


# Run-file attributes that record a run's scheme settings (sphsw run): a
# difference means the two sides did not run the same settings (e.g. a BASE
# solver that predates the catalog's [solver] settings being applied by the
# solver itself runs with its defaults), which the reader must know.
SETTING_ATTRIBUTES = ("eta", "cfl", "kernel", "pressure_gradient", "viscosity_alpha",
                      "viscosity_beta", "viscosity_switch", "particle_set", "contact_radius",
                      "contact_strength", "skin", "diagnostics_every")


def settings_note(b: dict, h: dict) -> str | None:
    import netCDF4
    values = []
    for row in (b, h):
        f = row.get("run_file")
        if not f or not Path(f).exists():
            return None
        try:
            with netCDF4.Dataset(f) as d:
                values.append({k: d.getncattr(k) for k in SETTING_ATTRIBUTES if k in d.ncattrs()})
        except OSError:
            return None
    diff = [f"{k} {values[0][k]} -> {values[1][k]}" for k in SETTING_ATTRIBUTES
            if k in values[0] and k in values[1] and str(values[0][k]) != str(values[1][k])]
    return f"run settings differ: {', '.join(diff)}" if diff else None


def rewritten(row: dict, path: str) -> str | None:
    """A note if the file is not the one the row was scored from (a later run
    replaced it: its start time differs from the row's provenance)."""
    want = (row.get("provenance") or {}).get("start_utc")
    if not want:
        return None
    import netCDF4
    try:
        with netCDF4.Dataset(path) as d:
            got = d.getncattr("start_utc") if "start_utc" in d.ncattrs() else None
    except OSError:
        return f"run file {path} unreadable"
    if got is not None and str(got) != str(want):
        return f"run file {path} was rewritten after it was scored: values not compared bitwise"
    return None


# ---------------------------------------------------------------- main

def main(a) -> int:
    from . import compare_report
    t_start = time.monotonic()
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    log = (lambda s: None) if a.quiet else (lambda s: print(f"compare: {s}", file=sys.stderr,
                                                           flush=True))
    if a.repeat < 1:
        raise ValidationError(f"--repeat {a.repeat}: needs at least 1")
    repo = revisions.repository(ROOT)
    cache = revisions.cache_root(repo or ROOT)
    base = parse_side(a.base, "base", repo, cache)
    head = parse_side(a.head, "head", repo, cache)
    sides = (base, head)
    for s in sides:
        if s.kind == "revision":
            s.source = s.folder / "src"
            with revisions.locked(s.folder / "worktree.lock"):
                revisions.worktree(repo, s.commit, s.source, log)

    # the ruler
    need_campaign = any(s.kind != "baseline" for s in sides)
    ruler = None
    if need_campaign:
        if head.kind != "baseline":
            ruler = read_ruler(head.source, head.state, f"HEAD's ({head.spec}, {head.state})")
        else:
            state, _ = revisions.tree_state(repo) if repo else ("unknown", False)
            ruler = read_ruler(ROOT, state, f"this checkout's ({ROOT}, {state}): HEAD is a "
                                            f"stored baseline")
            base.notes.append("HEAD is a stored baseline: BASE is judged by the ruler of the "
                              "checkout that ran the comparison")
    baseline_tiers = [s.metrics["campaign"].get("tier") for s in (head, base)
                      if s.kind == "baseline"]
    tier = a.tier or next((t for t in baseline_tiers if t), None) or DEFAULT_TIER
    for s in sides:
        if s.kind == "baseline" and s.metrics["campaign"].get("tier") not in (None, tier):
            s.notes.append(f"the baseline is of tier {s.metrics['campaign']['tier']}, "
                           f"not {tier}: runs of one side only are new/removed")
    cases = [c.strip().upper() for c in a.cases.split(",") if c.strip()] if a.cases else None
    if ruler is not None:
        if tier not in ruler.tiers:
            raise ValidationError(f"unknown tier {tier!r}; {ruler.root}/validate/tiers.toml "
                                  f"has {', '.join(ruler.tiers)}")
        known = set(ruler.catalog)
    else:
        known = {str(r["case"]).upper() for s in sides for r in s.rows}
    if cases:
        unknown = [c for c in cases if c not in known]
        if unknown:
            raise ValidationError(f"unknown case(s) {', '.join(unknown)}; the catalog has "
                                  f"{', '.join(sorted(known))}")
    for s in sides:
        if s.kind == "baseline" and cases:
            s.metrics["runs"] = [r for r in s.rows if str(r["case"]).upper() in cases]

    # builds, then the campaigns (HEAD first: BASE gets HEAD's analytic references)
    jobs = a.jobs or (os.cpu_count() or 1)
    for s in sides:
        if s.kind != "baseline":
            state = s.state if s.kind == "tree" else s.commit[:12]
            s.build = revisions.build(s.source, s.folder, state, jobs, log)
            if s.build.error:
                s.error = s.build.error
                log(f"[{s.role}] {s.error} (log {s.build.log})")
    planner = head.build.sphsw if head.build and not head.error else None
    for i in range(1, a.repeat + 1):
        for s in (head, base):
            if s.kind == "baseline" or s.error:
                continue
            m = run_campaign(s, ruler, cache, tier, cases, a.jobs, i, log, planner)
            if i == 1:
                s.metrics, s.metrics_path = m, Path(m["_path"])
                s.made = sum(1 for r in m["runs"] if not r.get("reused"))
                s.reused = len(m["runs"]) - s.made
            else:
                s.repeats.append(m)
            s.campaign_seconds += m["_seconds"]
    if base.kind != "baseline" and not base.error and head.metrics is not None:
        if harmonise_references(base, head, log):
            m = run_campaign(base, ruler, cache, tier, cases, a.jobs, 1, log, planner)
            base.metrics, base.metrics_path = m, Path(m["_path"])
            base.campaign_seconds += m["_seconds"]

    tol = classify.Tolerance()
    # two stored baselines: the round-off tolerances of this checkout's catalog
    comparison = classify.compare(base.rows, head.rows, tol, same_files,
                                  ruler.catalog if ruler else read_catalog(ROOT),
                                  [m["runs"] for m in base.repeats],
                                  [m["runs"] for m in head.repeats])
    for rc in comparison.runs:
        for s in sides:
            if s.error:
                rc.cls = "failed"
                rc.notes.append(f"{s.role.upper()}: {s.error}")
        if rc.base and rc.head:
            rc.notes += reference_notes(rc.base, rc.head)
            note = settings_note(rc.base, rc.head)
            if note:
                rc.notes.append(note)
    comparison.runs.sort(key=lambda r: classify.CLASSES.index(r.cls))

    result = compare_report.result(comparison, base, head, ruler, tier, cases, a.repeat,
                                   repo, started, time.monotonic() - t_start)
    print(compare_report.terminal(result))
    if a.json:
        write_atomic(Path(a.json), json.dumps(result, indent=1, allow_nan=False) + "\n")
    if a.markdown:
        write_atomic(Path(a.markdown), compare_report.markdown(result))
    if a.report_dir:
        compare_report.write_report(Path(a.report_dir), result)
        print(f"report: {Path(a.report_dir) / 'index.html'}")
    return result["overall"]["exit_status"]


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
