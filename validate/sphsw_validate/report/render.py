"""The one template engine of the reports: Jinja2 over the files in
report/templates/ (the campaign's and validate compare's index.md and
index.html), and what every template writes numbers and figures with.

HTML templates (*.html.j2) are autoescaped; Markdown and the stylesheets
they include are not. A name a template uses and the caller did not give is
an error (StrictUndefined), not an empty cell.
"""

from __future__ import annotations

import base64
import math
import os
from pathlib import Path

import jinja2

TEMPLATES = Path(__file__).resolve().parent / "templates"

ENVIRONMENT = jinja2.Environment(
    loader=jinja2.FileSystemLoader(TEMPLATES),
    autoescape=jinja2.select_autoescape(enabled_extensions=("html.j2",), disabled_extensions=(),
                                        default_for_string=False, default=False),
    undefined=jinja2.StrictUndefined)


def render(name: str, **context) -> str:
    return ENVIRONMENT.get_template(name).render(**context)


def number(x, fmt: str = "{:.3e}") -> str:
    """A number for a table cell: '–' for a missing or non-finite one."""
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fmt.format(x)


def embedded_png(folder: Path, name: str) -> str:
    """A PNG of the folder as a data: URL, so that index.html is the report whole."""
    data = (Path(folder) / name).read_bytes()
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def write_files(folder: Path, texts: dict[str, str]) -> None:
    """Each file written under a temporary name first, then renamed into place."""
    for name, text in texts.items():
        tmp = Path(folder) / (name + ".partial")
        tmp.write_text(text)
        os.replace(tmp, Path(folder) / name)
