"""The campaigns of `validate compare`: each side's tier run (or reused) with
its own programs and the ruler's validate/ package, and the analytic
references made the same on both sides.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import time
from pathlib import Path

from ..errors import ValidationError
from . import bitwise, classify, revisions
from .ruler import Ruler, campaign_env, validate_command
from .sides import Side, load_metrics


def run_campaign(side: Side, ruler: Ruler, cache: Path, tier: str, cases: list[str] | None,
                 jobs: int, repeat: int, log, planner: Path | None = None,
                 launcher_args: list[str] | None = None) -> dict:
    """Run (or reuse) the tier for one side; returns its metrics. planner: the solver
    whose reading of the catalog plans the runs (HEAD's), where the campaign has
    --catalog-sphsw (since the campaign reads the catalog through the solver).
    launcher_args: --launcher slurm and its options, for the campaign."""
    key = f"{side.state}-{ruler.digest}" + ("" if repeat == 1 else f"-r{repeat}")
    cid = f"{key}-{tier}" + (f"-{'+'.join(cases)}" if cases else "")
    report_dir = cache / "campaigns" / ruler.state
    report_dir.mkdir(parents=True, exist_ok=True)
    cmd = validate_command(ruler.root) + ["campaign", "--tier", tier,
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
    cmd += list(launcher_args or [])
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
