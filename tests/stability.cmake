# Hard cases stay numerically stable (issue 4), small versions, label "stability". Included after
# scene.cmake (its helpers). The full versions are run by job scripts, not by ctest.
#   stability_guard       a runaway (here: density outside a tight band) stops every rank with the
#                         particle, the reason, the step and the time, writes the failed state, exit != 0
#   stability_dt_refused  a fixed step above the stability limit is refused before it blows up
#   scene_stability_many  twenty spheres colliding in a box on 2 ranks: finite, inside, apart
set(tiny -options_file ${SPHDEM_SCENES}/tiny_tank.opts)
add_test(NAME stability_guard COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py
         "--expect=failed the guard at step 1, t = 0.00025 s; first: particle [0-9]+, density .* outside rho0" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${tiny} -ts_guard_density 0.0005 -out_dir ${SPHDEM_SCENE_OUT}/stability_guard)
add_test(NAME stability_dt_refused COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py
         "--expect=-ts_dt 0.5 s is above the stability limit" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${tiny} -out_none -ts_dt 0.5)
set_tests_properties(stability_guard stability_dt_refused PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60 LABELS stability)

# Twenty spheres thrown together into a box on 2 ranks (no water, 0.6 s): every state finite, none
# into a wall by more than R/2 or into another (centres at least 1.5 R apart), no energy created.
# It caught the contact reduction being split by MPI's segmented allreduce (coupling.c).
sphdem_scene_clean(stability_many)
sphdem_scene_run(stability_many np2 2 300 -options_file ${SPHDEM_SCENES}/bodies_many.opts)
add_test(NAME scene_stability_many_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_bodies.py many ${SPHDEM_SCENE_OUT}/scene_stability_many/np2)
set_tests_properties(scene_stability_many_check PROPERTIES FIXTURES_REQUIRED scene_stability_many TIMEOUT 60 LABELS stability)
set_tests_properties(scene_stability_many_np2 PROPERTIES LABELS stability)
