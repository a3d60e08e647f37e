"""Content digests of files, and the digests recorded for them.

A netCDF-4 file carries no checksum of its data (HDF5 checks its metadata
only where a byte flip happens to break its structure), so a file changed
on disk after it was written can read and score as a valid run with other
numbers. Where a digest of the file as written is recorded, it is checked
before the file is read (issue 37, "Nothing silently wrong"):

  - a run file of a campaign: run.json beside it records `run_file_sha256`
    of the run.nc its program wrote (campaign/execute.py);
  - the stored references: SHA256SUMS in their folder (reference/data/),
    lines `<sha256>  <file name>` as sha256sum(1) writes them;
  - an analytic reference a campaign made: reference_<days>d-<digest>.json
    beside it records its `sha256`.

A file whose digest differs is refused (`check` raises ValidationError);
a file with no recorded digest is read as it is.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..errors import ValidationError

SUMS_FILE = "SHA256SUMS"
RUN_RECORD = "run.json"

_program_cache: dict[tuple, str] = {}


def sha256_file(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def program_sha256(path: str | os.PathLike) -> str:
    """sha256 of an executable file's content (cached by path, size, mtime)."""
    st = os.stat(path)
    key = (os.path.realpath(path), st.st_size, st.st_mtime_ns)
    if key not in _program_cache:
        _program_cache[key] = sha256_file(path)
    return _program_cache[key]


def digest_of(obj) -> str:
    """sha256 of a JSON-able object, keys sorted: the same inputs, the same digest."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def read_sums(folder: Path) -> dict[str, str]:
    path = folder / SUMS_FILE
    out: dict[str, str] = {}
    try:
        text = path.read_text()
    except OSError:
        return out
    for line in text.splitlines():
        parts = line.strip().split(None, 1)
        if len(parts) == 2 and len(parts[0]) == 64:
            out[parts[1].lstrip("*").strip()] = parts[0].lower()
    return out


def recorded(path: str | os.PathLike) -> tuple[str, str] | None:
    """(the recorded sha256 of this file, where it is recorded), or None."""
    p = Path(path)
    sums = read_sums(p.parent)
    if p.name in sums:
        return sums[p.name], str(p.parent / SUMS_FILE)
    rec = p.parent / RUN_RECORD
    if p.name == "run.nc" and rec.is_file():
        try:
            sha = json.loads(rec.read_text()).get("run_file_sha256")
        except (OSError, ValueError, AttributeError):
            sha = None
        if isinstance(sha, str) and sha:
            return sha, str(rec)
    side = p.with_suffix(".json")
    if p.name.startswith("reference_") and side.is_file():
        try:
            sha = json.loads(side.read_text()).get("sha256")
        except (OSError, ValueError, AttributeError):
            sha = None
        if isinstance(sha, str) and sha:
            return sha, str(side)
    return None


def check(path: str | os.PathLike) -> str | None:
    """The file's sha256 when a digest is recorded for it (and it matches);
    ValidationError when it differs; None when none is recorded."""
    rec = recorded(path)
    if rec is None:
        return None
    want, where = rec
    try:
        have = sha256_file(path)
    except OSError as e:
        raise ValidationError(f"{path}: cannot be read ({e})") from None
    if have != want:
        raise ValidationError(f"{path} is corrupt or changed since it was written: its sha256 "
                              f"{have[:16]}... differs from the {want[:16]}... recorded in {where}")
    return have
