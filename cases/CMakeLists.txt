# One file per case, each registering itself at static initialisation.
# sphsw_cases links the case library whole-archive (WHOLE_ARCHIVE) into every
# consumer, so no registrar is dropped by the linker; link sphsw_cases.
# The declarative catalog (*.toml, read by catalog.cpp with toml++) is found
# in the source tree, or installed under share/sphsw/cases.
find_package(tomlplusplus REQUIRED)
file(GLOB case_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB case_catalog CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.toml)
add_library(sphsw_case_files STATIC ${case_sources})
# Headers are included with their folder from the project root ("cases/case.hpp").
target_include_directories(sphsw_case_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sphsw_case_files PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus)
include(GNUInstallDirs)
target_compile_definitions(sphsw_case_files PRIVATE
  SPHSW_SOURCE_CATALOG_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SPHSW_INSTALLED_CATALOG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/sphsw/cases"
  SPHSW_INSTALLED_CATALOG_RELATIVE="${CMAKE_INSTALL_DATADIR}/sphsw/cases")
install(FILES ${case_catalog} DESTINATION ${CMAKE_INSTALL_DATADIR}/sphsw/cases)
add_library(sphsw_cases INTERFACE)
target_link_libraries(sphsw_cases INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,sphsw_case_files>")
