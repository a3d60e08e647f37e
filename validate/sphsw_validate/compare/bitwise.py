"""Bitwise comparison of two sphsw run files' values.

    sphsw-validate bitwise A.nc B.nc [--skip-variable GROUP/NAME ...]
                                [--times-of-b] [--ignore-attributes]

Every variable of the root group and of every subgroup (recursively:
particles, diagnostics, restart, ...) must exist in both files with the same
dimension names, shape and type, and hold the same bytes: values are read
raw (no masking, scaling or char-to-string conversion) and compared as
bytes, so a NaN equals a NaN of the same bit pattern and -0.0 differs
from 0.0.

--skip-variable GROUP/NAME leaves one variable out (repeatable; a root
variable is NAME or /NAME), e.g. diagnostics/wall_seconds, which is a
timing and not a value (TIMERS: what `validate compare` leaves out).

--times-of-b compares only the time levels of A that are also in B (a
restart test: B covers a later subset of A's times). A variable whose first
dimension is 'time' or 'step' is compared at the common times only, matched
on the variable 'time' along that dimension in the group that defines it
(e.g. particles/time, diagnostics/time along 'step'). A time level of B that
is not in A is a difference.

Attributes (global, group and variable) hold provenance (times, host,
command line) and are not compared; those that differ are printed as
information, unless --ignore-attributes.

Output: one line per variable, "same" or "DIFFERENT (...)", then a summary.
Exit status: 0 every compared variable equal, 1 some differ, 2 bad input
(missing file, not netCDF; one line on stderr).

`compare_files` is the same comparison for callers (validate compare's
class `identical`).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np
import netCDF4

from ..errors import ValidationError

EXIT_SAME, EXIT_DIFFERENT, EXIT_INPUT = 0, 1, 2
TIME_DIMS = ("time", "step")
# Variables that hold timings, not values: the solver's wall-clock column.
TIMERS = ("diagnostics/wall_seconds",)


def open_dataset(path: str) -> netCDF4.Dataset:
    try:
        d = netCDF4.Dataset(path, "r")
    except FileNotFoundError:
        raise ValidationError(f"{path}: no such file")
    except (OSError, RuntimeError, ValueError) as e:
        raise ValidationError(f"{path}: not a readable netCDF file ({e})")
    # Raw values everywhere (these calls recurse into subgroups).
    d.set_auto_maskandscale(False)
    d.set_always_mask(False)
    d.set_auto_chartostring(False)
    return d


def walk(group, prefix: str = "") -> dict[str, netCDF4.Group]:
    """Group path ('' for the root, 'particles', 'a/b') -> group."""
    out = {prefix: group}
    for name, sub in group.groups.items():
        out.update(walk(sub, f"{prefix}/{name}" if prefix else name))
    return out


def var_path(group_path: str, name: str) -> str:
    return f"{group_path}/{name}" if group_path else name


def normalise_skip(s: str) -> str:
    return s.strip("/")


def is_object_type(v) -> bool:
    """Variable-length strings or vlen arrays: numpy object arrays."""
    return v.dtype == str or isinstance(v.datatype, netCDF4.VLType)


def type_name(v) -> str:
    if isinstance(v.datatype, (netCDF4.VLType, netCDF4.CompoundType, netCDF4.EnumType)):
        return f"{type(v.datatype).__name__}({v.datatype.name}, {v.dtype})"
    return "string" if v.dtype == str else str(np.dtype(v.dtype))


def read(v) -> np.ndarray:
    a = v[...]
    return np.ma.getdata(a) if np.ma.isMaskedArray(a) else np.asarray(a)


@dataclass
class TimeAxis:
    """The common time levels of one time dimension of A and B."""
    ia: np.ndarray | None = None        # indices into A
    ib: np.ndarray | None = None        # indices into B, same order
    b_only: int = 0                     # time levels of B not in A
    error: str | None = None

    @property
    def common(self) -> int:
        return 0 if self.ia is None else len(self.ia)


def time_coordinate(v, dim_name: str):
    """The variable 'time' along dimension dim_name in the group defining it."""
    g = v.get_dims()[0].group()
    t = g.variables.get("time")
    return t if t is not None and t.dimensions == (dim_name,) else None


def match_times(ta, tb, where: str) -> TimeAxis:
    a, b = read(ta), read(tb)
    if a.ndim != 1 or b.ndim != 1:
        return TimeAxis(error=f"time coordinate of {where} is not 1-d")
    for name, x in (("A", a), ("B", b)):
        if len(np.unique(x)) != len(x):
            return TimeAxis(error=f"time coordinate of {where} not unique in {name}; "
                                  f"cannot match time levels")
    index = {float(x): i for i, x in enumerate(a)}
    ia, ib = [], []
    for j, x in enumerate(b):
        i = index.get(float(x))
        if i is not None:
            ia.append(i)
            ib.append(j)
    return TimeAxis(np.array(ia, dtype=np.intp), np.array(ib, dtype=np.intp), len(b) - len(ib))


class Comparer:
    def __init__(self, times_of_b: bool):
        self.times_of_b = times_of_b
        self.axes: dict[tuple[str, str], TimeAxis] = {}

    def axis(self, va, vb) -> tuple[TimeAxis | None, str | None]:
        """The time axis to subset va/vb on, (None, None) if none applies."""
        if not self.times_of_b or not va.dimensions or va.dimensions[0] not in TIME_DIMS:
            return None, None
        dim_name = va.dimensions[0]
        ta, tb = time_coordinate(va, dim_name), time_coordinate(vb, dim_name)
        if ta is None or tb is None:
            return None, None          # no coordinate to match on: compare whole
        key = (ta.group().path, dim_name)
        if key not in self.axes:
            where = f"{ta.group().path.rstrip('/') or '/'} ('{dim_name}')"
            self.axes[key] = match_times(ta, tb, where)
        return self.axes[key], dim_name

    def compare(self, va, vb) -> tuple[bool, str]:
        """(equal, description) for two variables of the same path."""
        if va.dimensions != vb.dimensions:
            return False, f"dimensions {va.dimensions} vs {vb.dimensions}"
        if type_name(va) != type_name(vb):
            return False, f"type {type_name(va)} vs {type_name(vb)}"
        axis, dim_name = self.axis(va, vb)
        if axis is not None and axis.error:
            return False, axis.error
        shape_a, shape_b = va.shape, vb.shape
        if axis is not None:
            shape_a, shape_b = shape_a[1:], shape_b[1:]
        if shape_a != shape_b:
            return False, f"shape {va.shape} vs {vb.shape}"
        a, b = read(va), read(vb)
        levels = ""
        if axis is not None:
            for name, x, idx in (("A", a, axis.ia), ("B", b, axis.ib)):
                if idx.size and idx.max() >= x.shape[0]:
                    return False, (f"{x.shape[0]} '{dim_name}' records in {name}, fewer than "
                                   f"its time coordinate")
            a, b = a[axis.ia], b[axis.ib]
            levels = f"{axis.common} common '{dim_name}' levels"
            if axis.b_only:
                return False, (f"{axis.b_only} time levels of B not in A "
                               f"({axis.common} common)")
        if a.shape != b.shape:   # read shapes differ from declared ones: be safe
            return False, f"shape {a.shape} vs {b.shape}"
        n, maxdiff = count_differences(a, b, is_object_type(va))
        if n == 0:
            return True, f"same ({levels})" if levels else "same"
        return False, f"{n} values differ, max abs diff {maxdiff}" + (f"; {levels}" if levels else "")


def count_differences(a: np.ndarray, b: np.ndarray, objects: bool) -> tuple[int, str]:
    if a.size == 0:
        return 0, "0"
    if objects:
        fa, fb = a.reshape(-1), b.reshape(-1)
        differ = np.array([not values_equal(x, y) for x, y in zip(fa, fb)])
        return int(differ.sum()), "n/a"
    item = a.dtype.itemsize
    ba = np.ascontiguousarray(a).reshape(-1).view(np.uint8).reshape(-1, item)
    bb = np.ascontiguousarray(b).reshape(-1).view(np.uint8).reshape(-1, item)
    differ = np.any(ba != bb, axis=1)
    n = int(differ.sum())
    if n == 0:
        return 0, "0"
    fa, fb = a.reshape(-1)[differ], b.reshape(-1)[differ]
    if a.dtype.kind in "iub":
        d = np.abs(fa.astype(object) - fb.astype(object))
        return n, str(max(d))
    if a.dtype.kind in "fc":
        with np.errstate(invalid="ignore", over="ignore"):
            d = np.abs(fa.astype(np.complex128 if a.dtype.kind == "c" else np.float64)
                       - fb.astype(np.complex128 if a.dtype.kind == "c" else np.float64))
        finite = d[np.isfinite(d)]
        if finite.size == 0:
            return n, "nan" if np.isnan(d).any() else "inf"
        extra = " (and NaN/Inf differences)" if finite.size < d.size else ""
        return n, f"{finite.max():.6g}{extra}"
    return n, "n/a"


def values_equal(x, y) -> bool:
    if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
        x, y = np.asarray(x), np.asarray(y)
        return x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()
    return type(x) is type(y) and x == y


def attrs_equal(x, y) -> bool:
    if isinstance(x, str) or isinstance(y, str):
        return type(x) is type(y) and x == y
    x, y = np.asarray(x), np.asarray(y)
    return x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()


def short(v, n: int = 60) -> str:
    s = repr(v.tolist() if isinstance(v, np.ndarray) else v)
    return s if len(s) <= n else s[: n - 3] + "..."


def attribute_differences(where: str, oa, ob) -> list[str]:
    out = []
    na, nb = set(oa.ncattrs()), set(ob.ncattrs())
    for k in sorted(na | nb):
        if k not in nb:
            out.append(f"info: attribute {where}:{k} only in A ({short(oa.getncattr(k))})")
        elif k not in na:
            out.append(f"info: attribute {where}:{k} only in B ({short(ob.getncattr(k))})")
        else:
            x, y = oa.getncattr(k), ob.getncattr(k)
            if not attrs_equal(x, y):
                out.append(f"info: attribute {where}:{k} differs: {short(x)} vs {short(y)}")
    return out


@dataclass
class Comparison:
    """Per variable (path, "same ..." or "DIFFERENT (...)"), in file order."""
    lines: list[tuple[str, str]] = field(default_factory=list)
    info: list[str] = field(default_factory=list)       # attributes that differ
    unmatched_skips: list[str] = field(default_factory=list)
    same: int = 0
    different: int = 0
    skipped: int = 0

    @property
    def equal(self) -> bool:
        return self.different == 0

    def differences(self) -> list[str]:
        return [f"{p}: {what}" for p, what in self.lines if what.startswith("DIFFERENT")]

    def print(self, out=sys.stdout) -> None:
        width = max((len(p) for p, _ in self.lines), default=0)
        for p, what in self.lines:
            print(f"{p:<{width}}  {what}", file=out)
        for s in self.unmatched_skips:
            print(f"note: --skip-variable {s} matches no variable", file=out)
        if self.info:
            print("attributes (not compared):", file=out)
            for line in self.info:
                print(f"  {line}", file=out)
        verdict = "all equal" if self.equal else "DIFFERENT"
        print(f"summary: {self.same + self.different} variables compared, {self.same} same, "
              f"{self.different} different, {self.skipped} skipped: {verdict}", file=out)


def compare_files(path_a, path_b, skip=TIMERS, times_of_b: bool = False,
                  attributes: bool = True) -> Comparison:
    """Compare two run files' values; a ValidationError if either cannot be read."""
    da = open_dataset(str(path_a))
    try:
        db = open_dataset(str(path_b))
    except ValidationError:
        da.close()
        raise
    try:
        return compare_datasets(da, db, {normalise_skip(s) for s in skip}, times_of_b, attributes)
    finally:
        da.close()
        db.close()


def compare_datasets(da, db, skip: set[str], times_of_b: bool, attributes: bool) -> Comparison:
    ga, gb = walk(da), walk(db)
    comparer = Comparer(times_of_b)
    c = Comparison()
    known = {var_path(p, n) for gs in (ga, gb) for p, g in gs.items() for n in g.variables}
    group_paths = list(ga) + [p for p in gb if p not in ga]
    for gpath in group_paths:
        label = gpath or "/"
        if gpath not in gb or gpath not in ga:
            side = "A" if gpath in ga else "B"
            g = ga.get(gpath) or gb.get(gpath)
            c.lines.append((f"group {label}", f"DIFFERENT (group only in {side}, "
                                              f"{len(g.variables)} variables)"))
            c.different += 1
            continue
        a, b = ga[gpath], gb[gpath]
        if attributes:
            c.info += attribute_differences(label, a, b)
        names = list(a.variables) + [k for k in b.variables if k not in a.variables]
        for name in names:
            path = var_path(gpath, name)
            if path in skip:
                c.lines.append((path, "skipped"))
                c.skipped += 1
                continue
            if name not in b.variables or name not in a.variables:
                side = "A" if name in a.variables else "B"
                c.lines.append((path, f"DIFFERENT (only in {side})"))
                c.different += 1
                continue
            va, vb = a.variables[name], b.variables[name]
            equal, what = comparer.compare(va, vb)
            if equal:
                c.lines.append((path, what))
                c.same += 1
            else:
                c.lines.append((path, f"DIFFERENT ({what})"))
                c.different += 1
            if attributes:
                c.info += attribute_differences(path, va, vb)
    c.unmatched_skips = sorted(skip - known)
    return c


def add_parser(sub) -> None:
    p = sub.add_parser(
        "bitwise", help="compare two run files bitwise in their values",
        description="Compare two netCDF-4 run files bitwise in their values (every variable "
                    "of every group); attributes are not compared.",
        epilog="Exit status: 0 all equal, 1 some variable differs, 2 bad input.")
    p.add_argument("a", metavar="A.nc")
    p.add_argument("b", metavar="B.nc")
    p.add_argument("--skip-variable", metavar="GROUP/NAME", action="append", default=[],
                   help="leave a variable out (repeatable), e.g. diagnostics/wall_seconds")
    p.add_argument("--times-of-b", action="store_true",
                   help="compare variables along 'time' (or diagnostics 'step') only at the "
                        "time levels of B, which must all be in A")
    p.add_argument("--ignore-attributes", action="store_true",
                   help="do not print the attributes that differ")


def main(a) -> int:
    c = compare_files(a.a, a.b, a.skip_variable, a.times_of_b, not a.ignore_attributes)
    c.print()
    return EXIT_SAME if c.equal else EXIT_DIFFERENT
