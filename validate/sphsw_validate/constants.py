"""Physical constants of the case catalog (docs/user/cases.md, "Constants and
coordinates"; Williamson et al. 1992, table 1), and the tolerance on the
output times of files."""

RADIUS = 6.37122e6        # a [m]
ROTATION_RATE = 7.292e-5  # Omega [1/s]
GRAVITY = 9.80616         # g [m/s^2]
DAY = 86400.0             # [s]

# Output times of two files (a run and its reference, a run and its
# requested end) are the same days written by two programs: a run's are
# accumulated time steps, ~1e-10 s off. 1e-6 days (0.09 s) is far above
# that and far below any time step.
TIME_TOL_DAYS = 1e-6
