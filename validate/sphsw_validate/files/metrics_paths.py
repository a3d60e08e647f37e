"""Paths in a metrics.json are relative to the folder that holds it.

A report folder is moved, published or attached to a pull request; the
metrics.json in it must not name the machine's folders (issue 14). So the
run, log and reference files of each row and the campaign's runs folder
are written relative to the report folder (`../../runs/<key>/W2/...` for a
campaign of the repository), and the repository's own absolute path is cut
from the programs' paths, the command lines and the reasons (they read as
run from the repository root).
`resolve` turns them back into paths against the folder the metrics.json
is read from; a path that was written absolute (an older metrics.json) is
kept as it is.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..locations import ROOT

ROW_PATHS = ("run_folder", "run_file", "run_log", "reference")
CAMPAIGN_PATHS = ("runs_dir",)
PROGRAM_PATHS = ("solver", "spectral")   # written relative to the repository when in it


def _rel(value, folder: Path):
    if not value:
        return value
    p = Path(value)
    if not p.is_absolute():
        return value
    return os.path.relpath(p, folder)


def _cut_root(text):
    if not isinstance(text, str):
        return text
    return text.replace(str(ROOT) + os.sep, "")


def relative(m: dict, folder: Path) -> dict:
    """A copy of the metrics with the paths relative to `folder` (the report's)."""
    folder = Path(folder).resolve()
    out = dict(m)
    c = dict(m["campaign"])
    for k in CAMPAIGN_PATHS:
        c[k] = _rel(c.get(k), folder)
    for k in PROGRAM_PATHS + ("command_line",):
        c[k] = _cut_root(c.get(k))
    out["campaign"] = c
    rows = []
    for r in m["runs"]:
        r = dict(r)
        for k in ROW_PATHS:
            if k in r:
                r[k] = _rel(r[k], folder)
        r["command"] = _cut_root(r.get("command"))
        for k in ("reasons", "notes"):
            if isinstance(r.get(k), list):
                r[k] = [_cut_root(x) for x in r[k]]
        if isinstance(r.get("provenance"), dict):
            p = dict(r["provenance"])
            p["command_line"] = _cut_root(p.get("command_line"))
            r["provenance"] = p
        rows.append(r)
    out["runs"] = rows
    out["cases"] = [{**s, "reasons": [_cut_root(x) for x in s.get("reasons", [])]}
                    for s in m.get("cases", [])]
    return out


def resolve_path(value, folder: Path) -> Path | None:
    if not value:
        return None
    p = Path(value)
    return p if p.is_absolute() else Path(os.path.normpath(Path(folder) / p))


def resolve(m: dict, folder: Path, search=()) -> dict:
    """The metrics with every path of `relative` made absolute against `folder`.

    A metrics.json copied away from its runs (a baseline kept apart) finds them
    again when its runs folder `<key>` is in one of the `search` folders (e.g.
    runs/ of the repository, validate compare's cache): the paths inside the
    runs folder are then taken from there."""
    folder = Path(folder).resolve()
    out = dict(m)
    c = dict(m["campaign"])
    runs_dir = resolve_path(c.get("runs_dir"), folder)
    moved = None
    if runs_dir is not None and not runs_dir.exists():
        for root in search:
            if (Path(root) / runs_dir.name).is_dir():
                moved = Path(root) / runs_dir.name
                break
    for k in CAMPAIGN_PATHS:
        if c.get(k):
            c[k] = str(moved or resolve_path(c[k], folder))
    out["campaign"] = c
    rows = []
    for r in m["runs"]:
        r = dict(r)
        for k in ROW_PATHS:
            if r.get(k):
                p = resolve_path(r[k], folder)
                if moved is not None and not p.exists():
                    inside = os.path.relpath(p, runs_dir)
                    if not inside.startswith(".."):
                        p = moved / inside
                r[k] = str(p)
        rows.append(r)
    out["runs"] = rows
    return out
