# Rigid-body scenes (paper section 2.2): sphdem runs them and tests/check_bodies.py (or an example's
# plotting script with --check) asserts the physics from bodies.csv. Included after scene.cmake
# (its helpers). All names start scene_bodies_.
#   scene_bodies_sphere_drop  paper 3.1 on 2 ranks against the analytic bounce (contact time, overlap,
#                             apex, RMS), examples/sphere_drop/plot_sphere_drop.py --check
#   scene_bodies_headon       two spheres head-on: momentum to 1e-10, restitution within 2 %
#   scene_bodies_headon_spheres  the same with the paper's multisphere overlap (-contact_bodies spheres)
#   scene_bodies_flush        two boxes stacked face on face from the start settle by their static overlaps
#   scene_bodies_rest         a box settling on the floor: static overlap M g / kn, no drift or jitter
#   scene_bodies_float        a coarse box in water settling at the Archimedes height of its own water
#   scene_bodies_float_mdbc   the same on the modified dynamic boundary: 1 and 2 ranks agree
#   scene_bodies_submerged    a cube held under water feels its buoyancy (boundary pressure from the
#                             water, eq. 10), on 1 and 2 ranks alike
#   scene_bodies_rolling      sliding -> rolling at 5/7 v0 (tangential spring), 1 and 2 ranks agree
#                             to 1e-9 while the body's particles change owner
set(SPHDEM_EXAMPLES ${CMAKE_SOURCE_DIR}/examples)
set(chk ${CMAKE_CURRENT_SOURCE_DIR}/check_bodies.py)

# The DEM-only sphere drop does no fluid work: its log lists the fluid effects as off and the run
# evaluates no SPH pair (and exits 0: run_expect.py).
sphdem_scene_clean(bodies_sphere_drop)
sphdem_scene_run(bodies_sphere_drop np2 2 300 EXPECT "off fluid continuity and pressure.*Run: [0-9]+ steps.* 0 pair interactions/s"
                 -options_file ${SPHDEM_EXAMPLES}/sphere_drop/sphere_drop.opts -out_interval 0.65)
add_test(NAME scene_bodies_sphere_drop_check COMMAND ${SPHDEM_PYTHON} ${SPHDEM_EXAMPLES}/sphere_drop/plot_sphere_drop.py
         ${SPHDEM_SCENE_OUT}/scene_bodies_sphere_drop/np2 --check --data-dir ${CMAKE_SOURCE_DIR}/data
         --png ${SPHDEM_SCENE_OUT}/scene_bodies_sphere_drop/sphere_drop.png)
set_tests_properties(scene_bodies_sphere_drop_check PROPERTIES FIXTURES_REQUIRED scene_bodies_sphere_drop TIMEOUT 60)

sphdem_scene_clean(bodies_headon)
sphdem_scene_run(bodies_headon np2 2 120 -options_file ${SPHDEM_SCENES}/bodies_headon.opts)
add_test(NAME scene_bodies_headon_check COMMAND ${SPHDEM_PYTHON} ${chk} headon ${SPHDEM_SCENE_OUT}/scene_bodies_headon/np2 --restitution 0.5)
set_tests_properties(scene_bodies_headon_check PROPERTIES FIXTURES_REQUIRED scene_bodies_headon TIMEOUT 60)

# The paper's multisphere body-body overlap (-contact_bodies spheres) on the same collision.
sphdem_scene_clean(bodies_headon_spheres)
sphdem_scene_run(bodies_headon_spheres np2 2 120 -options_file ${SPHDEM_SCENES}/bodies_headon.opts -contact_bodies spheres)
add_test(NAME scene_bodies_headon_spheres_check COMMAND ${SPHDEM_PYTHON} ${chk} headon ${SPHDEM_SCENE_OUT}/scene_bodies_headon_spheres/np2 --restitution 0.5)
set_tests_properties(scene_bodies_headon_spheres_check PROPERTIES FIXTURES_REQUIRED scene_bodies_headon_spheres TIMEOUT 60)

# Two boxes stacked face on face from the start (-contact_bodies surface, the default): each settles
# by its static overlap within 2 % (floor) and 5 % (box on box), no drift, no turn, no growing jitter.
sphdem_scene_clean(bodies_flush)
sphdem_scene_run(bodies_flush np2 2 300 -options_file ${SPHDEM_SCENES}/bodies_flush.opts)
add_test(NAME scene_bodies_flush_check COMMAND ${SPHDEM_PYTHON} ${chk} flush ${SPHDEM_SCENE_OUT}/scene_bodies_flush/np2)
set_tests_properties(scene_bodies_flush_check PROPERTIES FIXTURES_REQUIRED scene_bodies_flush TIMEOUT 60)

sphdem_scene_clean(bodies_rest)
sphdem_scene_run(bodies_rest np2 2 120 -options_file ${SPHDEM_SCENES}/bodies_rest.opts)
add_test(NAME scene_bodies_rest_check COMMAND ${SPHDEM_PYTHON} ${chk} rest ${SPHDEM_SCENE_OUT}/scene_bodies_rest/np2)
set_tests_properties(scene_bodies_rest_check PROPERTIES FIXTURES_REQUIRED scene_bodies_rest TIMEOUT 60)

sphdem_scene_clean(bodies_rolling)
foreach(np 1 2)
  sphdem_scene_run(bodies_rolling np${np} ${np} 120 -options_file ${SPHDEM_SCENES}/bodies_rolling.opts)
endforeach()
add_test(NAME scene_bodies_rolling_check COMMAND ${SPHDEM_PYTHON} ${chk} rolling ${SPHDEM_SCENE_OUT}/scene_bodies_rolling/np1 ${SPHDEM_SCENE_OUT}/scene_bodies_rolling/np2)
set_tests_properties(scene_bodies_rolling_check PROPERTIES FIXTURES_REQUIRED scene_bodies_rolling TIMEOUT 60)


# A coarse box floating at the water's surface (heave only) settles where the run's own water holds
# it: the mean centre height over the last 0.3 s within 0.25 dp of the Archimedes height, its
# heave range below 0.25 dp, and no water particle deeper than dp/2 inside it in any output. Box 0.125 x 0.125 x 0.075 m, 500 kg/m^3, tank area 0.0625 m^2.
sphdem_scene_clean(bodies_float)
sphdem_scene_run(bodies_float np2 2 600 -options_file ${SPHDEM_SCENES}/bodies_float.opts)
add_test(NAME scene_bodies_float_check COMMAND ${SPHDEM_PYTHON} ${chk} float ${SPHDEM_SCENE_OUT}/scene_bodies_float/np2
         --dp 0.0125 --mass 0.5859375 --tank-area 0.0625 --body-area 0.015625 --height 0.075 --tol 0.25 --size 0.125,0.125,0.075)
set_tests_properties(scene_bodies_float_check PROPERTIES FIXTURES_REQUIRED scene_bodies_float TIMEOUT 60)

# The same box with the modified dynamic boundary on its layers and on the walls, 150 steps on 1 and
# 2 ranks: a body's ghost nodes follow its shape's normals and move with it, and the two runs agree
# particle by particle and in the body's trajectory.
sphdem_scene_clean(bodies_float_mdbc)
foreach(np 1 2)
  # float64 files: check_ranks.py compares them to 1e-9
  sphdem_scene_run(bodies_float_mdbc np${np} ${np} 300 -options_file ${SPHDEM_SCENES}/bodies_float.opts -sph_boundary_walls mdbc -sph_boundary_bodies mdbc -ts_max_steps 150 -out_precision double)
endforeach()
set(bfm ${SPHDEM_SCENE_OUT}/scene_bodies_float_mdbc)
add_test(NAME scene_bodies_float_mdbc_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_ranks.py --rtol 1e-9 ${bfm}/np1 ${bfm}/np2)
add_test(NAME scene_bodies_float_mdbc_agree COMMAND ${SPHDEM_PYTHON} ${chk} agree ${bfm}/np1 ${bfm}/np2 --rtol 1e-8)
set_tests_properties(scene_bodies_float_mdbc_check scene_bodies_float_mdbc_agree PROPERTIES FIXTURES_REQUIRED scene_bodies_float_mdbc TIMEOUT 60)

# A coarse cube (4 dp a side) held under water: the water's force on it over the last 0.2 s is its
# buoyancy within 7 % (4 dp is coarse: 5.3 % measured with the pressure extrapolated from the water,
# 10.3 % with the paper's dynamic boundary particles), nothing sideways; 1 and 2 ranks agree over
# the first 0.1 s, the 1-rank run's length (the boundary pressures of the ghosts are refreshed after
# the boundary rule).
sphdem_scene_clean(bodies_submerged)
sphdem_scene_run(bodies_submerged np1 1 600 -options_file ${SPHDEM_SCENES}/bodies_submerged.opts -ts_max_time 0.1)
sphdem_scene_run(bodies_submerged np2 2 600 -options_file ${SPHDEM_SCENES}/bodies_submerged.opts)
add_test(NAME scene_bodies_submerged_check COMMAND ${SPHDEM_PYTHON} ${chk} submerged ${SPHDEM_SCENE_OUT}/scene_bodies_submerged/np2 --volume 1.25e-4 --tol 0.07 --window 0.2 --dp 0.0125 --size 0.05,0.05,0.05)
add_test(NAME scene_bodies_submerged_agree COMMAND ${SPHDEM_PYTHON} ${chk} agree ${SPHDEM_SCENE_OUT}/scene_bodies_submerged/np1 ${SPHDEM_SCENE_OUT}/scene_bodies_submerged/np2 --forces --rtol 1e-6 --prefix 15)
set_tests_properties(scene_bodies_submerged_check scene_bodies_submerged_agree PROPERTIES FIXTURES_REQUIRED scene_bodies_submerged TIMEOUT 60)

# A flat box held under water, 0.1 x 0.05 x 0.025 m (the cube's volume, 2 dp thick), as an STL mesh
# (tests/data/box_ascii.stl scaled by 0.05) and as the primitive box: the mesh's water-body
# repulsion reads its sampled distance grid (bodydistance.h) instead of the closed form, and its
# mean vertical force must match the primitive's within 1 % (measured 0.3 %); both within 15 % of
# the buoyancy (2 dp is coarse), sideways below 3 % of it (mdbc across faces 2 dp apart: measured
# 2.1 % for the mesh on the default scheme), no water inside.
sphdem_scene_clean(bodies_submerged_flat)
sphdem_scene_run(bodies_submerged_flat mesh 2 600 -options_file ${SPHDEM_SCENES}/bodies_submerged_mesh.opts -body0_stl ${CMAKE_CURRENT_SOURCE_DIR}/data/box_ascii.stl)
sphdem_scene_run(bodies_submerged_flat box 2 600 -options_file ${SPHDEM_SCENES}/bodies_submerged.opts -body0_size 0.1,0.05,0.025)
add_test(NAME scene_bodies_submerged_flat_check COMMAND ${SPHDEM_PYTHON} ${chk} submerged ${SPHDEM_SCENE_OUT}/scene_bodies_submerged_flat/mesh --volume 1.25e-4 --tol 0.15 --window 0.2 --dp 0.0125 --size 0.1,0.05,0.025
         --side-tol 0.03 --compare ${SPHDEM_SCENE_OUT}/scene_bodies_submerged_flat/box)
set_tests_properties(scene_bodies_submerged_flat_check PROPERTIES FIXTURES_REQUIRED scene_bodies_submerged_flat TIMEOUT 60)

# Bad body options on 2 ranks (tests/check_fails.py: non-zero exit, the message on the ranks, no hang).
set(tiny -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none)
sphdem_scene_bad(body_shape "Unknown option foo for -body0_shape" ${tiny} -body_count 1 -body0_shape foo)
sphdem_scene_bad(body_no_mass "Give exactly one of -body0_density and -body0_mass" ${tiny} -body_count 1 -body0_radius 0.005)
sphdem_scene_bad(body_restitution "-body0_restitution must be in \\(0, 1\\]" ${tiny} -body_count 1 -body0_radius 0.005 -body0_density 500 -body0_restitution 2)
sphdem_scene_bad(body_stl_missing "cannot open STL file" ${tiny} -body_count 1 -body0_shape mesh -body0_stl ${CMAKE_CURRENT_SOURCE_DIR}/data/no_such.stl -body0_density 500)
sphdem_scene_bad(body_outside_tank "Body 0 .*-body0_position.* reaches .* into the tank" ${tiny} -body_count 1 -body0_radius 0.005 -body0_density 500 -body0_position 5,5,5)
sphdem_scene_bad(boundary_rule "Unknown option foo for -sph_boundary_bodies" ${tiny} -sph_boundary_bodies foo)
# An effect's option in a scene that has nothing for it to act on: an error naming it.
sphdem_scene_bad(effect_no_water "Option -sph_nu was given, but this scene has nothing for it to act on: it needs water" -options_file ${SPHDEM_EXAMPLES}/sphere_drop/sphere_drop.opts -out_none -sph_nu 1e-6)
sphdem_scene_bad(effect_no_boundary "Option -sph_boundary_walls was given, but this scene has nothing for it to act on: it needs water and a tank or obstacles" -options_file ${SPHDEM_SCENES}/stability_empty_rank.opts -out_none -ts_max_steps 1 -sph_boundary_walls dynamic)
sphdem_scene_bad(effect_no_wall "Option -sph_wall_repulsion was given, but this scene has nothing for it to act on: it needs water and a tank or obstacles" -options_file ${SPHDEM_EXAMPLES}/sphere_drop/sphere_drop.opts -out_none -sph_wall_repulsion 0.1)
sphdem_scene_bad(wall_repulsion_range "-sph_wall_repulsion must be in \\[0, 10\\], got 20" ${tiny} -sph_wall_repulsion 20)
sphdem_scene_bad(effect_no_body "Option -wall_friction was given, but this scene has nothing for it to act on: it needs bodies" ${tiny} -wall_friction 0.3)
sphdem_scene_bad(body_mistyped "unknown or unused option.*-body0_frction" ${tiny} -body_count 1 -body0_radius 0.005 -body0_density 500 -body0_frction 0.1)
sphdem_scene_bad(body_dt_contact "-ts_dt .* above the stability limit .*contact duration" STATUS abort ${tiny} -body_count 1 -body0_radius 0.005 -body0_density 500 -body0_position 0.01,0.01,0.035)

# Only the effects a scene calls for run: check_log_events.py reads each PETSc log event's call
# count from -log_view (an unregistered event name is an error), so it sees which physics ran. Water
# without bodies, on the default scheme: the walls' density from the water (mdbc) with the
# water-wall repulsion they bring, and the shifting; no body repulsion, body motion, coupling or
# contact; on the paper's scheme none of the first three (its walls integrate their density and
# need no repulsion, it has no shifting). The sphere drop, no water, started 2 mm above the
# floor and run for 0.05 s (1 bounce): bodies and contact, no SPH sweep and nothing of the water's. A body held in
# water, out of reach of the walls: extrapolation, repulsion and the fluid force, no contact; with
# -sph_body_repulsion 0 the repulsion is never called.
set(chk_ev ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_log_events.py)
set(body_ev SphBodyMotion,SphBodyReduce)
add_test(NAME effects_water_only COMMAND ${chk_ev} --on SphFluidPairs,SphHaloUpdate,SphBoundaryPres,SphShifting,SphWallRepulsion --off SphBodyRepulsion,${body_ev},SphBodyFluidForce,SphContactSearch,SphContactLaw --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none -log_view)
add_test(NAME effects_water_only_paper COMMAND ${chk_ev} --on SphFluidPairs,SphHaloUpdate --off SphBoundaryPres,SphShifting,SphBodyRepulsion,SphWallRepulsion,${body_ev},SphBodyFluidForce,SphContactSearch,SphContactLaw --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none -log_view -sph_scheme paper)
# Extrapolated walls bring the water-wall repulsion; -sph_wall_repulsion 0 takes it out again.
add_test(NAME effects_wall_repulsion COMMAND ${chk_ev} --on SphFluidPairs,SphBoundaryPres,SphWallRepulsion --off SphBodyRepulsion,${body_ev} --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none -log_view -sph_boundary_walls extrapolated)
add_test(NAME effects_wall_repulsion_off COMMAND ${chk_ev} --on SphBoundaryPres --off SphWallRepulsion --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -out_none -log_view -sph_boundary_walls extrapolated -sph_wall_repulsion 0)
add_test(NAME effects_dem_only COMMAND ${chk_ev} --on ${body_ev},SphContactSearch,SphContactLaw --off SphFluidPairs,SphBoundaryPres,SphBodyRepulsion,SphBodyFluidForce --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_EXAMPLES}/sphere_drop/sphere_drop.opts -body0_position 0,0,0.052 -ts_max_time 0.05 -out_none -log_view)
add_test(NAME effects_body_in_water COMMAND ${chk_ev} --on SphFluidPairs,SphBoundaryPres,SphBodyRepulsion,SphBodyFluidForce,${body_ev} --off SphContactSearch,SphContactLaw --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/bodies_submerged.opts -ts_max_steps 20 -out_none -log_view)
add_test(NAME effects_repulsion_off COMMAND ${chk_ev} --on SphBoundaryPres,SphBodyFluidForce --off SphBodyRepulsion --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/bodies_submerged.opts -ts_max_steps 20 -out_none -log_view -sph_body_repulsion 0)
set_tests_properties(effects_water_only effects_water_only_paper effects_wall_repulsion effects_wall_repulsion_off effects_dem_only effects_body_in_water effects_repulsion_off PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 120)
sphdem_scene_bad(contact_bodies_one_body "-contact_bodies.*two or more bodies" ${tiny} -body_count 1 -body0_radius 0.005 -body0_density 500 -contact_bodies spheres)
# The same flush stack with the paper's sphere pairs: the coincident surface spheres give no normal,
# an error that says why and what to do, on every rank.
sphdem_scene_bad(stack_flush_spheres "placed flush.*-contact_bodies surface" STATUS abort -options_file ${SPHDEM_SCENES}/stability_stack.opts -contact_bodies spheres -out_none -ts_max_steps 5)
# A geometry option the body's shape does not use is refused, naming it.
sphdem_scene_bad(body_shape_option "-body0_size was given, but a mesh body does not use it" -options_file ${SPHDEM_SCENES}/bodies_submerged.opts -body0_shape mesh -body0_stl ${CMAKE_CURRENT_SOURCE_DIR}/data/box_ascii.stl -out_none)
