# Scene-level tests: sphdem runs small scenes (tests/scenes/*.opts, examples/) and independent Python
# readers (tests/check_*.py: numpy, h5py, xml.etree) check what it wrote. All names start scene_.
# Each case's runs write under build/tests/scene_<case>/ and are fixture setups of its check; the
# runs require a clean of that directory first, so a check never passes on a previous run's files.
#   scene_ranks_agree*       one dam break on 1, 2 and 3 ranks, matched by id to round-off
#   scene_hydrostatic_coarse the paper's tank at dp = 0.01 m: particles kept, at rest, rho0 g (H - z)
#   scene_output_readback    HDF5 / XDMF / CSV of a tiny 2-rank run against the scene's counts
#   scene_bad_*              bad input (label badinput, also badinput.cmake): exit 1 on every rank
#                            with a message naming the option, no hang
#   scene_help*              -help exits 0 and lists the main options with their units
set(SPHDEM_SCENES ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(SPHDEM_SCENE_OUT ${CMAKE_CURRENT_BINARY_DIR})
string(JOIN " " SPHDEM_MPIEXEC_STR ${SPHDEM_MPIEXEC})

# The clean step of a case: fixture scene_<case>_clean.
function(sphdem_scene_clean case)
  add_test(NAME scene_${case}_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${SPHDEM_SCENE_OUT}/scene_${case})
  set_tests_properties(scene_${case}_clean PROPERTIES FIXTURES_SETUP scene_${case}_clean)
endfunction()

# sphdem_scene_run(case test np timeout [EXPECT regex] [sphdem options]): test scene_<case>_<test>
# runs sphdem on np ranks with -out_dir build/tests/scene_<case>/<test>, as a setup of fixture
# scene_<case>. With EXPECT the run goes through run_expect.py: exit 0 and its output matching regex.
function(sphdem_scene_run case test np timeout)
  cmake_parse_arguments(PARSE_ARGV 4 run "" "EXPECT" "")
  set(name scene_${case}_${test})
  set(cmd ${SPHDEM_MPIEXEC} -n ${np} $<TARGET_FILE:sphdem> ${run_UNPARSED_ARGUMENTS}
      -out_dir ${SPHDEM_SCENE_OUT}/scene_${case}/${test})
  if(DEFINED run_EXPECT)
    set(cmd ${SPHDEM_RUN_EXPECT} "--expect=${run_EXPECT}" -- ${cmd})
  endif()
  add_test(NAME ${name} COMMAND ${cmd})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS ${np} TIMEOUT ${timeout}
                       FIXTURES_REQUIRED scene_${case}_clean FIXTURES_SETUP scene_${case})
endfunction()

# sphdem_ranks_agree(case [sphdem options]): the dam break with an obstacle (${db}) on 1, 2 and 3
# ranks with the options, and scene_<case>_check: the three agree to 1e-9 of each field's scale.
function(sphdem_ranks_agree case)
  set(dir ${SPHDEM_SCENE_OUT}/scene_${case})
  sphdem_scene_clean(${case})
  foreach(np 1 2 3)
    sphdem_scene_run(${case} np${np} ${np} 120 -options_file ${db} ${ARGN})
  endforeach()
  add_test(NAME scene_${case}_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_ranks.py
           --rtol 1e-9 ${dir}/np1 ${dir}/np2 ${dir}/np3)
  set_tests_properties(scene_${case}_check PROPERTIES FIXTURES_REQUIRED scene_${case} TIMEOUT 60)
endfunction()

# ---------------------------------------------------------------------------------------------------
# boundary_velocity: the dam break with an obstacle in a viscous liquid (nu = 5e-3 m^2/s) with
# -sph_boundary_velocity noslip, own and freeslip: the walls' shear orders the kinetic energy after
# 60 steps (check_wall_shear.py; measured -6.5 % and +6.9 % of own's); with noslip 1, 2 and 3 ranks
# agree (ranks_agree_noslip: the mirrored velocities of ghost nodes on other ranks come back with
# their densities); a rule without ghost nodes refuses the option.
sphdem_scene_clean(boundary_velocity)
foreach(m noslip own freeslip)
  sphdem_scene_run(boundary_velocity ${m} 2 120 -options_file ${SPHDEM_SCENES}/dam_break_obstacle.opts -sph_nu 5e-3 -sph_boundary_velocity ${m})
endforeach()
set(bv ${SPHDEM_SCENE_OUT}/scene_boundary_velocity)
add_test(NAME scene_boundary_velocity_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_wall_shear.py ${bv}/noslip ${bv}/own ${bv}/freeslip --margin 0.03)
set_tests_properties(scene_boundary_velocity_check PROPERTIES FIXTURES_REQUIRED scene_boundary_velocity TIMEOUT 60)

# ---------------------------------------------------------------------------------------------------
# geometry_odd: a tank 1.0 m wide and an obstacle 0.12 m wide at dp = 0.0393 m (no whole numbers of
# dp) on 2 ranks: the walls on the tank's faces, the obstacle inside its box, the water's columns
# centred (check_geometry.py), and the log's report of what the lattice cannot match.
sphdem_scene_clean(geometry_odd)
sphdem_scene_run(geometry_odd run 2 60 EXPECT "built: walls on the tank's faces, 0.5109 m high.*the water's 25 x 15 columns of dp leave 8.75 mm and 5.25 mm.*built: obstacle 0 as given, its particles 0.04 x 0.04 x 0.0433333 m apart"
                 -options_file ${SPHDEM_SCENES}/geometry_odd.opts)
add_test(NAME scene_geometry_odd_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_geometry.py
         ${SPHDEM_SCENE_OUT}/scene_geometry_odd/run --dp 0.0393 --tank 0,0,0,1.0,0.6,0.5 --layers 4 --obstacle 0.6,0.2,0,0.72,0.4,0.13)
set_tests_properties(scene_geometry_odd_check PROPERTIES FIXTURES_REQUIRED scene_geometry_odd TIMEOUT 60)

# ---------------------------------------------------------------------------------------------------
# ranks_agree: the same 60 fixed steps of a dam break with an obstacle on 1, 2 and 3 ranks give the
# same particles (by /id) with position, velocity, density and pressure equal to 1e-9 of each field's
# scale. With every pair term on (artificial viscosity, laminar viscosity, XSPH, Fourtakas density
# diffusion, the shifting sums), as the default scheme has them.
set(db ${SPHDEM_SCENES}/dam_break_obstacle.opts)
sphdem_ranks_agree(ranks_agree)

# The same with Molteni-Colagrossi density diffusion instead of Fourtakas': isolates the Fourtakas
# term (its second-order hydrostatic part is not antisymmetric in the pair, so the result depends on
# the order in which a pair is visited, and that order changes with the decomposition). The 1-rank
# run is also the reference of ranks_agree_repartition.
set(mol_dir ${SPHDEM_SCENE_OUT}/scene_ranks_agree_molteni)
sphdem_ranks_agree(ranks_agree_molteni -sph_density_diffusion molteni)
set_tests_properties(scene_ranks_agree_molteni_np1 PROPERTIES FIXTURES_SETUP "scene_ranks_agree_molteni;scene_ranks_agree_molteni_ref")

# The modified dynamic boundary on the walls and the obstacle: ghost nodes in another rank's cells are
# answered by that rank, so the three runs agree.
sphdem_ranks_agree(ranks_agree_mdbc -sph_boundary_walls mdbc)
# With the walls' mirrored velocities (-sph_boundary_velocity noslip, see boundary_velocity above).
sphdem_ranks_agree(ranks_agree_noslip -sph_boundary_velocity noslip)

# Repartitions during the run (a load-imbalance threshold every check exceeds, a check every 5 steps):
# the cell map changes and particles migrate mid-run; the result must still be the 1-rank one.
sphdem_scene_clean(ranks_agree_repartition)
foreach(np 2 3)
  sphdem_scene_run(ranks_agree_repartition np${np} ${np} 120 -options_file ${db} -sph_density_diffusion molteni
                   -partition_imbalance 1.0001 -partition_check_interval 5)
endforeach()
add_test(NAME scene_ranks_agree_repartition_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_ranks.py
         --rtol 1e-9 ${mol_dir}/np1 ${SPHDEM_SCENE_OUT}/scene_ranks_agree_repartition/np2
         ${SPHDEM_SCENE_OUT}/scene_ranks_agree_repartition/np3)
set_tests_properties(scene_ranks_agree_repartition_check PROPERTIES
                     FIXTURES_REQUIRED "scene_ranks_agree_repartition;scene_ranks_agree_molteni_ref" TIMEOUT 60)

# ---------------------------------------------------------------------------------------------------
# hydrostatic_coarse: examples/hydrostatic_tank at dp = 0.01 m (2730 fluid particles, about 550
# adaptive steps to 0.1 s: 30-90 s on 2 shared cores) on 2 ranks, an output every 0.005 s for the
# time average of the pressure. The tolerances are check_hydrostatic.py's defaults, printed with
# what was measured.
sphdem_scene_clean(hydrostatic_coarse)
sphdem_scene_run(hydrostatic_coarse run 2 400 -options_file ${PROJECT_SOURCE_DIR}/examples/hydrostatic_tank/hydrostatic_tank.opts
                 -dp 0.01 -ts_max_time 0.1 -out_interval 0.005 -ts_monitor_interval 20)
add_test(NAME scene_hydrostatic_coarse_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_hydrostatic.py
         ${SPHDEM_SCENE_OUT}/scene_hydrostatic_coarse/run --tank 0.15,0.14,0.14 --dp 0.01 --h-nominal 0.131)
set_tests_properties(scene_hydrostatic_coarse_check PROPERTIES FIXTURES_REQUIRED scene_hydrostatic_coarse TIMEOUT 60)

# ---------------------------------------------------------------------------------------------------
# output_readback: tiny tank on 2 ranks, 6 outputs (0, 0.002, ..., 0.008 and the forced one at
# 0.009 s); its log is kept in run.log for the scene counts. The expected counts are the lattice's,
# counted by hand in tests/scenes/tiny_tank.opts: 52 fluid, 404 wall, 8 obstacle. The same with
# float64 files (output_double) and compressed (output_compress: equal to output_readback's data,
# and smaller).
# sphdem_output_case(case [sphdem options]): scene_<case>_run writes build/tests/scene_<case>/run
# and its run.log; scene_<case>_check is check_output.py with the CHECK flags.
function(sphdem_output_case case)
  cmake_parse_arguments(PARSE_ARGV 1 oc "" "" "RUN;CHECK;REQUIRES")
  set(dir ${SPHDEM_SCENE_OUT}/scene_${case}/run)
  sphdem_scene_clean(${case})
  string(JOIN " " opts ${oc_RUN})
  add_test(NAME scene_${case}_run COMMAND sh -c
           "mkdir -p '${dir}' && ${SPHDEM_MPIEXEC_STR} -n 2 '$<TARGET_FILE:sphdem>' -options_file '${SPHDEM_SCENES}/tiny_tank.opts' -out_dir '${dir}' ${opts} > '${dir}/run.log' 2>&1; rc=$?; cat '${dir}/run.log'; exit $rc")
  set_tests_properties(scene_${case}_run PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 120
                       FIXTURES_REQUIRED scene_${case}_clean FIXTURES_SETUP scene_${case})
  add_test(NAME scene_${case}_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_output.py
           ${dir} ${dir}/run.log --nranks 2 --dt 2.5e-4 --interval 0.002 --max-time 0.009 --monitor 4
           --fluid 52 --wall 404 --obstacle 8 --dp 0.01 --rho0 1000 --options-file ${SPHDEM_SCENES}/tiny_tank.opts ${oc_CHECK})
  set_tests_properties(scene_${case}_check PROPERTIES FIXTURES_REQUIRED "scene_${case}" TIMEOUT 60)
  if(oc_REQUIRES)
    set_tests_properties(scene_${case}_check PROPERTIES FIXTURES_REQUIRED "scene_${case};${oc_REQUIRES}")
  endif()
endfunction()
set(ro_dir ${SPHDEM_SCENE_OUT}/scene_output_readback/run)
sphdem_output_case(output_readback)
sphdem_output_case(output_double RUN -out_precision double CHECK --double)
sphdem_output_case(output_compress RUN -out_compress 6 CHECK --compress 6 --compare ${ro_dir} REQUIRES scene_output_readback)

# ---------------------------------------------------------------------------------------------------
# bad options, each on 2 ranks over the tiny tank, label badinput (ctest -L badinput runs them all):
# check_fails.py requires, within 50 s (a rank left waiting is a failure; ctest's TIMEOUT 60 is the
# backstop), the exit status of an error found while setting up, 1 (doc/usage.md, "Exit
# behaviour"), and a line matching the regular expression from each of the 2 ranks.
# sphdem_scene_bad(name regex [STATUS s] [ANY_RANK] [sphdem options]): STATUS abort for bad input
# found only once the run has started (the first step's stability limit, a contact), which ends
# through MPI_Abort with the PETSc error code; ANY_RANK where the message comes from PETSc itself,
# printed by rank 0 only (an -options_file that cannot be read).
function(sphdem_scene_bad name regex)
  cmake_parse_arguments(PARSE_ARGV 2 bad "ANY_RANK" "STATUS" "")
  if(NOT DEFINED bad_STATUS)
    set(bad_STATUS 1)
  endif()
  set(ranks --ranks 2)
  if(bad_ANY_RANK)
    set(ranks "")
  endif()
  add_test(NAME scene_bad_${name} COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py --status ${bad_STATUS} ${ranks} "--expect=${regex}" --
           ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${bad_UNPARSED_ARGUMENTS})
  set_tests_properties(scene_bad_${name} PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60 LABELS badinput)
endfunction()
set(tiny -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none)
sphdem_scene_bad(mistyped_option "unknown or unused option.*-ts_max_tme" ${tiny} -ts_max_tme 1)
sphdem_scene_bad(dp_negative "-dp must be positive" ${tiny} -dp -1)
sphdem_scene_bad(fluid_boxes_count "-fluid_boxes expects 6 numbers per box.*got 5" ${tiny} -fluid_boxes 0,0,0,1,1)
sphdem_scene_bad(fluid_boxes_order "-fluid_boxes: box 0 has lower corner.*direction x" ${tiny} -fluid_boxes 0,0,0,-1,1,1)
sphdem_scene_bad(tank_size_count "-tank_size expects 3 numbers.*got 2" ${tiny} -tank_size 1,1)
sphdem_scene_bad(kernel_unknown "Unknown option foo for -sph_kernel" ${tiny} -sph_kernel foo)
sphdem_scene_bad(bool_value "-sph_shifting expects true or false.*got .maybe." ${tiny} -sph_shifting maybe)
sphdem_scene_bad(bool_value_out_none "-out_none expects true or false.*got .2." ${tiny} -out_none 2)
sphdem_scene_bad(cfl_range "-ts_cfl must be in" ${tiny} -ts_cfl 2)
sphdem_scene_bad(hfac_range "-sph_hfac must be in" ${tiny} -sph_hfac 10)
sphdem_scene_bad(body_repulsion_range "-sph_body_repulsion must be in \\[0, 10\\], got -1" ${tiny} -sph_body_repulsion -1)
sphdem_scene_bad(fluid_outside_tank "-fluid_boxes: box 0 reaches outside the tank" ${tiny} -fluid_boxes 0,0,0,0.06,0.04,0.03)
sphdem_scene_bad(options_file_missing "Unable to open options file .*no_such_scene.opts" ANY_RANK
                 -options_file ${SPHDEM_SCENES}/no_such_scene.opts)

# ---------------------------------------------------------------------------------------------------
# -help: bare (what a new user types first), and with a scene's options file on 2 ranks.
add_test(NAME scene_help COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_help.py --
         ${SPHDEM_MPIEXEC} -n 1 $<TARGET_FILE:sphdem> -help)
add_test(NAME scene_help_with_scene COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_help.py --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -help -options_file ${PROJECT_SOURCE_DIR}/examples/hydrostatic_tank/hydrostatic_tank.opts)
set_tests_properties(scene_help PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" TIMEOUT 60)
set_tests_properties(scene_help_with_scene PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60)

# The scheme in force is named in the run log, with the run's own options that changed one of its
# choices; -sph_scheme paper turns the default scheme's shifting and mdbc walls off.
add_test(NAME scene_scheme_default COMMAND ${SPHDEM_RUN_EXPECT}
         "--expect=Scheme: default\n.*artificial viscosity alpha = 0.03, XSPH eps = 0.5, density diffusion fourtakas.*Shifting: dr.*walls mdbc" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none -ts_max_steps 2)
add_test(NAME scene_scheme_paper COMMAND ${SPHDEM_RUN_EXPECT}
         "--expect=Scheme: paper, changed by -sph_visc_alpha\n.*artificial viscosity alpha = 0.1, XSPH eps = 0.5, density diffusion none.*Shifting: none.*walls dynamic" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none -ts_max_steps 2 -sph_scheme paper -sph_visc_alpha 0.1)
set_tests_properties(scene_scheme_default scene_scheme_paper PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 120)
sphdem_scene_bad(scheme_unknown "Unknown option dualsph for -sph_scheme" ${tiny} -sph_scheme dualsph)
sphdem_scene_bad(boundary_velocity_dynamic "-sph_boundary_velocity noslip needs ghost nodes, which the rule dynamic of the walls does not make: use -sph_boundary_walls mdbc"
                 ${tiny} -sph_boundary_walls dynamic -sph_boundary_velocity noslip)

# partition_load: the load the partition balances. The rising block at dp = 8 mm on 2 ranks (tall dry
# walls around 52 mm of water): the particle model (fluid 4, boundary 1) leaves the sweep's pairs
# out of balance, max/mean 1.122 over 300 steps; balancing the pairs the sweep measured per cell
# (the default, -partition_load pairs) reaches 1.006 from the first check on. The test wants at most
# 1.039 over 200 steps, and the particle-model run above 1.08, so that the scene keeps testing it.
# The particle-model run uses the edge cut (-partition_objective cut, 1.115): with the default
# volume objective the model's map happens to balance this scene's pairs too (1.020, 3,798 ghosts
# against the cut's 7,490), and no repartition follows.
add_test(NAME scene_partition_load_pairs COMMAND ${SPHDEM_RUN_EXPECT}
         "--expect=Load: pairs swept per rank, max/mean 1\\.0[0-3][0-9] over the run \\(-partition_load pairs\\)" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem>
         -options_file ${PROJECT_SOURCE_DIR}/examples/rising_block/rising_block_4mm.opts -dp 0.008 -ts_max_steps 200 -out_none -ts_monitor_interval 0)
set_tests_properties(scene_partition_load_pairs PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 120)
add_test(NAME scene_partition_load_particles COMMAND ${SPHDEM_RUN_EXPECT}
         "--expect=Load: pairs swept per rank, max/mean 1\\.(0[89]|[1-9][0-9])[0-9] over the run \\(-partition_load particles\\)" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem>
         -options_file ${PROJECT_SOURCE_DIR}/examples/rising_block/rising_block_4mm.opts -dp 0.008 -ts_max_steps 200 -out_none -ts_monitor_interval 0 -partition_load particles -partition_objective cut)
set_tests_properties(scene_partition_load_particles PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 120)
sphdem_scene_bad(partition_load "Unknown option work for -partition_load. Available options: particles pairs" ${tiny} -partition_load work)
sphdem_scene_bad(partition_objective "Unknown option edges for -partition_objective. Available options: volume cut" ${tiny} -partition_objective edges)

# A boundary rule registered by the test itself (one table, one registration line): still water in a
# tank whose walls take the hydrostatic pressure; the walls hold it exactly and the water stays still.
sphdem_c_test(boundary_rule_plugin test_boundaryrule.c 2)
