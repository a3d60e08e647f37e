# The domain decomposition, particle exchange (ghosts, migration, gathers)
# and sums that give the same bits at any rank count.
sphsw_floor(parallel SOURCES domain_decomposition.cpp particle_exchange.cpp reproducible_sum.cpp
  LINKS sphsw_neighbours MPI::MPI_C)
