#!/usr/bin/python3
"""One run's per-rank table for rank_traffic.sh: Open MPI's monitoring files
(PREFIX.<rank>.prof, pml_monitoring_enable_output 3) and the run file's
rank_* attributes.

    rank_traffic_table.py RUN.nc PREFIX RANKS

A .prof file lists, per peer, "E <from> <to> <bytes> bytes <n> msgs sent"
(the solver's point-to-point messages) and "C <from> <to> <bytes> bytes ..."
(what its collectives sent, as the monitoring component sees them); "I"
lines are the library's own point-to-point under the collectives, already
in C. Sent is the rank's lines, received the other ranks' lines to it."""
import re
import sys
from collections import defaultdict

import netCDF4
import numpy as np

LINE = re.compile(r"^([EC])\s+(\d+)\s+(\d+)\s+(\d+) bytes\s+(\d+) msgs sent")


def main(run: str, prefix: str, ranks: int) -> None:
    sent = defaultdict(lambda: [0, 0, 0, 0])      # rank -> p2p bytes, p2p msgs, coll bytes, coll msgs
    received = defaultdict(lambda: [0, 0])        # rank -> p2p bytes, coll bytes
    for r in range(ranks):
        try:
            text = open(f"{prefix}.{r}.prof").read()
        except OSError:
            if ranks == 1:
                break    # one rank sends nothing: Open MPI writes no file
            raise
        for line in text.splitlines():
            m = LINE.match(line)
            if not m:
                continue
            kind, src, dst, nbytes, msgs = m.group(1), int(m.group(2)), int(m.group(3)), int(m.group(4)), int(m.group(5))
            k = 0 if kind == "E" else 2
            sent[src][k] += nbytes
            sent[src][k + 1] += msgs
            received[dst][k // 2] += nbytes
    f = netCDF4.Dataset(run)
    steps = max(1, int(f.getncattr("steps")))
    wall = float(f.getncattr("wall_seconds"))
    # one value per rank (netCDF4 reads a one-value attribute as a scalar)
    rss = np.atleast_1d(f.getncattr("rank_peak_resident_bytes") if "rank_peak_resident_bytes" in f.ncattrs()
                        else [float("nan")] * ranks)
    exch = np.atleast_1d(f.getncattr("rank_exchange_seconds") if "rank_exchange_seconds" in f.ncattrs()
                         else [0.0] * ranks)
    n = int(f.getncattr("particles"))
    print(f"N = {n}, {ranks} ranks, {steps} steps, loop {wall:.1f} s")
    print(f"  {'rank':>4} {'p2p sent/step':>14} {'msgs/step':>9} {'coll sent/step':>14} {'p2p recv/step':>14} "
          f"{'coll recv/step':>14} {'peak RSS':>9} {'exchanges':>9}")
    for r in range(ranks):
        s, v = sent[r], received[r]
        print(f"  {r:4d} {s[0] / steps:12.3g} B {s[1] / steps:9.1f} {s[2] / steps:12.3g} B {v[0] / steps:12.3g} B "
              f"{v[1] / steps:12.3g} B {rss[r] / 2**20:6.0f} MB {100 * exch[r] / max(wall, 1e-9):8.1f}%")
    most = max((sent[r][0] + sent[r][2]) / steps for r in range(ranks))
    print(f"  most bytes sent by one rank per step: {most:.3g}; largest peak RSS: {max(rss) / 2**20:.0f} MB")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
