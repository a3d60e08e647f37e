# The spectral transform reference model (issue 5).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/spectral/CMakeLists.txt)
  add_subdirectory(spectral)
endif()

# The stored references, for an installed validate (share/sphsw/reference).
include(GNUInstallDirs)
install(DIRECTORY analytic data DESTINATION ${CMAKE_INSTALL_DATADIR}/sphsw/reference
        FILES_MATCHING PATTERN "*.nc" PATTERN "spectral_rerun_*" EXCLUDE) # a test file, no reference
