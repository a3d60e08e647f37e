# The time step of a case's equations, its conservation diagnostics and stability checks.
sphsw_floor(simulation SOURCES simulation.cpp diagnostics.cpp stability_check.cpp LINKS sphsw_remap sphsw_cases)
