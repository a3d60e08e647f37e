# Quasi-uniform (icosahedral, Fibonacci) and jittered point sets on the sphere.
sphsw_floor(point_sets SOURCES quasi_uniform_points.cpp LINKS sphsw_parallel)
