"""Finding the stored reference for a run (when --reference is not given).

find(run_attrs) looks under the reference directory (default: ./reference
when run from the project root, else the project root next to this
package) for field files *.nc, at any depth (reference/data/ is where they
are expected), whose name starts with the case id, e.g.

    reference/data/W2_alpha0.05.nc   reference/data/W2.nc   reference/data/W5_T213.nc

The file name only preselects; the match is made on the global attributes
of each candidate (headers only are read):
  - `case` equal to the run's (case-insensitive);
  - the variant parameters `alpha` and `perturbed` equal to the run's, an
    absent attribute counting as 0 (cases without alpha are alpha = 0);
    if a candidate lacks the attribute but its name carries it
    (`_alpha<value>`, `_perturbed<0|1>`), the name is used, to the
    precision it is printed with;
  - the variant's name, `variant` (written only for a variant of other
    case parameters, such as W2's "u0 doubled"), equal to the run's: the
    default variant (no `variant`) never matches a named variant's file;
  - every case parameter both files record (`parameters` of the run, or the
    catalog names the caller gives, e.g. u0, gh0) equal, to 1e-12 relative;
  - `method` not 'sph' (a solver run is not a reference);
  - if several remain, those whose output times cover the run's (times
    decoded with their units and date, files/times.py).
Exactly one must remain; none or several is a ValidationError naming what
was searched and what each candidate is, and the user passes --reference.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..locations import reference_dir
from . import times

try:
    import netCDF4
except ImportError as e:  # pragma: no cover
    raise SystemExit(f"validate: needs python3-netcdf4 ({e})")

VARIANT_PARAMETERS = ("alpha", "perturbed")

# Both files write alpha as a double from the same expression; they agree
# to ~1e-16. 1e-9 rad tolerates a text round trip at 10 digits and is far
# below the catalog's smallest difference between variants (0.05 rad).
ALPHA_TOL = 1e-9


def default_root() -> Path:
    here = Path.cwd() / "reference"
    if here.is_dir():
        return here
    return reference_dir()


def _number(value) -> float | None:
    if value is None:
        return None
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def _from_name(stem: str, key: str) -> tuple[float, float] | None:
    """(value, tolerance) of `_<key><value>` in a file name, tolerance from its printed digits."""
    m = re.search(rf"(?:^|[_\-.]){key}=?([-+]?\d+(?:\.(\d*))?(?:[eE][-+]?\d+)?)", stem, re.I)
    if not m:
        return None
    text = m.group(1)
    decimals = len(m.group(2) or "") if "e" not in text.lower() else 15
    return float(text), max(0.5 * 10.0 ** (-decimals), ALPHA_TOL)


def _same(run_value, ref_value, name_value, key: str) -> bool:
    want = _number(run_value)
    want = 0.0 if want is None else want
    have = _number(ref_value)
    if have is not None:
        tol = ALPHA_TOL if key == "alpha" else 0.0
        return abs(have - want) <= tol
    if name_value is not None:
        value, tol = name_value
        return abs(value - want) <= (tol if key == "alpha" else 0.0)
    return want == 0.0


# A case parameter recorded by both files agrees to rounding (both are the
# catalog's double, or its text round trip); variants differ by O(1).
PARAMETER_RTOL = 1e-12


def _header(path: Path) -> tuple[dict, list[float]] | None:
    """(global attributes, output days since the case's start) of a field file;
    the days decoded from the time's units and date as fields.read does
    (times.py: 'seconds since 2000-01-04' is three days after the start)."""
    try:
        with netCDF4.Dataset(path, "r") as ds:
            attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
            days = []
            if "time" in ds.variables:
                tv = ds["time"]
                seconds, _ = times.seconds_since_start(
                    [float(t) for t in tv[:]], str(getattr(tv, "units", "seconds")),
                    getattr(tv, "calendar", None), str(path))
                days = [float(t) / 86400.0 for t in seconds]
            return attrs, days
    except (OSError, RuntimeError, ValueError, TypeError, KeyError, IndexError,
            UnicodeDecodeError, ValidationError):
        return None


def _variant_name(attrs: dict) -> str:
    return str(attrs.get("variant", "") or "").strip()


def _parameters_agree(run_attrs: dict, attrs: dict, names) -> str | None:
    """The first case parameter (of names) the two files record differently."""
    for k in names:
        if k in VARIANT_PARAMETERS or k not in run_attrs or k not in attrs:
            continue
        a, b = _number(run_attrs[k]), _number(attrs[k])
        if a is None or b is None:
            continue
        if abs(a - b) > PARAMETER_RTOL * max(abs(a), abs(b)):
            return f"{k}={b:g}"
    return None


def describe(run_attrs: dict) -> str:
    parts = [str(run_attrs.get("case", "?"))]
    for key in VARIANT_PARAMETERS:
        if key in run_attrs:
            parts.append(f"{key}={run_attrs[key]}")
    parts.append(f"variant {_variant_name(run_attrs)!r}" if _variant_name(run_attrs)
                 else "(default variant)")
    return " ".join(parts)


def _parameter_names(run_attrs: dict, parameters) -> list[str]:
    if parameters is not None:
        return [str(p) for p in parameters]
    text = run_attrs.get("parameters")
    if isinstance(text, str):
        return [w.strip() for w in text.replace(",", " ").split() if w.strip()]
    return []


def _what(attrs: dict) -> str:
    parts = [f"{k}={attrs[k]}" for k in VARIANT_PARAMETERS if k in attrs]
    parts.append(f"variant {_variant_name(attrs)!r}" if _variant_name(attrs) else "the default variant")
    return " ".join(parts)


def find(run_attrs: dict, root: str | os.PathLike | None = None,
         run_days=None, exclude: str | os.PathLike | None = None, parameters=None) -> Path:
    """Path of the one stored reference for a run with these global attributes
    (parameters: the case's parameter names to compare, default the run's
    `parameters` attribute when it has one)."""
    case = str(run_attrs.get("case", "")).strip()
    if not case:
        raise ValidationError("run has no 'case' attribute, so its reference cannot be found; "
                              "give --reference")
    root = Path(root) if root is not None else default_root()
    if not root.is_dir():
        raise ValidationError(f"no reference directory {root}; give --reference")
    excluded = Path(exclude).resolve() if exclude is not None else None
    name = re.compile(rf"^{re.escape(case)}(?:$|[_\-.])", re.IGNORECASE)
    candidates = sorted(p for p in root.rglob("*.nc")
                        if name.match(p.stem) and ".partial." not in p.name
                        and (excluded is None or p.resolve() != excluded))
    matches, unreadable = [], []
    for path in candidates:
        header = _header(path)
        if header is None:
            unreadable.append(str(path))
            continue
        attrs, days = header
        if str(attrs.get("case", "")).strip().upper() != case.upper():
            continue
        if str(attrs.get("method", "")).strip().lower() == "sph":
            continue
        if _variant_name(attrs) != _variant_name(run_attrs):
            continue
        if _parameters_agree(run_attrs, attrs, _parameter_names(run_attrs, parameters)):
            continue
        if all(_same(run_attrs.get(k), attrs.get(k), _from_name(path.stem, k), k)
               for k in VARIANT_PARAMETERS):
            matches.append((path, days, attrs))
    if len(matches) > 1 and run_days is not None:
        covering = [(p, d, a) for p, d, a in matches
                    if all(any(abs(t - r) <= TIME_TOL_DAYS for r in d) for t in run_days)]
        if covering:
            matches = covering
    if not matches:
        looked = f"{len(candidates)} file(s) named {case}*.nc" if candidates else f"no {case}*.nc"
        bad = (f"; {', '.join(unreadable)} {'is' if len(unreadable) == 1 else 'are'} corrupt "
               f"or unreadable" if unreadable else "")
        raise ValidationError(f"no reference for {describe(run_attrs)} under {root} ({looked}"
                              f"{bad}); give --reference")
    if len(matches) > 1:
        raise ValidationError(f"several references for {describe(run_attrs)} under {root}, "
                              f"each of the same case, variant and parameters, so none is "
                              f"chosen: {', '.join(f'{p} ({_what(a)})' for p, _, a in matches)}; "
                              f"give --reference")
    return matches[0][0]


__all__ = ["find", "default_root", "describe"]
