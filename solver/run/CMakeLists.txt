# A run: its settings (the option table), the driver, the memory estimate, checkpoints.
sphsw_floor(run SOURCES run_settings.cpp scheme_presets.cpp run_request.cpp run_driver.cpp memory_estimate.cpp LINKS sphsw_output)
