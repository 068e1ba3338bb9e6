# Bad input (label badinput, ctest -L badinput): every malformed option, file or scene must end the
# run within the time limit on every rank with exit status 1 and a message naming what was wrong
# (sphdem_scene_bad, tests/scene.cmake; the older cases are there and in scene_bodies.cmake and
# scene_restart.cmake). 2 ranks, the tiny tank unless a case needs another scene; each a few seconds.
set(tiny -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none)
set(ball -body_count 1 -body0_radius 0.005 -body0_density 500 -body0_position 0.01,0.01,0.035)

# numbers: not a number, not finite, not whole, beyond 32 bits, no value, too many
sphdem_scene_bad(dp_not_number "-dp expects a finite number, got 'abc'" ${tiny} -dp abc)
sphdem_scene_bad(dp_nan "-dp expects a finite number, got 'nan'" ${tiny} -dp nan)
sphdem_scene_bad(dp_no_value "-dp expects a finite number, got ''" ${tiny} -dp)
sphdem_scene_bad(ts_max_time_inf "-ts_max_time expects a finite number, got 'inf'" ${tiny} -ts_max_time inf)
sphdem_scene_bad(ts_max_time_overflow "-ts_max_time expects a finite number, got '1e999'" ${tiny} -ts_max_time 1e999)
sphdem_scene_bad(ts_max_steps_overflow "-ts_max_steps 99999999999 is out of range: it must lie in \\[-2147483648, 2147483647\\]" ${tiny} -ts_max_steps 99999999999)
sphdem_scene_bad(ts_max_steps_fraction "-ts_max_steps expects a whole number, got '2.5'" ${tiny} -ts_max_steps 2.5)
sphdem_scene_bad(ts_max_steps_text "-ts_max_steps expects a whole number, got 'many'" ${tiny} -ts_max_steps many)
sphdem_scene_bad(ts_cfl_text "-ts_cfl expects a finite number, got '0.2x'" ${tiny} -ts_cfl 0.2x)
sphdem_scene_bad(sph_hfac_nan "-sph_hfac expects a finite number, got 'nan'" ${tiny} -sph_hfac nan)
sphdem_scene_bad(boundary_layers_fraction "-boundary_layers expects a whole number, got '1.5'" ${tiny} -boundary_layers 1.5)
sphdem_scene_bad(body_count_overflow "-body_count 3000000000 is out of range" ${tiny} -body_count 3000000000)
sphdem_scene_bad(gravity_nan "-gravity expects finite numbers separated by commas, got 'nan' as number 3" ${tiny} -gravity 0,0,nan)
sphdem_scene_bad(gravity_too_many "-gravity expects at most 3 numbers, got 4" ${tiny} -gravity 0,0,-9.81,1)
sphdem_scene_bad(gravity_too_few "-gravity expects 3 numbers \\(x,y,z\\), got 2" ${tiny} -gravity 0,-9.81)
sphdem_scene_bad(fluid_boxes_inf "-fluid_boxes expects finite numbers separated by commas, got 'inf' as number 4" -dp 0.01 -fluid_boxes 0,0,0,inf,0.04,0.04 -out_none)
sphdem_scene_bad(body_position_nan "-body0_position expects finite numbers separated by commas, got 'nan' as number 1" ${tiny} ${ball} -body0_position nan,0.01,0.035)
sphdem_scene_bad(body_density_inf "-body0_density expects a finite number, got 'inf'" ${tiny} -body_count 1 -body0_radius 0.005 -body0_density inf)
sphdem_scene_bad(body_quaternion_too_many "-body0_quaternion expects at most 4 numbers, got 5" ${tiny} ${ball} -body0_quaternion 1,0,0,0,0)
sphdem_scene_bad(body_box_size_count "-body0_size takes 3 values, got 2" ${tiny} -body_count 1 -body0_shape box -body0_size 0.01,0.01 -body0_density 500)

# ranges: negative, zero, outside a bound
sphdem_scene_bad(tank_size_negative "-tank_size must be at least 2 dp in every direction, got -0.04 in y" ${tiny} -tank_size 0.05,-0.04,0.05)
sphdem_scene_bad(boundary_layers_range "-boundary_layers must be in \\[0, 8\\]" ${tiny} -boundary_layers 9)
sphdem_scene_bad(ts_max_time_zero "-ts_max_time must be positive \\[s\\], got 0" ${tiny} -ts_max_time 0)
sphdem_scene_bad(ts_dt_negative "-ts_dt must be positive" ${tiny} -ts_dt -1)
sphdem_scene_bad(ts_monitor_negative "-ts_monitor_interval must be >= 0" ${tiny} -ts_monitor_interval -1)
sphdem_scene_bad(out_interval_negative "-out_interval must be >= 0" ${tiny} -out_interval -1)
sphdem_scene_bad(sph_c0_negative "-sph_c0 must be positive" ${tiny} -sph_c0 -5)
sphdem_scene_bad(sph_nu_negative "-sph_nu must be >= 0" ${tiny} -sph_nu -1)
sphdem_scene_bad(grid_skin_range "-grid_skin must be in \\[0, 1\\], got 2" ${tiny} -grid_skin 2)
sphdem_scene_bad(partition_imbalance_range "-partition_imbalance 0.5 is out of range" ${tiny} -partition_imbalance 0.5)
sphdem_scene_bad(ts_guard_speed_zero "-ts_guard_speed must be positive" ${tiny} -ts_guard_speed 0)
sphdem_scene_bad(body_count_negative "-body_count must be in \\[0, 100000\\], got -1" ${tiny} -body_count -1)
sphdem_scene_bad(body_radius_zero "-body0_radius must be positive for a sphere" ${tiny} -body_count 1 -body0_radius 0 -body0_density 500)
sphdem_scene_bad(body_mass_negative "-body0_mass must be positive \\[kg\\], got -1" ${tiny} -body_count 1 -body0_radius 0.005 -body0_mass -1)
sphdem_scene_bad(domain_lo_alone "Give both -domain_lo and -domain_hi, or neither" ${tiny} -domain_lo 0,0,0)
sphdem_scene_bad(tank_origin_alone "-tank_origin given without -tank_size" -dp 0.01 -fluid_boxes 0,0,0,0.04,0.04,0.04 -tank_origin 0,0,0 -out_none)

# sizes that cannot be stored or indexed: refused before anything is allocated, no endless loop
sphdem_scene_bad(fluid_boxes_far "-fluid_boxes: box 0 reaches 1e\\+14 dp from the lattice's origin in x" -dp 0.01 -fluid_boxes 0,0,0,1e12,0.04,0.04 -out_none)
sphdem_scene_bad(fluid_boxes_points "-fluid_boxes: box 0 holds 1e\\+11 lattice points at dp = 0.01 m" -dp 0.01 -fluid_boxes 0,0,0,1e5,1,1 -out_none)
sphdem_scene_bad(dp_tiny "-tank_size reaches .* dp from the lattice's origin" ${tiny} -dp 1e-300)
sphdem_scene_bad(grid_too_large "Cell grid of .* too large for 32-bit indices" -dp 0.01 -fluid_boxes 0,0,0,0.04,0.04,0.04 -domain_lo -1e6,-1e6,-1e6 -domain_hi 1e6,1e6,1e6 -out_none)
sphdem_scene_bad(body_sphere_huge "body 0 needs a lattice of 4.096e\\+09 points at dp = 0.01 m" ${tiny} -body_count 1 -body0_shape sphere -body0_radius 8 -body0_density 500)
sphdem_scene_bad(body_box_huge "body 0 needs a lattice of 8e\\+09 points" ${tiny} -body_count 1 -body0_shape box -body0_size 20,20,20 -body0_density 500)
sphdem_scene_bad(body_surface_huge "body 0 needs about 6.144e\\+11 surface particles at spacing 0.005 m" ${tiny} -body_count 1 -body0_radius 800 -body0_density 500 -body_fluid_boundary shell)

# scenes that would run wrongly
sphdem_scene_bad(bodies_overlap "bodies 0 and 1 overlap by 0.02 m at the start" -options_file ${SPHDEM_SCENES}/bodies_flush.opts -out_none
                 -body1_position 0.013,-0.007,0.06 -body1_quaternion 1,0,0,0)
sphdem_scene_bad(tank_narrow "-tank_size 0.0205 m in y is narrower than the smoothing length h = 0.0207846 m \\(half the kernel support 2h = 0.0415692 m\\)" ${tiny}
                 -tank_size 0.05,0.0205,0.05 -fluid_boxes 0,0,0,0.05,0.0205,0.03 -obstacle_boxes 0.02,0,0,0.04,0.02,0.02)
sphdem_scene_bad(water_none_left "-fluid_boxes: the 1 water block\\(s\\) hold no particle" ${tiny} -obstacle_boxes 0,0,0,0.05,0.04,0.03)

# files: not HDF5, not STL, a directory
sphdem_scene_bad(restart_not_hdf5 "HDF5 call .*H5Fopen.* failed for .*tiny_tank.opts" ${tiny} -ts_restart ${SPHDEM_SCENES}/tiny_tank.opts)
sphdem_scene_bad(body_stl_not_stl "is not an STL file" ${tiny} -body_count 1 -body0_shape mesh -body0_stl ${SPHDEM_SCENES}/tiny_tank.opts -body0_density 500)
sphdem_scene_bad(body_stl_directory "cannot read STL file .*: not a regular file" ${tiny} -body_count 1 -body0_shape mesh -body0_stl ${CMAKE_CURRENT_SOURCE_DIR}/data -body0_density 500)

# A checkpoint with a defect in the last rank's share of the particles: rank 1 alone finds it and
# every rank must raise it (before, rank 0 went on into the next collective read and waited).
set(bi_dir ${SPHDEM_SCENE_OUT}/badinput_checkpoint)
set(bi_scene -options_file ${SPHDEM_SCENES}/tiny_tank.opts ${ball} -ts_dt 0)
add_test(NAME badinput_checkpoint_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${bi_dir})
set_tests_properties(badinput_checkpoint_clean PROPERTIES FIXTURES_SETUP badinput_checkpoint_clean)
add_test(NAME badinput_checkpoint_run COMMAND ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${bi_scene} -ts_max_steps 3 -ts_checkpoint_interval 1 -out_dir ${bi_dir})
set_tests_properties(badinput_checkpoint_run PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60
                     FIXTURES_REQUIRED badinput_checkpoint_clean FIXTURES_SETUP badinput_checkpoint_run)
foreach(mode body short)
  add_test(NAME badinput_checkpoint_${mode} COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/corrupt_checkpoint.py ${bi_dir}/checkpoint.h5 ${bi_dir}/${mode}.h5 ${mode})
  set_tests_properties(badinput_checkpoint_${mode} PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED badinput_checkpoint_run FIXTURES_SETUP badinput_checkpoint_${mode})
endforeach()
sphdem_scene_bad(restart_body_index "-ts_restart .*body.h5: particle [0-9]+ of body 7, the scene has 1 bodies \\(found on rank 1\\)" ${bi_scene} -ts_restart ${bi_dir}/body.h5 -out_none)
sphdem_scene_bad(restart_short_dataset "short.h5: dataset /body_offset has 478 rows, reading \\[[0-9]+, 483\\) \\(found on rank 1\\)" ${bi_scene} -ts_restart ${bi_dir}/short.h5 -out_none)
set_tests_properties(scene_bad_restart_body_index PROPERTIES FIXTURES_REQUIRED badinput_checkpoint_body)
set_tests_properties(scene_bad_restart_short_dataset PROPERTIES FIXTURES_REQUIRED badinput_checkpoint_short)

# No water: the monitor says so and diagnostics.csv has no density range (nan), not +-1.8e308.
set(nw_dir ${SPHDEM_SCENE_OUT}/scene_no_water)
add_test(NAME scene_no_water_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${nw_dir})
set_tests_properties(scene_no_water_clean PROPERTIES FIXTURES_SETUP scene_no_water_clean)
add_test(NAME scene_no_water_monitor COMMAND ${SPHDEM_RUN_EXPECT} "--expect=step +2 .*\\(no water\\)" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_EXAMPLES}/sphere_drop/sphere_drop.opts -ts_max_steps 2 -ts_monitor_interval 1 -out_dir ${nw_dir})
set_tests_properties(scene_no_water_monitor PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60
                     FIXTURES_REQUIRED scene_no_water_clean FIXTURES_SETUP scene_no_water)
add_test(NAME scene_no_water_diagnostics COMMAND ${SPHDEM_PYTHON} -c
         "import csv, math, sys; r = list(csv.DictReader(open(sys.argv[1]))); ok = r and all(math.isnan(float(x['rhomin'])) and math.isnan(float(x['rhomax'])) for x in r); sys.exit(0 if ok else 'density range without water: ' + str(r))"
         ${nw_dir}/diagnostics.csv)
set_tests_properties(scene_no_water_diagnostics PROPERTIES FIXTURES_REQUIRED scene_no_water TIMEOUT 60)

# An error raised on one rank alone, with the others waiting in a collective, still ends within
# seconds with status 1 (sphdem's main aborts after SphErrorOnAllRanks); raised on every rank, the
# ranks finish together, each with status 1.
add_executable(test_error_agree test_error_agree.c)
target_link_libraries(test_error_agree PRIVATE sphdemlib)
add_test(NAME badinput_error_one_rank COMMAND ${SPHDEM_CHECK_FAILS} --timeout 30 --status 1 "--expect=\\[1\\] test error: not every rank failed, aborting" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:test_error_agree> -test_fail one)
add_test(NAME badinput_error_all_ranks COMMAND ${SPHDEM_CHECK_FAILS} --timeout 30 --status 1 --ranks 2 "--expect=test error: every rank failed, finishing together" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:test_error_agree> -test_fail all)
set_tests_properties(badinput_error_one_rank badinput_error_all_ranks PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60 LABELS badinput)
