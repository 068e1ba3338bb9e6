# Tests: C unit tests linked against the library, and scene runs checked by Python (h5py) readers.
# Every module adds its tests in its own tests/<name>.cmake, included here.
find_program(SPHDEM_PYTHON NAMES python3 REQUIRED)
set(SPHDEM_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe)
set(SPHDEM_TEST_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1")

add_library(sphdemtestutil STATIC testutil.c)
target_link_libraries(sphdemtestutil PUBLIC sphdemlib)

# sphdem_c_test(NAME src.c NP [ARGS ...]) builds tests/src.c once and runs it on NP ranks.
function(sphdem_c_test name src np)
  get_filename_component(exe ${src} NAME_WE)
  if(NOT TARGET ${exe})
    add_executable(${exe} ${src})
    target_link_libraries(${exe} PRIVATE sphdemtestutil sphdemlib)
  endif()
  add_test(NAME ${name} COMMAND ${SPHDEM_MPIEXEC} -n ${np} $<TARGET_FILE:${exe}> ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" TIMEOUT 300 PROCESSORS ${np})
endfunction()

file(GLOB SPHDEM_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${SPHDEM_TEST_CMAKE})
  include(${f})
endforeach()
