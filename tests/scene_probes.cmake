# Probes (probes.h, doc/usage.md "Probes"): gauges, pressure and velocity probes, wall probes and
# wall forces of water at rest (tests/scenes/probe_tank.opts), sampled every step on 1, 2 and 3
# ranks; check_probes.py compares the first with rho0 g (H - z), the depth and the weight, and the
# three with one another (to 1e-9), and each CSV with its table in probes.h5. Bad probe options fail naming the option; the SphProbes event
# runs only where a probe is asked for. A unit test checks the sums against brute force.
set(probe_dir ${SPHDEM_SCENE_OUT}/scene_probes)
sphdem_scene_clean(probes)
foreach(np 1 2 3)
  sphdem_scene_run(probes np${np} ${np} 120 -options_file ${SPHDEM_SCENES}/probe_tank.opts)
endforeach()
add_test(NAME scene_probes_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_probes.py
         ${probe_dir}/np1 ${probe_dir}/np2 ${probe_dir}/np3)
set_tests_properties(scene_probes_check PROPERTIES FIXTURES_REQUIRED scene_probes TIMEOUT 60)

# A 20 mm cube on the floor at the tank's centre, moments about its centre (2 ranks, 40 steps): the
# cube's force is the water's pressure on its top face, the walls and the cube carry the weight.
sphdem_scene_clean(probes_obstacle)
sphdem_scene_run(probes_obstacle np2 2 120 -options_file ${SPHDEM_SCENES}/probe_tank.opts -obstacle_boxes 0.02,0.02,0,0.04,0.04,0.02
                 -wall_forces_point 0.03,0.03,0.01 -ts_max_steps 40)
add_test(NAME scene_probes_obstacle_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_probes.py --obstacle
         ${SPHDEM_SCENE_OUT}/scene_probes_obstacle/np2)
set_tests_properties(scene_probes_obstacle_check PROPERTIES FIXTURES_REQUIRED scene_probes_obstacle TIMEOUT 60)

# Water in motion: the first 60 steps of the rank-agreement dam break (tests/scene.cmake) with every
# probe kind on 1, 2 and 3 ranks (a repartition and a migration on the way); the tables agree to 1e-9.
set(pdam ${SPHDEM_SCENE_OUT}/scene_probes_dam)
sphdem_scene_clean(probes_dam)
foreach(np 1 2 3)
  sphdem_scene_run(probes_dam np${np} ${np} 120 -options_file ${SPHDEM_SCENES}/dam_break_obstacle.opts -gauges 0.05,0.05,0.25,0.05
                   -probes 0.09,0.05,0.02,0.05,0.05,0.06 -wall_probes 0,0.05,0.05,0.18,0.05,0.03 -wall_forces)
endforeach()
add_test(NAME scene_probes_dam_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_probes.py --dam ${pdam}/np1 ${pdam}/np2 ${pdam}/np3)
set_tests_properties(scene_probes_dam_check PROPERTIES FIXTURES_REQUIRED scene_probes_dam TIMEOUT 60)

# Restart: the 2-rank run stopped after 74 of its 148 steps with a checkpoint and continued into the
# same -out_dir keeps the rows up to the restart and gives the uninterrupted run's tables (CSV and
# probes.h5) to 1e-9.
set(prs ${SPHDEM_SCENE_OUT}/scene_probes_restart)
sphdem_scene_clean(probes_restart)
set(prs_cmd ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/probe_tank.opts -out_dir ${prs})
add_test(NAME scene_probes_restart_first COMMAND ${prs_cmd} -ts_max_steps 74 -ts_checkpoint_interval 1)
add_test(NAME scene_probes_restart_second COMMAND ${SPHDEM_RUN_EXPECT} "--expect=Restart: .* step 74" -- ${prs_cmd} -ts_restart ${prs}/checkpoint.h5)
set_tests_properties(scene_probes_restart_first PROPERTIES FIXTURES_REQUIRED scene_probes_restart_clean FIXTURES_SETUP scene_probes_restart1)
set_tests_properties(scene_probes_restart_second PROPERTIES FIXTURES_REQUIRED "scene_probes_restart_clean;scene_probes_restart1" FIXTURES_SETUP scene_probes_restart)
set_tests_properties(scene_probes_restart_first scene_probes_restart_second PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 120)
add_test(NAME scene_probes_restart_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_probes.py ${probe_dir}/np2 ${prs})
set_tests_properties(scene_probes_restart_check PROPERTIES FIXTURES_REQUIRED "scene_probes;scene_probes_restart" TIMEOUT 60)

# The sums themselves (tests/test_probes.c): random particles, every probe kind, against brute force
# on 1, 2 and 3 ranks.
foreach(np 1 2 3)
  sphdem_c_test(probes_sums_np${np} test_probes.c ${np})
endforeach()

sphdem_scene_bad(probes_gauges_odd "-gauges expects 2 numbers per point .x,y in m., got 3 numbers" ${tiny} -gauges 0.01,0.01,0.02)
sphdem_scene_bad(probes_count "-probes expects 3 numbers per point .x,y,z in m., got 4 numbers" ${tiny} -probes 0.01,0.01,0.01,0.02)
sphdem_scene_bad(probes_outside "-probes: probe 1 at .0.07, 0.02, 0.01. m lies outside the tank" ${tiny} -probes 0.01,0.01,0.01,0.07,0.02,0.01)
sphdem_scene_bad(probes_gauge_outside "-gauges: gauge 0 at .-0.01, 0.02. m lies outside the tank's inner box" ${tiny} -gauges -0.01,0.02)
sphdem_scene_bad(probes_wall_far "-wall_probes: probe 0 at .* from the nearest wall or obstacle, farther than h" ${tiny} -dp 0.005 -wall_probes 0.025,0.02,0.04)
sphdem_scene_bad(probes_interval "-probe_interval must be >= 0" ${tiny} -probes 0.01,0.01,0.01 -probe_interval -1)
sphdem_scene_bad(probes_interval_alone "Option -probe_interval was given, but this scene has nothing for it to act on" ${tiny} -probe_interval 0.001)
sphdem_scene_bad(probes_point_alone "-wall_forces_point was given without -wall_forces" ${tiny} -wall_forces_point 0,0,0)
sphdem_scene_bad(probes_out_none "-gauges, -probes, -wall_probes and -wall_forces write their files to -out_dir: remove -out_none" ${tiny} -wall_forces)

set(chk_ev ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_log_events.py)
add_test(NAME effects_probes_off COMMAND ${chk_ev} --on SphFluidPairs --off SphProbes --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none -ts_max_steps 5 -log_view)
add_test(NAME effects_probes_on COMMAND ${chk_ev} --on SphFluidPairs,SphProbes --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -ts_max_steps 5 -log_view
         -probes 0.01,0.01,0.01 -gauges 0.01,0.01 -wall_probes 0.01,0.01,0 -wall_forces -out_dir ${SPHDEM_SCENE_OUT}/effects_probes_on)
set_tests_properties(effects_probes_off effects_probes_on PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60)
