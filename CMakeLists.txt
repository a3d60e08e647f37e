cmake_minimum_required(VERSION 3.25)
project(sphsw VERSION 0.1 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# -march is left to the user (SPHSW_NATIVE) so binaries and results do not
# silently depend on the build machine; bitwise reproducibility across
# machines needs the same instruction set.
option(SPHSW_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
# GCC notes that passing 64-byte-aligned vectors (simd_lanes.hpp's Lanes) by
# value changed ABI in GCC 4.6. Every such function is inline in one binary
# built by one compiler, so no call crosses that ABI: the note is silenced.
add_compile_options(-Wno-psabi)
# No errno from the math library: nothing reads it, and a sqrt that may set
# it is a call the compiler cannot vectorise (the pair loops,
# docs/measurements/performance.md). Results are unchanged: IEEE sqrt is exact either way.
add_compile_options(-fno-math-errno)
# No fused multiply-adds: the pair passes are compiled for several
# instruction sets and chosen at run time (solver/base/instruction_set.hpp), and
# give the same results on each only if no set contracts a * b + c into one
# rounding. The baseline (SSE2) has no FMA, so its results are unchanged.
add_compile_options(-ffp-contract=off)
if(SPHSW_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(MPI REQUIRED COMPONENTS C)
# The C API only: the deprecated MPI C++ bindings would otherwise be pulled in.
add_compile_definitions(OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)

# Provenance header, regenerated at every build.
set(SPHSW_GENERATED ${CMAKE_BINARY_DIR}/generated)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
add_custom_target(build_info ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${SPHSW_GENERATED}/build_info.hpp
          -DOUTPUT_PY=${SPHSW_GENERATED}/validate_build_info.py
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -DVERSION=${PROJECT_VERSION}
          "-DFLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}"
          -P ${CMAKE_SOURCE_DIR}/solver/file_contract/build_info.cmake
  BYPRODUCTS ${SPHSW_GENERATED}/build_info.hpp ${SPHSW_GENERATED}/validate_build_info.py
  COMMENT "Recording git commit for provenance")

enable_testing()
add_subdirectory(reference)
add_subdirectory(cases)
add_subdirectory(solver)
add_subdirectory(tests)
add_subdirectory(validate)
