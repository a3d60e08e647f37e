# Kernels of the great-arc distance, local polynomial fits, MLS reconstruction.
sphsw_floor(approximation SOURCES kernel.cpp mls_reconstruction.cpp LINKS sphsw_point_sets)
