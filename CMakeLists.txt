cmake_minimum_required(VERSION 3.18)
project(sphdem VERSION 0.1.0 DESCRIPTION "3D SPH-DEM solver for rigid solids in free-surface water" LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# No -ffast-math: the non-finite guards and the rank-agreement comparisons need IEEE arithmetic.
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
option(SPHDEM_NATIVE "Compile for the host CPU (-march=native); the binary then runs only on such CPUs" OFF)
option(SPHDEM_TESTS "Build the tests" ON)

include(GNUInstallDirs)
find_package(MPI REQUIRED COMPONENTS C)

# PETSc: through its pkg-config file, from PETSC_DIR/PETSC_ARCH when given (a PETSc built by hand,
# Spack or a module), else from the system (Debian's petsc-dev).
find_package(PkgConfig REQUIRED)
foreach(var PETSC_DIR PETSC_ARCH)
  if(NOT ${var} AND DEFINED ENV{${var}})
    set(${var} $ENV{${var}})
  endif()
endforeach()
if(PETSC_DIR)
  set(ENV{PKG_CONFIG_PATH} "${PETSC_DIR}/${PETSC_ARCH}/lib/pkgconfig:${PETSC_DIR}/lib/pkgconfig:$ENV{PKG_CONFIG_PATH}")
endif()
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc>=3.18)

# Parallel HDF5 through CMake's FindHDF5 (compiler wrapper h5pcc or HDF5_ROOT); PETSc's pkg-config
# file does not carry HDF5's include path.
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "sphdem needs a parallel (MPI) HDF5; found a serial one at ${HDF5_INCLUDE_DIRS}. "
                      "Point HDF5_ROOT (or the h5pcc on PATH) to an MPI build of HDF5.")
endif()

find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)

configure_file(${PROJECT_SOURCE_DIR}/include/sphdem/version.h.in ${PROJECT_BINARY_DIR}/include/sphdem/version.h @ONLY)

# The library, a folder per layer (doc/architecture.md): every .c file below src/ but the driver's
# main. A variant (boundary rule, body shape, output field) is one file there plus one line in its
# registry, so the list is globbed.
file(GLOB_RECURSE SPHDEM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.c)
list(REMOVE_ITEM SPHDEM_SOURCES ${PROJECT_SOURCE_DIR}/src/driver/main.c)
list(FILTER SPHDEM_SOURCES EXCLUDE REGEX "/src/tools/")
add_library(sphdemlib STATIC ${SPHDEM_SOURCES})
set_target_properties(sphdemlib PROPERTIES OUTPUT_NAME sphdem)
target_include_directories(sphdemlib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(sphdemlib PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(sphdemlib SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS} ${METIS_INCLUDE_DIR})
target_compile_definitions(sphdemlib PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(sphdemlib PUBLIC PkgConfig::PETSC ${HDF5_C_LIBRARIES} MPI::MPI_C ${METIS_LIBRARY} m)
target_compile_options(sphdemlib PRIVATE -Wall -Wextra -Wno-unused-parameter)
# OpenMP's simd reductions (no threads, no runtime): the loops that sum over a particle's neighbours
# vectorise without -ffast-math, in an order fixed by the neighbour list.
include(CheckCCompilerFlag)
check_c_compiler_flag(-fopenmp-simd SPHDEM_HAVE_OPENMP_SIMD)
if(SPHDEM_HAVE_OPENMP_SIMD)
  target_compile_options(sphdemlib PUBLIC -fopenmp-simd)
endif()
if(SPHDEM_NATIVE)
  target_compile_options(sphdemlib PRIVATE -march=native)
endif()

add_executable(sphdem src/driver/main.c)
target_link_libraries(sphdem PRIVATE sphdemlib)

# The pair terms' arithmetic ceiling on one core (job_scripts/bench_pairs.sh), built with the
# library's flags so that it measures what this build of the sweep could reach.
add_executable(sphdem_pair_ceiling src/tools/pair_ceiling.c)
target_link_libraries(sphdem_pair_ceiling PRIVATE PkgConfig::PETSC MPI::MPI_C m)
target_compile_options(sphdem_pair_ceiling PRIVATE -Wall -Wextra -Wno-unused-parameter)
if(SPHDEM_NATIVE)
  target_compile_options(sphdem_pair_ceiling PRIVATE -march=native)
endif()

# Install: the binary, the library and its headers, the examples, and a CMake package
# (find_package(sphdem) gives sphdem::sphdemlib).
install(TARGETS sphdem sphdemlib EXPORT sphdemTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/sphdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/sphdem/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sphdem)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sphdem/examples)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sphdem/data OPTIONAL)
install(EXPORT sphdemTargets NAMESPACE sphdem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphdem)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sphdemConfig.cmake.in
  ${PROJECT_BINARY_DIR}/sphdemConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphdem)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sphdemConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sphdemConfig.cmake ${PROJECT_BINARY_DIR}/sphdemConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sphdem)

if(SPHDEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
