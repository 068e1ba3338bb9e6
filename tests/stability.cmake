# Hard cases stay numerically stable: small versions, label "stability". Included after
# scene.cmake (its helpers). The full versions are run by job scripts, not by ctest.
#   stability_guard       a runaway (here: density outside a tight band) stops every rank with the
#                         particle, the reason, the step and the time, writes the failed state, exit != 0
#   stability_dt_refused  a fixed step above the stability limit is refused before it blows up
#   scene_stability_many  twenty spheres colliding in a box on 2 ranks: finite, inside, apart
# and the hard cases, one scene each (tests/scenes/stability_*.opts, coarse: dp = 10 mm), checked
# by tests/check_stability.py (its docstrings give each physics and tolerance):
#   scene_stability_tank_rest       water at rest for 20,000 steps: none lost, quiet, no drift
#   scene_stability_dam_break       violent dam break: finite, none through a wall, density, energy;
#                                   without XSPH the walls it left are back at rest density
#   scene_stability_dense_solid     steel box thrown at 2 m/s through water: no tunnelling, rests
#   scene_stability_light_solid     100 kg/m^3 box from the bottom: rises, floats at its draft
#   scene_stability_stack           three boxes stacked in water for 1 s: no creep, no jitter
#   scene_stability_bodies_in_flow  twenty spheres and cubes in a dam break: none through another
#   scene_stability_splash_out      water falling out of the domain: removed, counted, run goes on
#   scene_stability_empty_rank      3 ranks, one of them owning nothing: runs, matches 1 rank
#   scene_stability_body_all_ranks  a body on every rank of 2 and 3: runs, matches 1 rank
# The full-size versions: job_scripts/stress.sh (doc/reports/stability-full.md).
set(tiny -options_file ${SPHDEM_SCENES}/tiny_tank.opts)
add_test(NAME stability_guard COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py
         "--expect=failed the guard at step 1, t = 0.00025 s; first: particle [0-9]+, density .* outside rho0" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${tiny} -ts_guard_density 0.0005 -out_dir ${SPHDEM_SCENE_OUT}/stability_guard)
add_test(NAME stability_dt_refused COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fails.py
         --status abort --ranks 2 "--expect=-ts_dt 0.5 s is above the stability limit" --
         ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> ${tiny} -out_none -ts_dt 0.5)
set_tests_properties(stability_guard stability_dt_refused PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60 LABELS stability)
set_tests_properties(stability_dt_refused PROPERTIES LABELS "stability;badinput")

# Twenty spheres thrown together into a box on 2 ranks (no water, 0.6 s): every state finite, none
# into a wall by more than R/2 or into another (centres at least 1.5 R apart), no energy created.
# Its many contacts make the contact reduction span MPI's segmented allreduce (coupling.c).
sphdem_scene_clean(stability_many)
sphdem_scene_run(stability_many np2 2 300 -options_file ${SPHDEM_SCENES}/bodies_many.opts)
add_test(NAME scene_stability_many_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_bodies.py many ${SPHDEM_SCENE_OUT}/scene_stability_many/np2)
set_tests_properties(scene_stability_many_check PROPERTIES FIXTURES_REQUIRED scene_stability_many TIMEOUT 60 LABELS stability)
set_tests_properties(scene_stability_many_np2 PROPERTIES LABELS stability)

# ---------------------------------------------------------------------------------------------------
# The hard cases. sphdem_stability(case np timeout [options]) runs
# tests/scenes/stability_<case>.opts on np ranks into build/tests/scene_stability_<case>/np<np>;
# sphdem_stability_check(name fixture command...) adds test scene_stability_<name>, a Python check
# of the fixture's runs.
set(stab ${CMAKE_CURRENT_SOURCE_DIR}/check_stability.py)
set(chk_bodies ${CMAKE_CURRENT_SOURCE_DIR}/check_bodies.py)
function(sphdem_stability case np timeout)
  sphdem_scene_run(stability_${case} np${np} ${np} ${timeout} -options_file ${SPHDEM_SCENES}/stability_${case}.opts ${ARGN})
  set_tests_properties(scene_stability_${case}_np${np} PROPERTIES LABELS stability)
endfunction()
function(sphdem_stability_check name fixture)
  add_test(NAME scene_stability_${name} COMMAND ${SPHDEM_PYTHON} ${ARGN})
  set_tests_properties(scene_stability_${name} PROPERTIES FIXTURES_REQUIRED ${fixture} TIMEOUT 120 LABELS stability)
endfunction()
set(sd ${SPHDEM_SCENE_OUT})

# Water at rest, 20,000 fixed steps of 3e-4 s (6 s): count constant; largest speed after the first
# 10 % below 5 % of sqrt(g H) and the RMS speed below 2 % (measured 3.0 %, 1.1 %); in the last file
# p - rho0 g (H - z) within 0.15 rho0 g H on the mean and 0.1 in spread (measured 0.079, 0.030);
# centre of mass drift below 0.1 dp (measured 0.021 dp up), free surface below 0.5 dp (0.12 dp).
sphdem_scene_clean(stability_tank_rest)
sphdem_stability(tank_rest 2 900)
sphdem_stability_check(tank_rest_check scene_stability_tank_rest ${stab} tank_rest ${sd}/scene_stability_tank_rest/np2 --depth 0.05 --dp 0.01)

# Violent dam break, 0.6 s: finite; no water centre more than dp/2 beyond a wall; density in
# [0.9, 1.2] rho0; energy never above its start by more than 1 % of what the collapse can release;
# the surge reached the far wall and ran up it. On the default scheme the mdbc walls take the
# water's own pressure, and the water-wall repulsion they bring (boundary.h) is what stops the
# thin run-up jet: without it (-sph_wall_repulsion 0) water goes 8 dp through the far wall.
sphdem_scene_clean(stability_dam_break)
sphdem_stability(dam_break 2 900)
# The run-up only shows that the surge struck the far wall: at dp = 10 mm, 6 particles across the
# column, the default scheme's artificial viscosity (alpha 0.03) damps it to 0.76 column heights
# (0.83 with alpha 0.01), hence 0.7 here; the full-size run keeps 0.8.
sphdem_stability_check(dam_break_check scene_stability_dam_break ${stab} dam_break ${sd}/scene_stability_dam_break/np2 --hi 0.18,0.05,0.16 --column-width 0.06 --dp 0.01 --runup-min 0.7)
# The dynamic walls' continuity (eq. 4) integrates to their water neighbours' kernel sum, so a wall
# particle the surge reached and left is back at rho0, if the water moves with the velocity in
# eq. 4: with -sph_boundary_walls dynamic -sph_xsph_eps 0 the wall particles that started dry, had
# water within 2h and have none at 0.6 s hold at most 0.05 rho0 g dp. With the paper's XSPH (eq. 7:
# the water moves with v plus a correction eq. 4 does not see) they keep a pressure: the dynamic
# walls' ratchet (doc/validation.md).
sphdem_scene_run(stability_dam_break noxsph 2 900 -options_file ${SPHDEM_SCENES}/stability_dam_break.opts -sph_boundary_walls dynamic -sph_xsph_eps 0)
set_tests_properties(scene_stability_dam_break_noxsph PROPERTIES LABELS stability)
sphdem_stability_check(dam_break_walls_forget scene_stability_dam_break ${stab} dam_break ${sd}/scene_stability_dam_break/noxsph --hi 0.18,0.05,0.16 --column-width 0.06 --dp 0.01 --dry-wall-p 0.05)
# The same dam break with the extrapolated walls (Adami; -sph_boundary_walls extrapolated), which
# take the water's own pressure and so push nothing back where a jet or splash runs at them: with
# the water-wall repulsion they bring by default (-sph_wall_repulsion 0.1, boundary.h) it passes the
# same checks (measured 1 rank: no water beyond a wall, density >= 0.962 rho0 in the files); without
# it (-sph_wall_repulsion 0) water goes 4.0 dp through the far wall and the density falls to 0.85.
sphdem_scene_run(stability_dam_break extrapolated 2 900 -options_file ${SPHDEM_SCENES}/stability_dam_break.opts -sph_boundary_walls extrapolated)
set_tests_properties(scene_stability_dam_break_extrapolated PROPERTIES LABELS stability)
sphdem_stability_check(dam_break_extrapolated_check scene_stability_dam_break ${stab} dam_break ${sd}/scene_stability_dam_break/extrapolated --hi 0.18,0.05,0.16 --column-width 0.06 --dp 0.01)

# Steel box thrown down at 2 m/s: lowest corner never deeper in the floor than v sqrt(M/kn)
# (measured 0.49 of it), at rest on the floor at the end, no water particle deeper than dp/2 inside
# it in any file (the default scheme's mdbc body layers with the default water-body repulsion).
sphdem_scene_clean(stability_dense_solid)
sphdem_stability(dense_solid 2 900)
sphdem_stability_check(dense_solid_check scene_stability_dense_solid ${stab} dense_solid ${sd}/scene_stability_dense_solid/np2 --size 0.03,0.03,0.03 --density 7800 --throw 2 --dp 0.01)

# Light box rising from the bottom: floats at the Archimedes height of the run's own water (the water
# on its top face counted as load) within 1.5 dp (its 0.6 dp draft is not resolved at this size: it
# rests on the water's top layer, 1.1 dp high), heave range below 0.25 dp over the last 0.3 s, never
# out of the tank, the walls hold their water (tests/scenes/stability_light_solid.opts).
sphdem_scene_clean(stability_light_solid)
sphdem_stability(light_solid 2 900)
sphdem_stability_check(light_solid_check scene_stability_light_solid ${stab} light_solid ${sd}/scene_stability_light_solid/np2
                       --size 0.1,0.1,0.06 --mass 0.06 --tank-area 0.0196 --body-area 0.01 --height 0.06 --hi 0.14,0.14,0.13 --tol 1.5 --heave-tol 0.25 --dp 0.01)

# Three boxes stacked flush in water, 1 s: each centre within 0.1 dp over the last half, the largest
# speed of the last quarter not above the second quarter's or below 1 mm/s; the top box down from
# where it was stacked by its contacts' spring compression under the loads (within 0.1 dp).
sphdem_scene_clean(stability_stack)
sphdem_stability(stack 2 900)
sphdem_stability_check(stack_check scene_stability_stack ${stab} stack ${sd}/scene_stability_stack/np2 --top 0.075 --dp 0.01)

# Twenty bodies in a dam break, 0.3 s: finite, none into a wall or another by more than half its
# smallest half size at any row (measured: 0.07 into a wall; the closest pair 0.28 of it apart, as
# body-body contact starts a surface spacing dp/2 early); the flow carried them (up to 9 dp).
sphdem_scene_clean(stability_bodies_in_flow)
sphdem_stability(bodies_in_flow 2 900)
sphdem_stability_check(bodies_in_flow_check scene_stability_bodies_in_flow ${stab} bodies_in_flow ${sd}/scene_stability_bodies_in_flow/np2
                       --opts ${SPHDEM_SCENES}/stability_bodies_in_flow.opts --hi 0.24,0.08,0.16 --tol 0.5 --dp 0.01)

# Water falling off a slab and out of the domain: the run exits 0 and its log reports the
# particles removed, equal to the drop of the count from the first file to the last diagnostics row.
set(so_dir ${sd}/scene_stability_splash_out/np2)
sphdem_scene_clean(stability_splash_out)
add_test(NAME scene_stability_splash_out_np2 COMMAND sh -c
         "mkdir -p '${so_dir}' && ${SPHDEM_MPIEXEC_STR} -n 2 '$<TARGET_FILE:sphdem>' -options_file '${SPHDEM_SCENES}/stability_splash_out.opts' -out_dir '${so_dir}' > '${so_dir}/run.log' 2>&1; rc=$?; cat '${so_dir}/run.log'; exit $rc")
set_tests_properties(scene_stability_splash_out_np2 PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 300 LABELS stability
                     FIXTURES_REQUIRED scene_stability_splash_out_clean FIXTURES_SETUP scene_stability_splash_out)
sphdem_stability_check(splash_out_check scene_stability_splash_out ${stab} splash_out ${so_dir} ${so_dir}/run.log)

# A rank with no particle: the 3-rank run (SPHDEM_MPIEXEC has --oversubscribe) has a file where
# fewer than 3 ranks own particles, loses nothing, and matches the 1-rank run to 1e-9 of each
# field's scale (check_ranks.py, which also requires the fluid on two ranks at the end).
sphdem_scene_clean(stability_empty_rank)
# The drop fills fewer cells than ranks, so no partition gets under the imbalance threshold: the
# 3-rank run must not repartition at every check for nothing (at most 5 times in its 400 steps).
sphdem_stability(empty_rank 1 300)
sphdem_stability(empty_rank 3 300 EXPECT "migrations, [1-5] repartitions")
sphdem_stability_check(empty_rank_check scene_stability_empty_rank ${stab} empty_rank ${sd}/scene_stability_empty_rank/np3 --np 3)
sphdem_stability_check(empty_rank_agree scene_stability_empty_rank ${CMAKE_CURRENT_SOURCE_DIR}/check_ranks.py --rtol 1e-9
                       ${sd}/scene_stability_empty_rank/np1 ${sd}/scene_stability_empty_rank/np3)

# A body on every rank: in every file of the 2- and 3-rank runs its surface particles lie on every
# rank; its trajectory (centre, velocity, angular velocity) is the 1-rank one within 1e-8 of each
# column's scale, 1e-7 (measured 2.6e-8 on 2 and 3 ranks over the 750 fixed steps with the fall onto
# the floor: summation order only; the mdbc ghost-node sums run in the cells' storage order, which
# the decomposition changes).
sphdem_scene_clean(stability_body_all_ranks)
foreach(np 1 2 3)
  sphdem_stability(body_all_ranks ${np} 300)
endforeach()
set(bar ${sd}/scene_stability_body_all_ranks)
sphdem_stability_check(body_all_ranks_check scene_stability_body_all_ranks ${stab} body_all_ranks ${bar}/np2 ${bar}/np3 --np 2,3)
foreach(np 2 3)
  sphdem_stability_check(body_all_ranks_agree_np${np} scene_stability_body_all_ranks ${chk_bodies} agree ${bar}/np1 ${bar}/np${np} --rtol 1e-7)
endforeach()

# A body in free flight with no water and nothing in reach: the adaptive step is still bounded (by
# the contact step of every pair: with no pair in reach there is no step limit from the water or a
# contact, and an unbounded step makes the body non-finite at step 0). Thrown up at 1 m/s from
# z = 0.05 m for 0.1 s: z = 0.05 + 0.1 - g 0.01 / 2 = 0.100950 m.
add_test(NAME stability_free_flight_dt COMMAND ${SPHDEM_RUN_EXPECT} "--expect=body 0: x \\(0\\.10000, 0\\.10000, 0\\.1009[45]\\) m" --
         ${SPHDEM_MPIEXEC} -n 1 $<TARGET_FILE:sphdem> -dp 0.01 -tank_size 0.2,0.2,0.3 -body_count 1
         -body0_radius 0.02 -body0_density 1000 -body0_position 0.1,0.1,0.05 -body0_velocity 0,0,1 -ts_max_time 0.1 -out_none)
set_tests_properties(stability_free_flight_dt PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 1 TIMEOUT 60 LABELS stability)
