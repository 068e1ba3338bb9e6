# Surface particles of rigid bodies (paper section 2.2): on the true surface, spacing, coverage and
# count for the primitives and STL meshes; the box's exact face grids, the sphere's poles.
sphdem_c_test(bodysurface_np1 test_bodysurface.c 1 -data_dir ${CMAKE_CURRENT_SOURCE_DIR}/data)
