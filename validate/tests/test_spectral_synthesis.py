"""The numpy synthesis of validate/sphsw_validate/files/spectral.py at high degree: the
recurrences stay stable to T400 (the brief: T341 and more). The functions
it synthesises are orthonormal, so the Gauss quadrature (exact for these
degrees) of a single harmonic's square is its norm: 1 for m = 0, 2 for
m > 0 (the real field 2 Re Y_lm). An unstable recurrence (the
unnormalised one, or one that underflows cos(lat)^m near the poles) misses
this by orders of magnitude at degree 400; round-off over 400 steps of the
recurrence and 322k points of the sum is ~1e-13, so 1e-11 is the bound."""

import numpy as np
import pytest

from sphsw_validate.files import spectral

T = 400


@pytest.mark.parametrize("l, m", [(400, 0), (400, 400), (400, 200), (350, 11), (1, 1)])
def test_harmonics_are_orthonormal_at_degree_400(l, m):
    nlat, nlon = T + 2, 2 * m + 2   # Gauss in latitude; nlon > 2m points integrate cos^2(m lon)
    x, w = np.polynomial.legendre.leggauss(nlat)
    lat = np.degrees(np.arcsin(x))
    lon = 360.0 / nlon * np.arange(nlon)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    degree = np.array([l, T])      # a second, zero coefficient sets the truncation to T
    order = np.array([m, 1 if (l, m) != (T, 1) else 2])
    f = spectral.synthesise(np.array([[1.0, 0.0]]), degree, order, la.ravel(), lo.ravel())[0]
    weights = np.broadcast_to(w[:, None] * 2 * np.pi / nlon, la.shape).ravel()
    norm = float(np.sum(weights * f * f))
    assert abs(norm - (1.0 if m == 0 else 2.0)) <= 1e-11, norm
