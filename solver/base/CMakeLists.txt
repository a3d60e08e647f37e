# Geometry on the sphere, SIMD lanes and the run-time instruction set, names of options.
sphsw_floor(base SOURCES instruction_set.cpp LINKS Eigen3::Eigen)
