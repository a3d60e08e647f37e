"""Other models' scores beside sphsw's and the spectral model's:
`validate report --models MODELS.toml [--campaign METRICS.json] [--out DIR]`.

MODELS.toml (or .json, the same keys) lists each model and its files
(docs/user/scoring.md, "Reporting other models"):

    campaign = "../reports/example-standard/metrics.json"   # optional
    title = "NCAR STSWM beside sphsw"                         # optional

    [[model]]
    name = "STSWM"
    var = "surface=h_surface,u=u,v=v"      # defaults for its runs
    reference = "reference/data/W5_T213.nc"

      [[model.run]]
      file = "stswm_case5_T42_day15_1deg.nc"
      case = "W5"
      resolution = "T42"
      time_days = 15
      core_seconds = 0.6
      run_days = 15

A run's keys: `file` (scored now, as `validate score` scores it) or
`score` (the JSON `validate score` printed); `case` (with `alpha`,
`perturbed`, `variant`), `reference`, `var`, `time_days`, `start_date`
(the options of score); `resolution` (a name only); `core_seconds` (what
the run cost to `run_days`, default its scored day). Keys given on the
model are every run's defaults. Relative paths are from the manifest's
folder. Files of one model, case and resolution at several days (STSWM's
T213 at days 5, 10, 15) are one run, scored at each day.

The reference: `reference` if given; else the stored reference of the case
(reference/, as `validate score` finds one); else the case's exact solution
at the file's points (`--case`).

The report (the campaign report's templates' style, its CSS, sorting
script, convergence tables and figures: report/figures.py): per case a
table of every model's rows with sphsw's and the spectral model's from the
campaign's metrics.json at the same days, each with its reference; error
against cost (core seconds) where given; convergence tables of each
model's ladder (metrics/convergence.py: the spacing from the grids, else
from N.../T... labels) beside the campaign's; scores.json with every row.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tomllib
from pathlib import Path

from .. import locations
from ..errors import ValidationError
from ..files import fields, metrics_paths, reference as references
from ..metrics import commands, convergence, score, uncertainty
from . import figures, folder
from .campaign_report import convergence_text
from .render import embedded_png, number, render, write_files

RUN_KEYS = ("file", "score", "case", "alpha", "perturbed", "variant", "reference", "var",
            "time_days", "start_date", "resolution", "core_seconds", "run_days")
MODEL_KEYS = ("name", "run") + tuple(k for k in RUN_KEYS if k not in ("file", "score"))
TOP_KEYS = ("campaign", "title", "model")
MEASURES = ("l1_h", "l2_h", "linf_h", "l2_wind")
CAMPAIGN_METHODS = {"sph": "sphsw (SPH)", "spectral": "sphsw-spectral"}
# Days of two rows are the same output day to this (metrics.json rounds to 1e-6).
DAY_DIGITS = 6


def read_manifest(path: Path) -> dict:
    path = Path(path)
    try:
        text = path.read_bytes()
        m = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text.decode())
    except (OSError, ValueError, tomllib.TOMLDecodeError) as e:
        raise ValidationError(f"{path}: cannot read the models' manifest ({e})") from None
    if not isinstance(m, dict) or not isinstance(m.get("model"), list) or not m["model"]:
        raise ValidationError(f"{path}: no [[model]] table")
    unknown = set(m) - set(TOP_KEYS)
    if unknown:
        raise ValidationError(f"{path}: unknown key(s) {', '.join(sorted(unknown))} "
                              f"(known: {', '.join(TOP_KEYS)})")
    for k, model in enumerate(m["model"]):
        where = f"{path}: model {model.get('name') or k + 1}"
        if not model.get("name"):
            raise ValidationError(f"{where}: no name")
        bad = set(model) - set(MODEL_KEYS)
        if bad:
            raise ValidationError(f"{where}: unknown key(s) {', '.join(sorted(bad))}")
        if not isinstance(model.get("run"), list) or not model["run"]:
            raise ValidationError(f"{where}: no [[model.run]] table")
        for run in model["run"]:
            bad = set(run) - set(RUN_KEYS)
            if bad:
                raise ValidationError(f"{where}: unknown run key(s) {', '.join(sorted(bad))}")
            if ("file" in run) == ("score" in run):
                raise ValidationError(f"{where}: each run gives `file` or `score`, one of them")
    return m


def _path(value, base: Path) -> str | None:
    if value in (None, ""):
        return None
    p = Path(os.path.expanduser(str(value)))
    return os.path.normpath(p if p.is_absolute() else base / p)


def _var(value) -> dict | None:
    if value is None:
        return None
    if isinstance(value, dict):
        return {str(k): str(v) for k, v in value.items()}
    return fields.parse_names(str(value)) or None


def _identity(run: dict) -> dict:
    return {"case": run.get("case"), "alpha": run.get("alpha"),
            "perturbed": 1 if run.get("perturbed") else None, "variant": run.get("variant")}


def score_run(run: dict, base: Path, catalog=None) -> dict:
    """One manifest run scored as `validate score` scores it (or its saved score read)."""
    if run.get("score"):
        p = _path(run["score"], base)
        try:
            r = json.loads(Path(p).read_text())
        except (OSError, ValueError) as e:
            raise ValidationError(f"{p}: cannot read a score ({e})") from None
        if not isinstance(r, dict) or "per_time" not in r:
            raise ValidationError(f"{p}: not the JSON of validate score")
        return r
    path = _path(run["file"], base)
    ref = _path(run.get("reference"), base)
    case = None
    if ref is None and run.get("case"):
        try:   # the case's stored reference, as validate score finds one
            ref = str(references.find({k: v for k, v in _identity(run).items() if v is not None},
                                      None, run_days=[float(run["time_days"])]
                                      if run.get("time_days") is not None else None))
        except ValidationError:
            case = _identity(run)   # none stored: the exact solution at the file's points
    r = score.score(path, ref, run.get("time_days"), None, _var(run.get("var")), case=case,
                    start_date=run.get("start_date"), catalog=catalog)
    return score.jsonable(r)


def _day(x) -> float:
    return round(float(x), DAY_DIGITS)


def model_rows(manifest: dict, base: Path, catalog=None) -> list[dict]:
    """Every model's runs scored: one row per model, case and resolution, its per_time
    at every scored day of its files."""
    rows: dict[tuple, dict] = {}
    for model in manifest["model"]:
        defaults = {k: v for k, v in model.items() if k not in ("name", "run")}
        for entry in model["run"]:
            run = {**defaults, **entry}
            r = score_run(run, base, catalog)
            case = str(run.get("case") or r.get("case") or "").strip()
            if not case:
                raise ValidationError(f"{run.get('file') or run.get('score')}: no case "
                                      f"(give `case` in the manifest)")
            label = str(run.get("resolution") or r.get("resolution") or
                        Path(run.get("file") or run["score"]).stem)
            key = (model["name"], case.upper(), label)
            row = rows.get(key)
            if row is None:
                row = rows[key] = {
                    "model": model["name"], "method": model["name"], "source": "model",
                    "case": case.upper(), "identity": {**_identity(run), "case": case.upper()},
                    "resolution": label, "files": [], "references": [], "per_time": [],
                    "core_seconds": None, "days": None, "grid": r.get("grid"),
                    "grid_points": r.get("grid_points"),
                    "grid_spacing_km": r.get("grid_spacing_km"), "valid": True,
                    "reasons": [], "notes": [], "scores": []}
            row["files"].append(run.get("file") or run.get("score"))
            if r["reference"] not in row["references"]:
                row["references"].append(r["reference"])
            for p in r["per_time"]:
                if _day(p["time_days"]) in {_day(q["time_days"]) for q in row["per_time"]}:
                    raise ValidationError(f"{model['name']} {case} {label}: day "
                                          f"{p['time_days']:g} scored twice")
                row["per_time"].append({**p, "reference": r["reference"],
                                        "reference_evaluation": r.get("reference_evaluation"),
                                        "verdict": r["verdict"]})
            row["valid"] = row["valid"] and r["verdict"] == "PASS"
            row["reasons"] += r.get("reasons") or []
            for n in r.get("notes") or []:   # said once a row, each file by its name
                n = n.replace(str(r["run"]), Path(str(r["run"])).name)
                if n not in row["notes"]:
                    row["notes"].append(n)
            row["scores"].append(r)
            cost = run.get("core_seconds", r.get("core_seconds"))
            if cost is not None:
                days = float(run.get("run_days") or r["time_days"])
                if row["days"] is None or days >= row["days"]:
                    row["core_seconds"], row["days"] = float(cost), days
    out = list(rows.values())
    for row in out:
        row["per_time"].sort(key=lambda p: p["time_days"])
        row["time_days"] = row["per_time"][-1]["time_days"]
    return out


def _matches(c: dict, identity: dict) -> bool:
    """A campaign row of the case and variant a model's run names."""
    if str(c.get("case", "")).upper() != identity["case"]:
        return False
    if identity.get("variant"):
        return c.get("variant") == identity["variant"]
    vp = c.get("variant_parameters") or {}
    return references._same(identity.get("alpha"), vp.get("alpha", 0.0), None, "alpha") and \
        bool(identity.get("perturbed")) == bool(vp.get("perturbed", False))


def _digest(path) -> str | None:
    try:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        return h.hexdigest()
    except OSError:
        return None


def campaign_rows(m: dict, base: Path, models: list[dict]) -> list[dict]:
    """sphsw's and the spectral model's rows of the models' cases and variants."""
    resolved = metrics_paths.resolve(m, base)["runs"]
    out = []
    for r, res in zip(m["runs"], resolved):
        if r.get("method") not in CAMPAIGN_METHODS or not r.get("per_time"):
            continue
        if not any(_matches(r, x["identity"]) for x in models):
            continue
        # a named scheme's SPH runs (tiers.toml `schemes`) are a model of their own:
        # "sphsw (SPH paper)", never in the default's ladder
        model = CAMPAIGN_METHODS[r["method"]]
        if r.get("scheme"):
            model = f"sphsw (SPH {r['scheme']})"
        out.append({**r, "model": model, "source": "campaign",
                    "reference_written": r.get("reference"), "reference": res.get("reference"),
                    "valid": r.get("verdict") == "PASS"})
    return out


def same_reference(a, b) -> bool | None:
    """True when two reference files are the same (or bitwise the same), False when
    they differ, None when one is not found."""
    if not a or not b or not Path(a).is_file() or not Path(b).is_file():
        return None
    if os.path.samefile(a, b):
        return True
    return Path(a).stat().st_size == Path(b).stat().st_size and _digest(a) == _digest(b)


def _floor(p: dict) -> float | None:
    return uncertainty.floor(p, "l2_h")


def case_tables(models: list[dict], campaign: list[dict]) -> list[dict]:
    """Per case: the days the models were scored at and, at each, every row there."""
    out = []
    for case in dict.fromkeys(r["case"] for r in models):
        ms = [r for r in models if r["case"] == case]
        days = sorted({_day(p["time_days"]) for r in ms for p in r["per_time"]})
        cs = [r for r in campaign if str(r["case"]).upper() == case]
        lines, notes = [], []
        for day in days:
            for r in cs + ms:
                p = next((p for p in r["per_time"] if _day(p["time_days"]) == day), None)
                if p is None:
                    continue
                cost = None
                if r.get("core_seconds") is not None and r.get("days"):
                    cost = r["core_seconds"] * day / float(r["days"])
                ref = p.get("reference") or r.get("reference")
                lines.append({"day": day, "model": r["model"], "source": r["source"],
                              "resolution": r["resolution"], "variant": r.get("variant") or "",
                              **{k: p.get(k) for k in MEASURES}, "floor": _floor(p),
                              "at_reference_accuracy": p.get("at_reference_accuracy_h"),
                              "core_seconds": cost, "valid": r["valid"],
                              "reference": Path(ref).name if ref else None,
                              "reference_path": ref})
        model_refs = {x["reference_path"] for x in lines if x["source"] == "model"}
        camp_refs = {x["reference_path"] for x in lines if x["source"] == "campaign"}
        for a in sorted(r for r in model_refs if r):
            for b in sorted(r for r in camp_refs if r):
                same = same_reference(a, b)
                if same is None:
                    notes.append(f"{case}: the campaign's rows were scored against "
                                 f"{Path(b).name} ({b} as the campaign wrote it, not found "
                                 f"here), the models' against {a}: comparable only if that is "
                                 f"the same file")
                elif not same:
                    notes.append(f"{case}: the campaign's rows were scored against {b}, the "
                                 f"models' against {a}, another file: not like with like")
        if not cs:
            notes.append(f"{case}: no sphsw or spectral row of this case and variant in the "
                         f"campaign")
        out.append({"case": case, "days": days, "lines": lines, "notes": notes})
    return out


def model_convergence(models: list[dict]) -> list[dict]:
    """Each model's ladder of a case at the last day its rungs share, in the campaign's
    convergence format (campaign/tables.py), or why there is none."""
    out = []
    groups: dict[tuple, list[dict]] = {}
    for r in models:
        groups.setdefault((r["model"], r["case"]), []).append(r)
    for (model, case), rs in groups.items():
        if len(rs) < 2:
            continue
        common = set.intersection(*[{_day(p["time_days"]) for p in r["per_time"]} for r in rs])
        if not common:
            continue
        day = max(common)
        t = {"case": case, "variant": rs[0].get("variant") or "", "method": model,
             "group": None, "time_days": day, "expected_order": None, "tables": {},
             "pass": True, "reasons": []}
        try:
            for m in MEASURES:
                results = []
                for r in rs:
                    p = next(p for p in r["per_time"] if _day(p["time_days"]) == day)
                    results.append((", ".join(r["files"]), r["resolution"],
                                    {**p, "case": case, "variant": {}, "time_days": day,
                                     "grid": r["grid"], "grid_points": r["grid_points"],
                                     "grid_spacing_km": r["grid_spacing_km"],
                                     "core_seconds": r["core_seconds"],
                                     "verdict": p["verdict"]}))
                if m == "l2_wind" and any(x[2].get(m) is None for x in results):
                    t["tables"][m] = _empty(t["tables"]["l2_h"])
                    continue
                tab = score.jsonable(commands.convergence_table(results, m))
                t["tables"][m] = tab
                if m == "l2_h":
                    t["verdict"], t["pass"], t["reasons"] = tab["verdict"], tab["pass"], tab["reasons"]
                    t["spacing_from"] = tab["spacing_from"]
        except ValidationError as e:
            t = {**t, "error": str(e)}
        out.append(t)
    return out


def _empty(like: dict) -> dict:
    return {**like, "least_squares_order": None,
            "rows": [{**r, "error": None, "order": None, "floor": None,
                      "at_reference_accuracy": False} for r in like["rows"]]}


def name_variants(models: list[dict], campaign: list[dict]) -> None:
    """Each model row's variant by the campaign's name of it (e.g. 'default'), else
    its own `variant`, else ''."""
    for r in models:
        r["variant"] = next((c["variant"] for c in campaign if _matches(c, r["identity"])),
                            r["identity"].get("variant") or "")


def write(out: Path, manifest: dict, base: Path, campaign_path: Path | None,
          manifest_path: Path, catalog=None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    models = model_rows(manifest, base, catalog)
    m = None
    if campaign_path is not None:
        try:
            m = json.loads(Path(campaign_path).read_text())
        except (OSError, ValueError) as e:
            raise ValidationError(f"{campaign_path}: cannot read a metrics.json ({e})") from None
        if not isinstance(m, dict) or "runs" not in m or "campaign" not in m:
            raise ValidationError(f"{campaign_path}: not a campaign's metrics.json")
    camp = campaign_rows(m, Path(campaign_path).resolve().parent, models) if m else []
    name_variants(models, camp)
    cases = case_tables(models, camp)
    conv_models = model_convergence(models)
    conv_campaign = [t for t in (m or {}).get("convergence", [])
                     if any(t["case"] == c["case"] for c in cases)]
    conv = [t for t in conv_campaign] + [t for t in conv_models if "error" not in t]
    speed_fig = figures.speed_figure(figures.speed_points(camp + models), out)
    conv_fig = figures.convergence_figure(conv, out)
    shutil.copy2(manifest_path, out / Path(manifest_path).name)
    title = manifest.get("title") or ("Models beside sphsw: " +
                                      ", ".join(dict.fromkeys(r["model"] for r in models)))
    c = (m or {}).get("campaign") or {}
    ctx = dict(title=title, cases=cases, models=models, conv=conv,
               conv_errors=[t for t in conv_models if "error" in t],
               campaign=c, campaign_path=str(campaign_path) if campaign_path else None,
               manifest=Path(manifest_path).name, figs={"speed": speed_fig, "convergence": conv_fig},
               e=number, conv_text=convergence_text,
               img=lambda name: embedded_png(out, name))
    result = {"title": title, "manifest": Path(manifest_path).name,
              "campaign": {"metrics": ctx["campaign_path"], "id": c.get("id"),
                           "commit": c.get("commit")},
              "cases": cases, "models": models, "convergence": conv_models,
              "campaign_convergence": conv_campaign}
    write_files(out, {"index.md": render("models.md.j2", **ctx),
                      "index.html": render("models.html.j2", **ctx),
                      "scores.json": json.dumps(score.jsonable(result), indent=1,
                                                allow_nan=False) + "\n"})


def main(a) -> int:
    manifest_path = Path(a.models)
    manifest = read_manifest(manifest_path)
    base = manifest_path.resolve().parent
    campaign = _path(a.campaign, Path.cwd()) or _path(manifest.get("campaign"), base)
    out = Path(a.out) if a.out else locations.work_dir() / "reports" / f"models-{manifest_path.stem}"
    folder.write_whole(out, lambda tmp: write(tmp, manifest, base,
                                              Path(campaign) if campaign else None,
                                              manifest_path, commands.catalog_or_none()))
    print(out / "index.html")
    return 0
