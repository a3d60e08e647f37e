# The scheme's options and its pair passes, one file per term: the pair
# geometry (the depth pass), the least-squares gradient weights, the
# divergence, the forces, the twicing the remap reads, the disorder measures,
# the diffusion.
sphsw_floor(sph
  SOURCES pair_geometry.cpp gradient_weights.cpp divergence.cpp pair_forces.cpp twicing.cpp disorder.cpp
          signal_speed.cpp diffusion.cpp
  LINKS sphsw_approximation)
