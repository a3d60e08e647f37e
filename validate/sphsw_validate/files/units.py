"""CF units of another model's variables, read with a units library (pint,
Debian's python3-pint), and converted to the contract's: m for depths,
surfaces and topography, m s-1 for winds, s-1 for vorticity.

CF writes units in UDUNITS syntax ("m s-1", "km", "m2 s-2", "1.e-3 m"),
which pint does not parse as it is: a product is a space or a dot, a power
an integer after the symbol. `_to_pint` rewrites that syntax into pint's
("m * s**-1"); pint's own spellings ("m/s", "meter", "knot") read too. A
variable without units is taken in the contract's units (the contract's own
files always carry them). Units that cannot be read, or that are not a
length (a speed, a rate) where one is needed, are bad input: one line, exit
2. A geopotential (m2 s-2) is not converted: dividing by g is the user's
choice of g, so it is refused with that said.
"""

from __future__ import annotations

import re
import warnings

import numpy as np

from ..errors import ValidationError

try:
    import pint
except ImportError as e:  # pragma: no cover - Debian's python3-pint
    raise SystemExit(f"validate: needs python3-pint ({e})")

_REGISTRY = None

# Units of the contract, in pint's spelling, by the quantity they measure.
TARGET = {"length": "m", "speed": "m / s", "rate": "1 / s"}
DIMENSIONALITY = {"length": "[length]", "speed": "[length] / [time]", "rate": "1 / [time]"}
# CF spellings pint does not know.
ALIASES = {"meters": "m", "metres": "m", "meter": "m", "metre": "m", "gpm": "m",
           "sec": "s", "secs": "s"}

_TOKEN = re.compile(r"^([A-Za-z_]+)(\^|\*\*)?([-+]?\d+)$")


def registry():
    global _REGISTRY
    if _REGISTRY is None:
        with warnings.catch_warnings():   # pint 0.19 reads its definitions by a deprecated call
            warnings.simplefilter("ignore", DeprecationWarning)
            _REGISTRY = pint.UnitRegistry()
    return _REGISTRY


def _to_pint(text: str) -> str:
    """UDUNITS product syntax -> pint's: 'm s-1' -> 'm * s**-1', 'm2' -> 'm**2',
    'm.s-1' -> 'm * s**-1'; a leading number is a factor ('1.e-3 m')."""
    out = []
    for tok in text.replace("·", " ").split():
        parts = [tok] if re.fullmatch(r"[-+]?\d*\.?\d+(?:[eE][-+]?\d+)?|[-+]?\d+\.(?:[eE][-+]?\d+)?", tok) \
            else [p for p in re.split(r"(?<=[A-Za-z0-9])\.(?=[A-Za-z])", tok) if p]
        for p in parts:
            m = _TOKEN.match(p)
            if m:
                p = f"{ALIASES.get(m.group(1), m.group(1))}**{m.group(3)}"
            else:
                p = ALIASES.get(p, p)
            out.append(p)
    return " * ".join(out) if out else "1"


def factor(units: str, kind: str, where: str) -> float:
    """The factor taking values in 'units' to the contract's unit of 'kind'
    (length, speed, rate); ValidationError naming 'where' when it cannot."""
    text = str(units).strip()
    if not text:
        return 1.0
    reg = registry()
    try:
        if re.match(r"^[-+\d.]", text):   # a factor first: '1.e-3 m'
            q = reg.Quantity(1.0) * reg.parse_expression(_to_pint(text))
        else:
            q = reg.Quantity(1.0, reg.parse_units(_to_pint(text)))
    except Exception:  # pint raises several types for bad syntax
        raise ValidationError(f"{where}: units {text!r} are not units the units library (pint) "
                              f"can read") from None
    if not q.check(DIMENSIONALITY[kind]):
        extra = (" (a geopotential: divide by g and write m)"
                 if kind == "length" and q.check("[length] ** 2 / [time] ** 2") else "")
        raise ValidationError(f"{where}: units {text!r} cannot be converted to "
                              f"{TARGET[kind].replace(' ', '')}: not a {kind}{extra}")
    return float(q.to(TARGET[kind]).magnitude)


def convert(values: np.ndarray, units: str | None, kind: str, where: str) -> tuple[np.ndarray, str | None]:
    """(values in the contract's unit, a note when they were converted)."""
    if units is None:
        return values, None
    f = factor(units, kind, where)
    if f == 1.0:
        return values, None
    return values * f, f"{where}: units {str(units).strip()!r} converted to " \
                       f"{TARGET[kind].replace(' ', '')} (x {f:g})"
