# Unit tests of the kernel, EOS, pair sweep, halo and domain update (migration, removal, sort,
# repartition), each a PETSc program that checks measured values against stated tolerances.
sphdem_c_test(kernel test_kernel.c 1)
sphdem_c_test(eos test_eos.c 1)
# Pair sweep against an O(N^2) brute force over all gathered particles, and the pair count.
sphdem_c_test(neighbours_np1 test_neighbours.c 1)
sphdem_c_test(neighbours_np2 test_neighbours.c 2)
sphdem_c_test(neighbours_np3 test_neighbours.c 3)
sphdem_c_test(neighbours_cubic_np3 test_neighbours.c 3 -sph_kernel cubic)
# Ghost layer: completeness within 2h, the exact ghost set, exact values, refresh, several sources.
sphdem_c_test(halo_np2 test_halo.c 2)
sphdem_c_test(halo_np3 test_halo.c 3)
# Domain update: migration, removal, cell sort and owners; a forced repartition on 2 and 3 ranks.
sphdem_c_test(migrate_np1 test_migrate.c 1)
sphdem_c_test(migrate_np2 test_migrate.c 2)
sphdem_c_test(migrate_np3 test_migrate.c 3)
sphdem_c_test(migrate_repartition_np2 test_migrate.c 2 -test_repartition)
sphdem_c_test(migrate_repartition_np3 test_migrate.c 3 -test_repartition)
# SphGrid set up a second time for a box of another shape (both grids 270 000 padded cells).
sphdem_c_test(grid_resetup test_migrate.c 1 -test_grid_resetup)
# The mdbc rule's ghost-node interpolation: exact for a linear density on full, half and quarter
# kernel supports; the Shepard fallback with too few neighbours; nothing with none.
sphdem_c_test(ghost_node test_ghostnode.c 1)
# Particle shifting against brute force; a lattice moving as a whole shifts only along its surface;
# a jittered one settles; on 1, 2 and 3 ranks.
sphdem_c_test(shifting_np1 test_shifting.c 1)
sphdem_c_test(shifting_np2 test_shifting.c 2)
sphdem_c_test(shifting_np3 test_shifting.c 3)
