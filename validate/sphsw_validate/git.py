"""git, run on a working tree: the one place the validation layer calls it.

Two ways to ask, for two kinds of caller:
  - run(): validate compare, which needs git to answer (an unknown
    revision, a failed worktree) and says why in one line when it does not;
  - quiet(): provenance (the commit a campaign ran, a commit's date for
    validate history), where an installed copy without git or a commit git
    does not know is an answer too: "".
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from .errors import ValidationError

# A commit named by its hash (full or abbreviated): never read as an option.
COMMIT_HASH = re.compile(r"[0-9a-f]{4,40}")


def _completed(repo: Path, args, text: bool) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=text)
    except OSError as e:
        raise ValidationError(f"git not found ({e})") from None


def run(repo: Path, *args, check: bool = True) -> str:
    """git's stdout, stripped; with check, a non-zero exit is a ValidationError
    (else "")."""
    p = _completed(repo, args, text=True)
    if check and p.returncode != 0:
        raise ValidationError(f"git {' '.join(args)}: {p.stderr.strip() or p.returncode}")
    return p.stdout.strip() if p.returncode == 0 else ""


def run_bytes(repo: Path, *args) -> bytes:
    """git's stdout as bytes, whatever the exit status (diffs of binary files)."""
    return _completed(repo, args, text=False).stdout


def quiet(repo: Path, *args) -> str:
    """git's stdout, stripped; "" when git is missing or fails."""
    try:
        return run(repo, *args, check=False)
    except ValidationError:
        return ""


def toplevel(path: Path) -> Path | None:
    """The root of the working tree holding path; None outside one."""
    out = run(path, "rev-parse", "--show-toplevel", check=False)
    return Path(out) if out else None


def head_commit(tree: Path) -> str:
    return run(tree, "rev-parse", "HEAD")


def resolve(repo: Path, spec: str) -> str | None:
    """The full sha of a revision, None if it names no commit."""
    if spec.startswith("-"):
        return None
    return run(repo, "rev-parse", "--verify", "--quiet", f"{spec}^{{commit}}", check=False) or None


def subject(repo: Path | None, commit: str | None) -> str:
    """A commit's subject line (at most 100 characters); "" when unknown."""
    if repo is None or not commit:
        return ""
    return run(repo, "log", "-1", "--format=%s", commit, check=False)[:100]


def commit_date(repo: Path, commit: str) -> str | None:
    """The commit's committer date (ISO 8601, UTC offset as recorded); None
    when git does not know the commit (or is not there)."""
    if not COMMIT_HASH.fullmatch(commit or ""):
        return None
    return quiet(repo, "show", "-s", "--format=%cI", f"{commit}^{{commit}}") or None
