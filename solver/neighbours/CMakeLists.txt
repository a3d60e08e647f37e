# The auxiliary spherical cell grid, point search within a radius, pair lists.
sphsw_floor(neighbours SOURCES cell_grid.cpp neighbour_grid.cpp neighbour_list.cpp LINKS sphsw_particles)
