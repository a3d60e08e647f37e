"""The campaign runner: `python3 -m validate campaign --tier smoke|standard|full`.

Reads the case catalog (cases/*.toml) and the tiers (validate/tiers.toml),
plans the runs of the tier, runs those not yet done (sphsw, and
sphsw-spectral as a second method where it is built), scores each against
its reference, checks the catalog's thresholds, builds convergence tables,
writes metrics.json and metrics.csv and the report (report.py), and prints
a PASS/FAIL summary with one row per case.

Run folders, keyed by commit, case, variant, method/resolution and length:

    runs/<commit>[-dirty]/<CASE>/<variant>/<N2562|T42>_<days>d/
        run.nc      the run file (the solver writes it atomically; the
                    spectral model's output is written under *.partial.nc
                    and renamed here)
        run.json    the command, exit status, wall seconds measured here
        run.log     the program's stdout and stderr
    runs/<commit>[-dirty]/<CASE>/<variant>/reference_<days>d.nc
                    analytic reference at the run's output days
                    (`sphsw reference`); spectral references are the stored
                    ones under reference/ (reference.find)

A run whose run.nc exists and whose run.json records the same command is
reused (--force reruns it), so a killed campaign resumes where it stopped.

Statuses of a run (kept apart in the summary):
    PASS    valid (score.py's verdict) and within every applicable threshold
    FAIL    scored, and invalid or over a threshold (a missed threshold)
    ERROR   failed to run or to score (non-zero exit, no output, bad file)
    NOREF   ran, but there is no reference to score it against
    XFAIL   FAIL or ERROR of a case the catalog marks expected_failure
    XPASS   PASS of such a case where its thresholds applied (noted; does
            not fail the campaign)

Catalog thresholds ([thresholds] of a case: a limit per metric key, e.g.
l2_h) apply, as the catalog says, to the last output time of an SPH run at
N = thresholds.particles over the variant's full run length; for other runs
they are reported as not applicable.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import datetime as dt
import json
import math
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import threading
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from . import convergence, reference, score
from .errors import ValidationError

ROOT = Path(__file__).resolve().parent.parent
TIERS_FILE = Path(__file__).resolve().parent / "tiers.toml"
SPECTRAL_CASES = ("W2", "W5", "W6", "GAL", "LSB")
NORMS = score.NORM_KEYS
DRIFTS = tuple(f"{p}{n}_drift" for n in score.DRIFT_NAMES for p in ("", "max_abs_"))
FAILING = ("FAIL", "ERROR")


# ---------------------------------------------------------------- catalog, tiers

def load_catalog(cases_dir: Path) -> list[dict]:
    """The catalog entries (cases/*.toml), W1..W7 first, then the others."""
    entries = []
    for path in sorted(Path(cases_dir).glob("*.toml")):
        with open(path, "rb") as f:
            c = tomllib.load(f)
        c["_file"] = str(path)
        entries.append(c)
    if not entries:
        raise ValidationError(f"no case catalog files {cases_dir}/*.toml")

    def key(c):
        i = str(c["id"])
        return (0 if re.match(r"^W\d", i) else 1, i)
    return sorted(entries, key=key)


def available(c: dict) -> bool:
    return c.get("reference", {}).get("kind") != "unavailable"


def variants(c: dict) -> list[dict]:
    """Variants with the case's run length, output days and reference kind filled in."""
    out = []
    for v in c.get("variants") or [{"name": "default"}]:
        v = dict(v)
        v.setdefault("days", c["run"]["days"])
        v.setdefault("output_days", c["run"]["output_days"] if "days" not in v or
                     v["days"] == c["run"]["days"] else [v["days"]])
        v.setdefault("reference", c["reference"]["kind"])
        out.append(v)
    return out


def load_tiers(path: Path | None = None) -> dict:
    with open(path or TIERS_FILE, "rb") as f:
        return tomllib.load(f)["tiers"]


def tier_settings(tier: dict, case_id: str) -> dict:
    s = {k: v for k, v in tier.items() if k != "case"}
    s.update(tier.get("case", {}).get(case_id, {}))
    return s


# ---------------------------------------------------------------- plan

@dataclass
class Run:
    case: str
    variant: dict               # catalog variant (name, alpha, perturbed, days, ...)
    method: str                 # sph | spectral
    n: int                      # particles or truncation
    days: float
    output_days: list[float]
    folder: Path
    solver_options: dict = field(default_factory=dict)
    reference_kind: str = "analytic"
    catalog: dict = field(default_factory=dict)

    @property
    def resolution(self) -> str:
        return f"{'N' if self.method == 'sph' else 'T'}{self.n}"

    @property
    def run_file(self) -> Path:
        return self.folder / "run.nc"

    @property
    def label(self) -> str:
        return f"{self.case} {self.variant['name']} {self.resolution} {fmt_days(self.days)}d"

    def cost_estimate(self) -> float:
        """Relative cost for scheduling (largest first)."""
        if self.method == "spectral":
            return self.n ** 3 * self.days * 1e-4
        return self.n ** 1.5 * self.days


def fmt_days(d: float) -> str:
    return f"{d:g}"


def variant_slug(v: dict) -> str:
    parts = []
    if "alpha" in v:
        parts.append(f"alpha{float(v['alpha']):.4g}")
    if "perturbed" in v:
        parts.append(f"perturbed{int(bool(v['perturbed']))}")
    return "_".join(parts) or re.sub(r"[^A-Za-z0-9.=-]+", "_", v.get("name", "default"))


def output_days_for(v: dict, days: float) -> list[float]:
    out = [float(d) for d in v["output_days"] if float(d) <= days + 1e-9]
    if not out or abs(out[-1] - days) > 1e-9:
        out.append(float(days))
    return out


def plan(catalog: list[dict], tier: dict, runs_root: Path, cases: list[str] | None,
         spectral_available: bool, particles: list[int] | None = None,
         days_override: float | None = None) -> tuple[list[Run], list[dict]]:
    """(runs, skipped cases with reasons)."""
    runs, skipped = [], []
    want = {c.upper() for c in cases} if cases else None
    for c in catalog:
        cid = str(c["id"])
        if want is not None and cid.upper() not in want:
            continue
        if not available(c):
            skipped.append({"case": cid, "reason": c["reference"].get("reason", "unavailable")})
            continue
        s = tier_settings(tier, cid)
        if s.get("skip"):
            skipped.append({"case": cid, "reason": "not in this tier"})
            continue
        vs = variants(c)
        if s.get("variants", "first") == "first":
            vs = vs[:1]
        ladder = s.get("ladder", "catalog")
        if particles:
            ladder = list(particles)
        elif ladder == "catalog":
            ladder = list(c["resolution"]["ladder"])
        elif ladder == "smallest":
            ladder = list(c["resolution"]["ladder"])[:1]
        by_n = {int(k): float(v) for k, v in (s.get("days_by_particles") or {}).items()}
        solver_opts = dict(c.get("solver", {}))
        for v in vs:
            d = s.get("days", "catalog")
            if days_override is not None:
                d = days_override
            elif d == "catalog":
                d = v["days"]
            elif d == "first-output":
                d = v["output_days"][0]
            d = float(d)
            vfolder = runs_root / cid / variant_slug(v)
            for n in ladder:
                dn = min(d, by_n.get(int(n), d))
                runs.append(Run(cid, v, "sph", int(n), dn, output_days_for(v, dn),
                                vfolder / f"N{int(n)}_{fmt_days(dn)}d", solver_opts,
                                v["reference"], c))
            if spectral_available and cid in SPECTRAL_CASES:
                for t in s.get("spectral", []) if not particles else []:
                    runs.append(Run(cid, v, "spectral", int(t), d, output_days_for(v, d),
                                    vfolder / f"T{int(t)}_{fmt_days(d)}d", {},
                                    v["reference"], c))
    return runs, skipped


# ---------------------------------------------------------------- running

def git(*args) -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def commit_key() -> tuple[str, str, bool]:
    full = git("rev-parse", "HEAD") or "unknown"
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    key = full[:12] + ("-dirty" if dirty else "")
    return full, key, dirty


def variant_args(v: dict, method: str) -> list[str]:
    a = []
    if "alpha" in v:
        a += ["--alpha", repr(float(v["alpha"]))]
    if v.get("perturbed"):
        a += ["--perturbed"] if method == "sph" else ["--perturbed", "1"]
    elif "perturbed" in v and method == "spectral":
        a += ["--perturbed", "0"]
    return a


def days_csv(days) -> str:
    return ",".join(f"{d:g}" for d in days)


# --ranks R > 1: SPH runs are started as `<launcher> -n R sphsw run ...`.
MPI_LAUNCHERS = ("mpirun", "mpiexec")


@dataclass(frozen=True)
class MpiLauncher:
    path: str
    open_mpi: bool      # Open MPI: needs --oversubscribe for more ranks than slots

    def prefix(self, ranks: int, cores: int) -> list[str]:
        """The launcher words before the solver's command ([] for one rank)."""
        if ranks <= 1:
            return []
        cmd = [self.path, "-n", str(ranks)]
        # Open MPI refuses more ranks than slots (by default its count of
        # cores: os.cpu_count() counts hardware threads, so an SMT machine may
        # still refuse R between the two); MPICH's mpiexec oversubscribes
        # without being asked and has no such option.
        if self.open_mpi and ranks > cores:
            cmd.append("--oversubscribe")
        return cmd


def is_open_mpi(version_text: str) -> bool:
    return "Open MPI" in version_text or "OpenRTE" in version_text


def find_mpi_launcher(which=None, version=None) -> MpiLauncher:
    """The first of mpirun, mpiexec on PATH; a ValidationError if neither."""
    which = which or shutil.which
    for name in MPI_LAUNCHERS:
        path = which(name)
        if path:
            text = version(path) if version else launcher_version(path)
            return MpiLauncher(path, is_open_mpi(text))
    raise ValidationError(f"--ranks > 1 runs SPH runs under MPI, but neither "
                          f"{' nor '.join(MPI_LAUNCHERS)} is on PATH (install an MPI, e.g. "
                          f"Debian's openmpi-bin: bash tests/install_dependencies.sh)")


def launcher_version(path: str) -> str:
    try:
        p = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=60)
        return p.stdout + p.stderr
    except (OSError, subprocess.SubprocessError):
        return ""


def parallel_runs(jobs: int, cores: int, ranks: int) -> int:
    """Runs at a time: --jobs (default the cores), at most cores // ranks, at least 1."""
    return max(1, min(jobs or cores, max(1, cores // ranks)))


def failure_lines(log_text: str) -> str:
    """What to quote of a failed run's log: its last 3 lines, or, when the
    program wrote 'error:' lines (under mpirun they come before the
    launcher's own report), the first of those."""
    lines = [x.strip() for x in log_text.strip().splitlines() if x.strip()]
    errors = [x for x in lines if "error:" in x.lower()]
    return errors[0] if errors else " | ".join(lines[-3:])


def run_env(base: dict | None = None, euid: int | None = None) -> dict:
    """The environment of a run: Open MPI's mpirun refuses to run as root
    unless told that it is meant."""
    env = dict(os.environ if base is None else base)
    if (os.geteuid() if euid is None else euid) == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


class Runner:
    def __init__(self, sphsw: Path, spectral: Path | None, ranks: int, force: bool, log,
                 launcher: MpiLauncher | None = None, cores: int | None = None):
        self.sphsw, self.spectral, self.ranks, self.force, self.log = (
            sphsw, spectral, ranks, force, log)
        if ranks > 1 and launcher is None:
            launcher = find_mpi_launcher()
        self.launcher, self.cores = launcher, cores or os.cpu_count() or 1
        self.lock = threading.Lock()
        self.ref_locks: dict[str, threading.Lock] = {}
        self.made: set[str] = set()   # references made by this campaign (--force: once)

    def command(self, r: Run, out: Path) -> list[str]:
        if r.method == "sph":
            cmd = [str(self.sphsw), "run", "-q", "--case", r.case, *variant_args(r.variant, "sph"),
                   "--particles", str(r.n), "--days", f"{r.days:g}",
                   "--output-days", days_csv(r.output_days), "--out", str(out)]
            for k, v in sorted(r.solver_options.items()):
                cmd += [f"--{k.replace('_', '-')}", f"{v:g}"]
            if self.ranks > 1:
                cmd = [*self.launcher.prefix(self.ranks, self.cores), *cmd]
            return cmd
        return [str(self.spectral), "run", "-q", "--threads", "1", "--case", r.case,
                *variant_args(r.variant, "spectral"), "--truncation", str(r.n),
                "--days", f"{r.days:g}", "--output-days", days_csv(r.output_days),
                "--out", str(out)]

    def run(self, r: Run) -> dict:
        """Run (or reuse) one run; returns the run record (run.json)."""
        r.folder.mkdir(parents=True, exist_ok=True)
        record_path = r.folder / "run.json"
        tmp = r.folder / ("run.partial.nc" if r.method == "spectral" else "run.nc")
        cmd = self.command(r, tmp)
        key = shlex.join(cmd)
        if not self.force and r.run_file.exists() and record_path.exists():
            try:
                rec = json.loads(record_path.read_text())
                if rec.get("command") == key and rec.get("exit_status") == 0:
                    rec["reused"] = True
                    return rec
            except (OSError, ValueError):
                pass
        if r.run_file.exists():
            r.run_file.unlink()
        self.log(f"  run   {r.label}")
        t0, start = time.monotonic(), utc_now()
        env = run_env()
        try:
            with open(r.folder / "run.log", "w") as logf:
                p = subprocess.run(cmd, stdout=logf, stderr=subprocess.STDOUT, env=env)
            status = p.returncode
        except OSError as e:
            status, _ = 127, e
        wall = time.monotonic() - t0
        if status == 0 and r.method == "spectral" and tmp.exists():
            # sphsw-spectral writes neither `completed` nor `run_days` (the names
            # validate reads to decide 'finished'); exit 0 means it reached
            # --days, so say so in the file (in a subprocess: HDF5 is not
            # thread-safe, and the main thread reads files meanwhile).
            mark = ("import netCDF4, sys\n"
                    "with netCDF4.Dataset(sys.argv[1], 'a') as d:\n"
                    "    d.setncattr('run_days', float(sys.argv[2])); d.setncattr('completed', 1)\n")
            q = subprocess.run([sys.executable, "-c", mark, str(tmp), repr(r.days)],
                               capture_output=True, text=True)
            if q.returncode == 0:
                os.replace(tmp, r.run_file)
            else:
                status = -2
                with open(r.folder / "run.log", "a") as logf:
                    logf.write(q.stderr)
        rec = {"command": key, "exit_status": status, "wall_seconds_measured": wall,
               "start_utc": start, "end_utc": utc_now(), "reused": False}
        if status == 0 and not r.run_file.exists():
            rec["exit_status"] = -1
            rec["error"] = "exit status 0 but no run file"
        if rec["exit_status"] != 0:
            text = (r.folder / "run.log").read_text(errors="replace")
            rec["error"] = rec.get("error") or f"exit status {status}: {failure_lines(text)}"
        write_json_atomic(record_path, rec)
        return rec

    def analytic_reference(self, r: Run) -> Path:
        """The analytic reference at r's output days (made once per variant and days)."""
        path = r.folder.parent / f"reference_{fmt_days(r.days)}d.nc"
        with self.lock:
            lock = self.ref_locks.setdefault(str(path), threading.Lock())
        with lock:
            if path.exists() and not self.force_ref(path):
                return path
            cmd = [str(self.sphsw), "reference", "--case", r.case, *variant_args(r.variant, "sph"),
                   "--output-days", days_csv(r.output_days), "--out", str(path)]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0 or not path.exists():
                raise ValidationError(f"sphsw reference failed: {p.stderr.strip()}")
            self.made.add(str(path))
            return path

    def force_ref(self, path: Path) -> bool:
        return self.force and str(path) not in self.made


def utc_now() -> str:
    return dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def write_json_atomic(path: Path, obj) -> None:
    tmp = path.with_name(path.name + f".partial.{os.getpid()}")
    tmp.write_text(json.dumps(obj, indent=1, allow_nan=False) + "\n")
    os.replace(tmp, path)


# ---------------------------------------------------------------- scoring

def thresholds_for(r: Run) -> tuple[dict, str | None]:
    """(limits applicable to this run, why not applicable or None)."""
    th = dict(r.catalog.get("thresholds", {}))
    th.pop("expected_failure", None)
    at_n = th.pop("particles", None)
    if not th:
        return {}, "no thresholds in the catalog"
    if r.method != "sph":
        return {}, "thresholds are for SPH runs"
    if at_n is not None and int(at_n) != r.n:
        return {}, f"thresholds at N{int(at_n)}"
    if abs(r.days - float(r.variant["days"])) > 1e-9:
        return {}, f"thresholds at day {float(r.variant['days']):g}"
    return th, None


def expected_failure(r: Run) -> str | None:
    return (r.variant.get("expected_failure")
            or r.catalog.get("thresholds", {}).get("expected_failure") or None)


def score_run(r: Run, rec: dict, runner: Runner, reference_dir: Path) -> dict:
    row = {"case": r.case, "variant": r.variant["name"], "variant_parameters":
           {k: r.variant[k] for k in ("alpha", "perturbed") if k in r.variant},
           "method": r.method, "resolution": r.resolution, "n": r.n, "days": r.days,
           "output_days": r.output_days, "ranks": runner.ranks if r.method == "sph" else 1,
           "run_folder": str(r.folder), "run_file": str(r.run_file),
           "command": rec.get("command"), "reused": rec.get("reused", False),
           "wall_seconds_measured": rec.get("wall_seconds_measured"),
           "reference_kind": r.reference_kind, "reasons": [], "notes": []}
    xfail = expected_failure(r)
    row["expected_failure"] = xfail
    if rec.get("exit_status") != 0:
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"failed to run: {rec.get('error', 'unknown error')}")
        return finish_status(row, xfail)
    try:
        if r.reference_kind == "analytic":
            ref = runner.analytic_reference(r)
        else:
            ref = reference.find({"case": r.case, **row["variant_parameters"]}, reference_dir,
                                 run_days=r.output_days)
        header = reference._header(Path(ref))
        missing = [d for d in r.output_days
                   if header is None or not any(abs(d - t) <= 1e-6 for t in header[1])]
        if missing:
            raise ValidationError(f"reference {ref} has no output at day(s) "
                                  f"{days_csv(missing)}")
    except ValidationError as e:
        row.update(status="NOREF", verdict=None)
        row["notes"].append(f"not scored: {e}")
        cost_only(row, r)
        return finish_status(row, xfail)
    try:
        s = score.jsonable(score.score(r.run_file, ref))
    except ValidationError as e:
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"failed to score: {e}")
        return finish_status(row, xfail)
    for k in ("reference", "time_days", "height_measure", *NORMS, *DRIFTS, "wall_seconds",
              "core_seconds", "steps", "verdict", "stability", "per_time", "drift_series",
              "provenance"):
        row[k] = s.get(k)
    row["reasons"] += s["reasons"]
    row["notes"] += s["notes"]
    limits, why = thresholds_for(r)
    row["thresholds"] = limits
    row["thresholds_note"] = why
    missed = []
    for k, lim in limits.items():
        val = s.get(k)
        if val is None or not (abs(val) <= lim):
            missed.append(f"{k} = {val if val is None else f'{val:.3g}'} > {lim:g}")
    row["thresholds_missed"] = missed
    row["reasons"] += [f"threshold: {m}" for m in missed]
    row["status"] = "PASS" if s["verdict"] == "PASS" and not missed else "FAIL"
    return finish_status(row, xfail)


def cost_only(row: dict, r: Run) -> None:
    try:
        import netCDF4
        with netCDF4.Dataset(r.run_file) as d:
            for k in ("wall_seconds", "core_seconds", "steps"):
                row[k] = float(d.getncattr(k)) if k in d.ncattrs() else None
            row["provenance"] = {k: score.jsonable(d.getncattr(k))
                                 for k in score.PROVENANCE_KEYS if k in d.ncattrs()}
    except OSError:
        pass


def finish_status(row: dict, xfail: str | None) -> dict:
    """Expected failures: FAIL/ERROR -> XFAIL; PASS -> XPASS only where the catalog's
    thresholds applied (a valid run outside them stays PASS, with the note)."""
    if xfail:
        if row["status"] in FAILING:
            row["status"] = "XFAIL"
        elif row["status"] == "PASS" and row.get("thresholds"):
            row["status"] = "XPASS"
        row["notes"].append(f"expected failure (catalog): {xfail}")
    return row


# ---------------------------------------------------------------- tables

def convergence_tables(rows: list[dict]) -> list[dict]:
    """One table per (case, variant, method) with >= 2 scored resolutions, per norm of h
    and wind, at the last output day every rung has."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        if r.get("per_time"):
            groups.setdefault((r["case"], r["variant"], r["method"]), []).append(r)
    out = []
    for (case, variant, method), rs in groups.items():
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
        t = {"case": case, "variant": variant, "method": method, "time_days": day,
             "tables": {}, "pass": True, "reasons": []}
        for m in ("l1_h", "l2_h", "linf_h", "l2_wind"):
            entries = []
            for r in rs:
                p = next(p for p in r["per_time"] if round(p["time_days"], 6) == day)
                entries.append((r["resolution"], math.nan if p[m] is None else p[m]))
            tab = score.jsonable(convergence.table(entries, m))
            t["tables"][m] = tab
            if m == "l2_h" and not tab["pass"]:
                t["pass"] = False
                t["reasons"] += tab["reasons"]
        t["core_seconds"] = [r.get("core_seconds") for r in sorted(rs, key=lambda r: r["n"])]
        out.append(t)
    return out


def case_summary(rows: list[dict], conv: list[dict], skipped: list[dict]) -> list[dict]:
    out = []
    order = []
    for r in rows:
        if r["case"] not in order:
            order.append(r["case"])
    for cid in order:
        rs = [r for r in rows if r["case"] == cid]
        counts = {}
        for r in rs:
            counts[r["status"]] = counts.get(r["status"], 0) + 1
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
        else:
            status = "NOREF"
        sph = [r for r in rs if r["method"] == "sph" and r.get("l2_h") is not None]
        head = max(sph, key=lambda r: (r["n"], r["days"]), default=None)
        out.append({
            "case": cid, "status": status, "runs": len(rs), "counts": counts,
            "wall_seconds": sum(r.get("wall_seconds_measured") or 0.0 for r in rs),
            "core_seconds": sum(r.get("core_seconds") or 0.0 for r in rs),
            "headline": None if head is None else {
                "resolution": head["resolution"], "variant": head["variant"],
                "time_days": head["time_days"], "l2_h": head["l2_h"],
                "energy_drift": head.get("energy_drift")},
            "convergence_failures": [x for c in conv_fail for x in c["reasons"]],
            "reasons": sorted({x for r in rs for x in r["reasons"]}
                              | {x for r in rs if r["status"] == "NOREF" for x in r["notes"]}),
        })
    for s in skipped:
        out.append({"case": s["case"], "status": "SKIP", "runs": 0, "counts": {},
                    "wall_seconds": 0.0, "core_seconds": 0.0, "headline": None,
                    "convergence_failures": [], "reasons": [s["reason"]]})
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


def machine() -> dict:
    cpu = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy
    return {"host": platform.node(), "system": f"{platform.system()} {platform.release()}",
            "machine": platform.machine(), "cpu": cpu, "cores": os.cpu_count(),
            "python": platform.python_version(), "numpy": numpy.__version__}


# ---------------------------------------------------------------- main

def main(a) -> int:
    t_start, started = time.monotonic(), utc_now()
    cases_dir = Path(a.cases_dir) if a.cases_dir else ROOT / "cases"
    tiers = load_tiers(Path(a.tiers) if a.tiers else None)
    if a.tier not in tiers:
        raise ValidationError(f"unknown tier {a.tier!r}; tiers: {', '.join(tiers)}")
    tier = tiers[a.tier]
    sphsw = Path(a.sphsw) if a.sphsw else ROOT / "build" / "solver" / "sphsw"
    if not sphsw.exists():
        raise ValidationError(f"no solver at {sphsw}: build it first (bash tests/build.sh)")
    spectral = Path(a.spectral) if a.spectral else ROOT / "build" / "reference" / "spectral" / "sphsw-spectral"
    notes = []
    if a.no_spectral:
        spectral_ok = False
        notes.append("spectral model not run (--no-spectral)")
    else:
        spectral_ok = spectral.exists()
        if not spectral_ok:
            notes.append(f"spectral model not built ({spectral}): no second method in the "
                         f"speed-against-error plot")
    full, key, dirty = commit_key()
    if a.runs_key:
        key = a.runs_key
    runs_root = Path(a.out).resolve() / key
    campaign_id = a.campaign_id or f"{a.tier}-{key}"
    report_dir = Path(a.report_dir).resolve() / campaign_id
    catalog = load_catalog(cases_dir)
    cases = [c for c in a.cases.split(",") if c] if a.cases else None
    particles = [int(x) for x in a.particles.split(",")] if a.particles else None
    runs, skipped = plan(catalog, tier, runs_root, cases, spectral_ok, particles, a.days)
    if not runs:
        raise ValidationError("the tier selects no runs")
    cores = os.cpu_count() or 1
    ranks = max(1, a.ranks)
    jobs = parallel_runs(a.jobs, cores, ranks)
    launcher = find_mpi_launcher() if ranks > 1 else None
    log = (lambda s: print(s, flush=True)) if not a.quiet else (lambda s: None)
    log(f"campaign {campaign_id}: tier {a.tier}, {len(runs)} runs, {jobs} in parallel, "
        f"{ranks} rank(s) each; runs in {runs_root}")
    if launcher:
        log(f"  SPH runs under {shlex.join(launcher.prefix(ranks, cores))}"
            + (f" ({ranks} ranks > {cores} cores)" if ranks > cores else ""))
    for n in notes:
        log(f"  note: {n}")
    runner = Runner(sphsw, spectral if spectral_ok else None, ranks, a.force, log, launcher, cores)
    ref_dir = Path(a.reference_dir) if a.reference_dir else ROOT / "reference"

    # Runs (subprocesses) in worker threads; reading netCDF (HDF5, not
    # thread-safe) only here in the main thread, as the runs finish.
    def job(r: Run) -> dict:
        rec = runner.run(r)
        if rec.get("exit_status") == 0 and r.reference_kind == "analytic":
            try:
                runner.analytic_reference(r)
            except ValidationError:
                pass  # reported when scoring
        return rec

    def scored(r: Run, rec: dict) -> dict:
        row = score_run(r, rec, runner, ref_dir)
        tag = "reused" if row["reused"] else f"{row['wall_seconds_measured'] or 0:.1f} s"
        l2 = row.get("l2_h")
        log(f"  {row['status']:<5} {r.label:<34} l2(h) {'-' if l2 is None else f'{l2:.3e}'}"
            f"  ({tag})")
        return row

    order = sorted(range(len(runs)), key=lambda i: -runs[i].cost_estimate())
    results: dict[int, dict] = {}
    with cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        futs = {ex.submit(job, runs[i]): i for i in order}
        for f in cf.as_completed(futs):
            i = futs[f]
            results[i] = scored(runs[i], f.result())
    rows = [results[i] for i in range(len(runs))]
    conv = convergence_tables(rows)
    summary = case_summary(rows, conv, skipped)
    ended = utc_now()
    metrics = {
        "campaign": {
            "id": campaign_id, "tier": a.tier, "description": tier.get("description", ""),
            "commit": full, "commit_key": key, "dirty": dirty, "runs_dir": str(runs_root),
            "start_utc": started, "end_utc": ended,
            "wall_seconds": time.monotonic() - t_start, "jobs": jobs, "ranks": ranks,
            "machine": machine(), "solver": str(sphsw),
            "spectral": str(spectral) if spectral_ok else None, "notes": notes,
            "command_line": shlex.join([sys.executable, "-m", "validate", *sys.argv[1:]]),
        },
        "cases": summary, "convergence": conv, "runs": rows,
    }
    report_dir.mkdir(parents=True, exist_ok=True)
    write_json_atomic(report_dir / "metrics.json", metrics)
    write_csv(report_dir / "metrics.csv", rows)
    if not a.no_report:
        from . import report
        report.write(report_dir, metrics)
    print_summary(metrics, report_dir, a.no_report)
    bad = [s for s in summary if s["status"] in FAILING]
    return 1 if bad else 0


def print_summary(m: dict, report_dir: Path, no_report: bool) -> None:
    c = m["campaign"]
    print(f"\n{'case':<6} {'status':<6} {'runs':>4} {'wall s':>8} {'core s':>8}  "
          f"{'headline l2(h)':<34} reasons")
    for s in m["cases"]:
        h = s["headline"]
        head = "-" if not h or h["l2_h"] is None else (
            f"{h['l2_h']:.3e} ({h['resolution']}, day {h['time_days']:g})")
        why = "; ".join(s["reasons"] + s["convergence_failures"])
        print(f"{s['case']:<6} {s['status']:<6} {s['runs']:>4} {s['wall_seconds']:>8.1f} "
              f"{s['core_seconds']:>8.1f}  {head:<34} {why[:120]}")
    counts = {}
    for r in m["runs"]:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    err = [r for r in m["runs"] if r["status"] == "ERROR"]
    fail = [r for r in m["runs"] if r["status"] == "FAIL"]
    if err:
        print("\nFailed to run or score:")
        for r in err:
            print(f"  {r['case']} {r['variant']} {r['resolution']}: {'; '.join(r['reasons'])}")
    if fail:
        print("\nMissed thresholds or invalid:")
        for r in fail:
            print(f"  {r['case']} {r['variant']} {r['resolution']}: {'; '.join(r['reasons'])}")
    overall = "FAIL" if any(s["status"] in FAILING for s in m["cases"]) else "PASS"
    print(f"\n{overall}: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
          + f" runs; campaign {c['id']} took {c['wall_seconds']:.0f} s")
    print(f"metrics: {report_dir / 'metrics.json'}")
    if not no_report:
        print(f"report:  {report_dir / 'index.html'}  ({report_dir / 'index.md'})")


def add_parser(sub) -> None:
    p = sub.add_parser("campaign", help="run a tier of the verification campaign and report",
                       description="Run a campaign tier (validate/tiers.toml) over the case "
                                   "catalog (cases/*.toml), score every run, write "
                                   "metrics.json/csv and reports/<campaign-id>/index.{md,html}.",
                       epilog="Exit status: 0 no case FAIL or ERROR (expected failures and "
                              "missing references do not count), 1 otherwise, 2 bad input.")
    p.add_argument("--tier", required=True, help="smoke | standard | full (validate/tiers.toml)")
    p.add_argument("--force", action="store_true", help="rerun runs already done")
    p.add_argument("--jobs", type=int, default=0, help="runs in parallel (default: the cores)")
    p.add_argument("--ranks", type=int, default=1,
                   help="MPI ranks per SPH run (default 1): R > 1 starts each SPH run as "
                        "mpirun -n R (or mpiexec; --oversubscribe with Open MPI when R "
                        "exceeds the cores) and runs cores // R of them in parallel")
    p.add_argument("--out", default=str(ROOT / "runs"), help="runs directory (default runs/)")
    p.add_argument("--report-dir", default=str(ROOT / "reports"),
                   help="reports directory (default reports/): writes <campaign-id>/ in it")
    p.add_argument("--campaign-id", help="default <tier>-<commit>[-dirty]")
    p.add_argument("--runs-key", help="run folder key instead of <commit12>[-dirty], to reuse "
                                      "the runs of another commit (e.g. after a commit that "
                                      "changed only the catalog or the docs)")
    p.add_argument("--cases", help="comma-separated case ids (default: every available case)")
    p.add_argument("--particles", help="comma-separated particle counts instead of the tier's "
                                       "ladder (no spectral runs then)")
    p.add_argument("--days", type=float, help="run length instead of the tier's")
    p.add_argument("--tiers", help="tiers file (default validate/tiers.toml)")
    p.add_argument("--cases-dir", help="catalog directory (default cases/)")
    p.add_argument("--reference-dir", help="stored references (default reference/)")
    p.add_argument("--sphsw", help="solver (default build/solver/sphsw)")
    p.add_argument("--spectral", help="spectral model (default build/reference/spectral/sphsw-spectral)")
    p.add_argument("--no-spectral", action="store_true", help="do not run the spectral model")
    p.add_argument("--no-report", action="store_true", help="metrics only, no report")
    p.add_argument("--quiet", action="store_true", help="summary only")
