# Hard cases stay numerically stable (issue 4), small versions, label "stability". Included after
# scene.cmake (its helpers). The full versions are run by job scripts, not by ctest.
#   stability_guard       a runaway (here: density outside a tight band) stops every rank with the
#                         particle, the reason, the step and the time, writes the failed state, exit != 0
#   stability_dt_refused  a fixed step above the stability limit is refused before it blows up
set(tiny -options_file ${SPHDEM_SCENES}/tiny_tank.opts)
add_test(NAME stability_guard COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py
         "--expect=failed the guard at step 1, t = 0.00025 s; first: particle [0-9]+, density .* outside rho0" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${tiny} -ts_guard_density 0.0005 -out_dir ${SPHDEM_SCENE_OUT}/stability_guard)
add_test(NAME stability_dt_refused COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py
         "--expect=-ts_dt 0.5 s is above the stability limit" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${tiny} -out_none -ts_dt 0.5)
set_tests_properties(stability_guard stability_dt_refused PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60 LABELS stability)
