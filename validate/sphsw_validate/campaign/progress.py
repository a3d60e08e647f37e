"""A campaign's progress line: `[k/n] ... ETA 3m20s` as each run finishes.

The overall ETA scales the wall time so far by the estimated cost of the
runs still to do over that of the runs done (plan.Run.cost_estimate: N^1.5 x
days for SPH, particles times steps as the step shrinks with the spacing;
T^3 x days for the spectral model). Runs go in parallel, but at a steady
number at a time, so the ratio holds. Reused runs
cost no time and are left out of both sums, so a resumed campaign does not
promise the impossible; until a run has been computed the ETA is unknown.
"""

from __future__ import annotations

import time


def duration(seconds: float | None) -> str:
    """'45s', '3m20s', '2h05m'; '?' when unknown."""
    if seconds is None or seconds != seconds or seconds < 0:
        return "?"
    s = int(round(seconds))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{(s % 3600) // 60:02d}m"


class Progress:
    def __init__(self, costs: list[float], clock=time.monotonic):
        self.total = len(costs)
        self.remaining_cost = float(sum(costs))
        self.done_cost = 0.0
        self.done = 0
        self.clock = clock
        self.start = clock()
        self.computed_seconds = 0.0

    def finished(self, cost: float, reused: bool) -> str:
        """Count a finished run; the `[k/n]` prefix of its line."""
        self.done += 1
        self.remaining_cost -= cost
        if not reused:
            self.done_cost += cost
        return f"[{self.done}/{self.total}]"

    def eta_seconds(self) -> float | None:
        if self.done >= self.total:
            return 0.0
        if self.done_cost <= 0:
            return None
        elapsed = self.clock() - self.start
        return elapsed * max(self.remaining_cost, 0.0) / self.done_cost

    def eta(self) -> str:
        return f"ETA {duration(self.eta_seconds())}"
