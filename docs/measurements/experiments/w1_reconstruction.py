#!/usr/bin/env python3
"""Experiment (issue 3): how much of W1's error is the output reconstruction?

Reconstructs the tracer of an advection-only run file (last output time,
from its `particles` group) on the 1-degree grid two ways, with the run's
Wendland C2 weights and support 2H:
  shepard        sum_j w_j h_j / sum_j w_j  (what the solver wrote when
                 this experiment was made, and writes with
                 --output-reconstruction shepard: on such a file it
                 reproduces the file's h to round-off, which checks the
                 script; the default output is now twicing of quadratic MLS)
  quadratic MLS  weighted least-squares fit of 1, s, t, s^2, st, t^2 in the
                 tangent plane of each grid point (second-order consistent,
                 so no O(H^2) curvature bias)
and prints the normalised l1, l2, linf against the reference file.

    python3 docs/measurements/experiments/w1_reconstruction.py RUN.nc REFERENCE.nc

Measured (issue 3, W1 alpha = pi/2, N = 10242, eta 1.5, then the default;
W1's catalog now sets eta 1.0; day 12):
  shepard l2 = 3.365e-2, quadratic MLS l2 = 2.236e-3.
"""
import sys, numpy as np, netCDF4
from scipy.spatial import cKDTree
run, ref = sys.argv[1], sys.argv[2]
a = 6.37122e6
with netCDF4.Dataset(run) as ds:
    H = float(ds.getncattr("smoothing_length"))
    g = ds.groups["particles"]
    X = np.stack([np.asarray(g.variables[c][-1, :]) for c in "xyz"], 1) / a
    hp = np.asarray(g.variables["h"][-1, :])
    hgrid_run = np.asarray(ds.variables["h"][-1])
with netCDF4.Dataset(ref) as ds:
    hT = np.asarray(ds.variables["h"][-1]); area = np.asarray(ds.variables["cell_area"][:])
    lat = np.radians(np.asarray(ds.variables["lat"][:])); lon = np.radians(np.asarray(ds.variables["lon"][:]))
LA, LO = np.meshgrid(lat, lon, indexing="ij")
Q = np.stack([np.cos(LA) * np.cos(LO), np.cos(LA) * np.sin(LO), np.sin(LA)], -1).reshape(-1, 3)
rho = 2 * H / a
tree = cKDTree(X)
lists = tree.query_ball_point(Q, 2 * np.sin(rho / 2))
def wend(q):  # Wendland C2 on q = r / support, unnormalised
    return np.where(q < 1, (1 - q) ** 4 * (1 + 4 * q), 0.0)
shep = np.empty(len(Q)); mls = np.empty(len(Q))
for k, (q, nb) in enumerate(zip(Q, lists)):
    nb = np.asarray(nb); P = X[nb]
    r = np.arctan2(np.linalg.norm(np.cross(q, P), axis=1), P @ q)
    w = wend(r / rho)
    shep[k] = w @ hp[nb] / w.sum()
    e1 = np.cross([0, 0, 1.0] if abs(q[2]) < 0.9 else [1.0, 0, 0], q); e1 /= np.linalg.norm(e1); e2 = np.cross(q, e1)
    d = P - q; s, t = d @ e1 / rho, d @ e2 / rho
    B = np.stack([np.ones_like(s), s, t, s * s, s * t, t * t], 1)
    A = B.T @ (w[:, None] * B)
    try:
        mls[k] = np.linalg.solve(A, B.T @ (w * hp[nb]))[0]
    except np.linalg.LinAlgError:
        mls[k] = shep[k]
def norms(h):
    e = h - hT.ravel(); A = area.ravel()
    return (A @ abs(e)) / (A @ abs(hT.ravel())), np.sqrt(A @ e**2 / (A @ hT.ravel()**2)), abs(e).max() / abs(hT).max()
print("solver file  l1 %.3e l2 %.3e linf %.3e" % norms(hgrid_run.ravel()))
print("shepard      l1 %.3e l2 %.3e linf %.3e" % norms(shep))
print("quadratic MLS l1 %.3e l2 %.3e linf %.3e" % norms(mls))
