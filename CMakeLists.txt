cmake_minimum_required(VERSION 3.18)
project(sphdem VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O3 and the host's vector units for the pair loops; no -ffast-math so that the
# non-finite guards and the 1-rank/2-rank comparisons stay meaningful.
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
option(SPHDEM_NATIVE "Compile for the host CPU (-march=native)" ON)

find_package(MPI REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc>=3.18)
pkg_check_modules(HDF5MPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)

file(GLOB SPHDEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
list(REMOVE_ITEM SPHDEM_SOURCES ${CMAKE_SOURCE_DIR}/src/main.c)
add_library(sphdemlib STATIC ${SPHDEM_SOURCES})
target_include_directories(sphdemlib PUBLIC ${CMAKE_SOURCE_DIR}/include ${METIS_INCLUDE_DIR})
target_link_libraries(sphdemlib PUBLIC PkgConfig::PETSC PkgConfig::HDF5MPI MPI::MPI_C ${METIS_LIBRARY} m)
target_compile_options(sphdemlib PUBLIC -Wall -Wextra -Wno-unused-parameter)
if(SPHDEM_NATIVE)
  target_compile_options(sphdemlib PRIVATE -march=native)
endif()

add_executable(sphdem src/main.c)
target_link_libraries(sphdem PRIVATE sphdemlib)

enable_testing()
add_subdirectory(tests)
