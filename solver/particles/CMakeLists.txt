# The particle arrays, their snapshots, and the kick and the drift on them.
sphsw_floor(particles SOURCES particle_arrays.cpp particle_motion.cpp LINKS sphsw_base)
