"""A report folder written whole (issue 13, defect 13).

write_whole(final, fill) lets fill(tmp) write every file of the folder into
a temporary sibling `.<name>.partial.<pid>`, then puts it in place of
`final` in one step (renameat2 RENAME_EXCHANGE where the kernel has it,
else two renames), and deletes the old folder. So a reader sees the old
report or the new one, never a new metrics.json beside an old index.html,
and no figure of an older report stays behind. If fill fails, the old
folder is untouched and the temporary one is removed.
"""

from __future__ import annotations

import ctypes
import os
import re
import shutil
from pathlib import Path

RENAME_EXCHANGE = 2   # linux/fs.h
AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two existing paths atomically; False where the kernel or libc cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    rc = renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE)
    return rc == 0


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale(final: Path) -> None:
    """Temporary folders of this report left by campaigns that were killed."""
    pattern = re.compile(rf"^\.{re.escape(final.name)}\.(partial|old)\.(\d+)$")
    for p in final.parent.glob(f".{final.name}.*"):
        m = pattern.match(p.name)
        if m and not _alive(int(m.group(2))):
            shutil.rmtree(p, ignore_errors=True)


def write_whole(final: Path, fill) -> None:
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(final)
    tmp = final.parent / f".{final.name}.partial.{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        fill(tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if final.is_dir() and _exchange(tmp, final):
        shutil.rmtree(tmp, ignore_errors=True)   # tmp now holds the old report
        return
    old = None
    if final.exists():
        old = final.parent / f".{final.name}.old.{os.getpid()}"
        os.replace(final, old)
    os.replace(tmp, final)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
