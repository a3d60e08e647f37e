"""The two sides of `validate compare`: what BASE and HEAD name (a git
revision, a working tree, a stored metrics.json) and, as the comparison
goes, what was built and run for each.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from .. import git
from ..errors import ValidationError
from ..files import metrics_paths
from ..locations import ROOT
from . import revisions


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
    # its paths are relative to its folder; a baseline kept apart finds its runs in
    # runs/ or in the comparison cache
    search = [ROOT / "runs", revisions.cache_root(ROOT) / "runs"]
    return metrics_paths.resolve(m, path.parent, search)


def explicit_path(spec: str) -> bool:
    """A spec written as a path: '.', '..', './docs', '../x', '/abs', '~/x', 'docs/'."""
    return spec in (".", "..") or spec.startswith(("./", "../", "/", "~")) or spec.endswith("/")


def parse_side(spec: str, role: str, repo: Path | None, cache: Path) -> Side:
    """A git revision first (issue 37, defect 8): a name that is both a revision
    and a file or folder (a branch `docs` beside the folder docs/) is refused,
    asking for `./docs` (the path) or `refs/heads/docs` (the branch); a spec
    written as a path (explicit_path) is a path."""
    p = Path(spec).expanduser()
    if repo is not None and not explicit_path(spec) and (p.is_file() or p.is_dir()):
        commit = git.resolve(repo, spec)
        if commit is not None:
            kind = "folder" if p.is_dir() else "file"
            raise ValidationError(
                f"{spec!r} is both a git revision ({commit[:12]}) and a {kind} here: give "
                f"./{spec} for the {kind} or refs/heads/{spec} (or its sha) for the revision")
    if p.is_file():
        s = Side(role, spec, "baseline", metrics_path=p.resolve())
        s.metrics = load_metrics(p)
        c = s.metrics["campaign"]
        s.commit, s.state = c.get("commit"), c.get("commit_key")
        return s
    if p.is_dir():
        top = git.toplevel(p)
        if top is None:
            raise ValidationError(f"{spec}: a directory but not a git working tree")
        state, dirty = revisions.tree_state(top)
        commit = git.head_commit(top)
        if not dirty:     # a clean tree is its commit
            return Side(role, spec, "revision", commit, commit[:12], folder=cache / commit[:12])
        return Side(role, spec, "tree", commit, state, top, revisions.tree_folder(cache, top))
    if repo is None:
        raise ValidationError(f"{spec}: no such file or directory (and {ROOT} is not in a git "
                              f"repository, so revisions cannot be compared)")
    commit = git.resolve(repo, spec)
    if commit is None:
        raise ValidationError(f"unknown revision {spec!r}: not a commit of {repo}, nor a "
                              f"metrics.json or a working tree")
    if commit == git.head_commit(repo):
        changed = revisions.relevant_changes(repo)
        if changed:
            more = f" and {len(changed) - 3} more" if len(changed) > 3 else ""
            raise ValidationError(
                f"{spec} is the commit checked out in {repo}, whose working tree has "
                f"uncommitted changes ({', '.join(changed[:3])}{more}) that {spec} does not "
                f"include: commit or stash them, or compare the working tree as it is with '.'")
    return Side(role, spec, "revision", commit, commit[:12], folder=cache / commit[:12])
