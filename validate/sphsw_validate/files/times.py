"""Time of a field file, in seconds since the case's start.

A CF time is `<unit> since <date>` in a calendar (CF `calendar`, default
standard). It is decoded with cftime as xarray decodes it: each value is
the instant date + value x unit, an absolute date in that calendar. The
test cases have no date of their own; the file contract puts the case's
t = 0 at the nominal date 2000-01-01 00:00:00 (docs/user/file_contract.md,
"Time"), so by default a model's day is measured from that date:

    seconds since start = value x unit + (date - start)    [calendar's days]

and `--start-date DATE` names another start (a model that started its run
on its own date). So a file written by xarray with its default encoding
('days since 2000-01-02', the first time as the unit's date) reads at the
right days, not one day early. Units without a date (`seconds`, `hours`)
are time since the start. Files written before the contract's date
(`seconds since 0000-01-01 00:00:00`, calendar `none`: year 0 is no date
of the standard calendar) are time since the start, as they always were.
A time before the start is bad input (it says to give --start-date).

Units: seconds, minutes, hours or days (a day is 86400 s in every CF
calendar); months and years are not fixed lengths and are refused.
"""

from __future__ import annotations

import re

import numpy as np

from ..constants import DAY, TIME_TOL_DAYS
from ..errors import ValidationError

try:
    import cftime
except ImportError as e:  # pragma: no cover - Debian's python3-cftime (python3-netcdf4 needs it)
    raise SystemExit(f"validate: needs python3-cftime ({e})")

DEFAULT_START = "2000-01-01 00:00:00"
UNIT_SECONDS = {"second": 1.0, "sec": 1.0, "s": 1.0, "minute": 60.0, "min": 60.0,
                "hour": 3600.0, "hr": 3600.0, "h": 3600.0, "day": DAY, "d": DAY}
LEGACY_CALENDARS = {"none", ""}


def seconds_per_unit(units: str, path: str) -> float:
    word = units.strip().lower().split(" since ")[0].strip()
    for w in (word, word[:-1] if word.endswith("s") else word):
        if w in UNIT_SECONDS:
            return UNIT_SECONDS[w]
    raise ValidationError(f"{path}: time units are {units!r}; expected seconds, minutes, hours "
                          f"or days (since a date, or since the start)")


def _legacy(date: str, calendar: str) -> bool:
    return calendar in LEGACY_CALENDARS or re.match(r"^\s*[-+]?0+-", date) is not None


def seconds_since_start(values: np.ndarray, units: str, calendar: str | None, path: str,
                        start_date: str | None = None) -> tuple[np.ndarray, str | None]:
    """(seconds since the case's start, a note when the start is not the unit's date)."""
    per = seconds_per_unit(units, path)
    seconds = np.asarray(values, dtype=float) * per
    word, sep, date = units.partition(" since ")
    calendar = (calendar or "standard").strip().lower()
    if not sep or _legacy(date, calendar):
        return seconds, None
    start = start_date or DEFAULT_START
    try:
        ref = cftime.num2date(0.0, f"seconds since {date.strip()}", calendar)
    except (ValueError, TypeError) as e:
        raise ValidationError(f"{path}: time units {units!r} in calendar {calendar!r} cannot be "
                              f"decoded ({e})") from None
    try:
        offset = float(cftime.date2num(ref, f"seconds since {start}", calendar))
    except (ValueError, TypeError) as e:
        raise ValidationError(f"--start-date {start!r}: not a date of calendar {calendar!r} ({e})") \
            from None
    seconds = seconds + offset
    if seconds.size and seconds.min() < -TIME_TOL_DAYS * DAY:
        raise ValidationError(
            f"{path}: its first time, {ref} + {values[0]:g} {word.strip()}, is "
            f"{-seconds.min() / DAY:g} days before the case's start {start} ("
            f"{'--start-date' if start_date else 'the file contract nominal date; give --start-date DATE, the date of the case t = 0'})")
    note = None
    if offset != 0.0:
        note = (f"{path}: time decoded as dates ({units!r}, calendar {calendar}); days counted "
                f"from the case's start {start}{'' if start_date else ' (the contract nominal date; --start-date changes it)'}")
    return seconds, note
