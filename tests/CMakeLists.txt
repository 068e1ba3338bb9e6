# Tests: C unit tests linked against the library, and scene runs checked by Python (h5py) readers.
# Every module adds its tests in its own tests/<name>.cmake, listed and included below.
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

# Checks of a run's output and exit status. PASS_REGULAR_EXPRESSION alone ignores the exit status,
# so a run whose output must match goes through run_expect.py (exit 0 and every pattern) and a run
# that must fail through check_fails.py (non-zero exit within its timeout and the message).
set(SPHDEM_RUN_EXPECT ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.py)
set(SPHDEM_CHECK_FAILS ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py)

# sphdem_c_test_fails(NAME src.c NP REGEX [ARGS ...]) runs tests/src.c on NP ranks, which must exit
# non-zero with a line matching REGEX (check_fails.py); the executable is built once.
function(sphdem_c_test_fails name src np regex)
  get_filename_component(exe ${src} NAME_WE)
  if(NOT TARGET ${exe})
    add_executable(${exe} ${src})
    target_link_libraries(${exe} PRIVATE sphdemtestutil sphdemlib)
  endif()
  add_test(NAME ${name} COMMAND ${SPHDEM_CHECK_FAILS} "--expect=${regex}" -- ${SPHDEM_MPIEXEC} -n ${np} $<TARGET_FILE:${exe}> ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" TIMEOUT 60 PROCESSORS ${np})
endfunction()

# The per-module test files, in this order (scene.cmake defines the scene helpers the files after
# it use). Listed by hand on purpose: a new tests/<name>.cmake runs only once it is added here.
set(SPHDEM_TEST_CMAKE
  body.cmake
  bodysurface.cmake
  contact.cmake
  io.cmake
  job_scripts.cmake
  partition.cmake
  scene.cmake
  scene_bodies.cmake
  scene_probes.cmake
  scene_restart.cmake
  badinput.cmake
  scene_signal.cmake
  stability.cmake
  unit.cmake
)
foreach(f ${SPHDEM_TEST_CMAKE})
  include(${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
