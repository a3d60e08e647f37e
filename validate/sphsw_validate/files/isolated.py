"""Reading netCDF files in a child process (issue 37, defect 9).

libhdf5 answers some corrupt files (a flipped byte in a B-tree or an
object header) with abort() or a segmentation fault, which no Python
exception can catch: `validate score` died with SIGABRT and a campaign
that reused such a run left its previous report in place. `call(fn, ...)`
runs fn in a forked child and returns its result (pickled through a
pipe); a ValidationError in the child is raised again here; any other
exception, a signal that ends the child, or no answer within the timeout
becomes a ValidationError "FILE is corrupt or unreadable (...)". Which of
the files it read is to blame is found by `probe`, which opens each one and
reads every variable and attribute in a child of its own.

The cost is one fork of this process per call (measured: docs/user/scoring.md,
"Corrupt files"). $SPHSW_VALIDATE_READ_TIMEOUT (seconds, default 1800)
bounds one call.
"""

from __future__ import annotations

import faulthandler
import os
import pickle
import select
import signal
import time
import traceback

from ..errors import ValidationError

DEFAULT_TIMEOUT = 1800.0


def timeout_seconds() -> float:
    try:
        return float(os.environ.get("SPHSW_VALIDATE_READ_TIMEOUT", DEFAULT_TIMEOUT))
    except ValueError:
        return DEFAULT_TIMEOUT


class ChildDied(Exception):
    def __init__(self, why: str):
        super().__init__(why)
        self.why = why


def _run_child(fn, args, kw) -> tuple[str, object]:
    """(kind, value) of the call, in the child."""
    try:
        return "ok", fn(*args, **kw)
    except ValidationError as e:
        return "validation", str(e)
    except BaseException as e:  # a corrupt file upsets netCDF4 / numpy in many ways
        last = traceback.extract_tb(e.__traceback__)[-1:] if e.__traceback__ else []
        where = f" at {os.path.basename(last[0].filename)}:{last[0].lineno}" if last else ""
        return "error", " ".join(f"{type(e).__name__}: {e}{where}".split())[:400]


def _child(fn, args, kw, timeout: float):
    """(kind, value) from a forked child, or raises ChildDied."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into the caller's code
        code = 0
        try:
            os.close(r)
            # the signal is the answer here: no "Fatal Python error" dump (pytest's faulthandler)
            faulthandler.disable()
            try:
                data = pickle.dumps(_run_child(fn, args, kw))
            except BaseException as e:
                data = pickle.dumps(("error", f"result not picklable: {type(e).__name__}: {e}"))
            view = memoryview(data)
            while view:
                n = os.write(w, view)
                view = view[n:]
            os.close(w)
        except BaseException:
            code = 70
        finally:
            os._exit(code)
    os.close(w)
    chunks, deadline, timed_out = [], time.monotonic() + timeout, False
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                timed_out = True
                break
            ready, _, _ = select.select([r], [], [], min(left, 1.0))
            if ready:
                b = os.read(r, 1 << 20)
                if not b:
                    break
                chunks.append(b)
    finally:
        os.close(r)
        if timed_out:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        _, status = os.waitpid(pid, 0)
    if timed_out:
        raise ChildDied(f"no answer in {timeout:g} s")
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else str(sig)
        raise ChildDied(f"reading it stopped the HDF5 library with {name}")
    if not chunks:
        raise ChildDied(f"the reader exited with status {os.WEXITSTATUS(status)} and no answer")
    try:
        return pickle.loads(b"".join(chunks))
    except Exception as e:
        raise ChildDied(f"the reader's answer is unreadable ({type(e).__name__})") from None


def _read_everything(path: str) -> None:
    import netCDF4
    import numpy as np

    def walk(g):
        for k in g.ncattrs():
            g.getncattr(k)
        for v in g.variables.values():
            for k in v.ncattrs():
                v.getncattr(k)
            np.asarray(v[...])
        for sub in g.groups.values():
            walk(sub)

    with netCDF4.Dataset(path, "r") as ds:
        walk(ds)


def probe(path: str | os.PathLike, timeout: float | None = None) -> str | None:
    """Why the file cannot be read whole (None: it can), in a child."""
    try:
        kind, value = _child(_read_everything, (os.fspath(path),), {},
                             timeout if timeout is not None else timeout_seconds())
    except ChildDied as e:
        return e.why
    return None if kind == "ok" else str(value)


def call(fn, *args, files=(), timeout: float | None = None, **kw):
    """fn(*args, **kw) in a child process; files: the files it reads (named
    in the message when the child dies or fails other than by ValidationError)."""
    timeout = timeout if timeout is not None else timeout_seconds()
    try:
        kind, value = _child(fn, args, kw, timeout)
    except ChildDied as e:
        raise ValidationError(_blame(files, e.why, timeout)) from None
    if kind == "ok":
        return value
    if kind == "validation":
        raise ValidationError(value)
    raise ValidationError(_blame(files, f"reading it failed ({value})", timeout))


def _blame(files, why: str, timeout: float) -> str:
    named = [os.fspath(f) for f in files if f is not None]
    for f in named:
        if not os.path.exists(f):
            continue
        bad = probe(f, timeout)
        if bad is not None:
            return f"{f} is corrupt or unreadable: {bad}"
    if not named:
        return f"an input file is corrupt or unreadable: {why}"
    return (f"reading {' and '.join(named)} failed ({why}), though each reads whole alone: "
            f"a file they name, or the reader, is at fault")
