# The remap of the flow onto the reference set and the fit of its masses.
sphsw_floor(remap SOURCES remapping.cpp mass_fit.cpp LINKS sphsw_sph)
