"""`validate history --plot FILE.png`: each chosen figure against commit, one
panel a figure, on one commit axis (the commits of every chosen point, in
order), a line per tier. PNG, matplotlib's Agg backend.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..errors import ValidationError  # noqa: E402
from .output import day  # noqa: E402
from .points import Point  # noqa: E402

# More panels than this are unreadable: choose with --figure.
MAX_FIGURES = 16
COLUMNS = 2
DPI = 90
FONT = 8


def log_scale(values: list[float]) -> bool:
    """A logarithmic axis for values over more than two decades (errors, drifts)."""
    positive = [v for v in values if v > 0]
    return len(positive) == len(values) and max(positive) / min(positive) > 100


def commit_axis(figures: dict[str, list[Point]]) -> dict[str, int]:
    """Commit key -> its place on the x axis, in the points' order."""
    keys: dict[str, int] = {}
    for p in sorted((p for ps in figures.values() for p in ps), key=lambda p: p.order):
        keys.setdefault(p.key, len(keys))
    return keys


def plot(figures: dict[str, list[Point]], path: Path) -> None:
    if len(figures) > MAX_FIGURES:
        raise ValidationError(f"--plot draws at most {MAX_FIGURES} figures, {len(figures)} are "
                              f"chosen: choose with --figure")
    x = commit_axis(figures)
    labels = [""] * len(x)
    for ps in figures.values():
        for p in ps:
            labels[x[p.key]] = f"{p.key[:7]}\n{day(p.committed)[:10]}"
    rows = math.ceil(len(figures) / COLUMNS)
    cols = min(COLUMNS, len(figures))
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols, 3.0 * rows), squeeze=False,
                             constrained_layout=True)
    for ax, (name, ps) in zip(axes.flat, figures.items()):
        for k, tier in enumerate(dict.fromkeys(p.tier for p in ps)):
            mine = [p for p in ps if p.tier == tier]
            ax.plot([x[p.key] for p in mine], [p.value for p in mine], "o-", ms=4, lw=1,
                    color=f"C{k % 10}", label=tier)
        if log_scale([p.value for p in ps]):
            ax.set_yscale("log")
        ax.set_title(name, fontsize=FONT + 1)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, fontsize=FONT - 1, rotation=90)
        ax.set_xlim(-0.5, len(labels) - 0.5)
        ax.tick_params(axis="y", labelsize=FONT)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=FONT - 1)
    for ax in list(axes.flat)[len(figures):]:
        ax.set_visible(False)
    try:
        fig.savefig(path, dpi=DPI)
    except OSError as e:
        raise ValidationError(f"--plot {path}: cannot write it ({e.strerror or e})") from None
    finally:
        plt.close(fig)
