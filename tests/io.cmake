# Output module: tests/test_io.c writes a synthetic particle set (parallel HDF5, XDMF, CSV) and
# tests/check_io.py reads it back independently. Each write is a fixture setup for its check and is
# itself preceded by removing its directory, so a check never passes on a previous run's files.
# sphdem_io_case(name np [WRITE test_io options...] [CHECK check_io.py flags...])
function(sphdem_io_case name np)
  cmake_parse_arguments(PARSE_ARGV 2 io "" "" "WRITE;CHECK")
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
  add_test(NAME ${name}_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir})
  set_tests_properties(${name}_clean PROPERTIES FIXTURES_SETUP ${name}_clean)
  sphdem_c_test(${name}_write test_io.c ${np} -out_dir ${dir} ${io_WRITE})
  set_tests_properties(${name}_write PROPERTIES FIXTURES_REQUIRED ${name}_clean FIXTURES_SETUP ${name} TIMEOUT 120)
  add_test(NAME ${name}_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_io.py ${dir} ${np} ${io_CHECK})
  set_tests_properties(${name}_check PROPERTIES FIXTURES_REQUIRED ${name} TIMEOUT 60)
endfunction()

sphdem_io_case(io_np2 2)
sphdem_io_case(io_np3 3)                                        # rank 1 owns no particles
sphdem_io_case(io_empty_np2 2 WRITE -test_empty CHECK --empty)  # no particles anywhere: zero-length datasets
# Fixed particles whose ids are one range: written apart (walls.h5 and each file's /walls), their
# rows in id order whatever rank holds them (the second output reverses the order).
sphdem_io_case(io_walls_np2 2 WRITE -test_walls CHECK --walls)
sphdem_io_case(io_walls_np3 3 WRITE -test_walls CHECK --walls)
# -out_precision double: float64 reals, the XDMF's Precision 8; -out_compress: every dataset
# deflated with shuffle, written collectively, read back equal.
sphdem_io_case(io_double_np2 2 WRITE -test_walls -out_precision double CHECK --walls --double)
sphdem_io_case(io_compress_np3 3 WRITE -test_walls -out_compress 6 CHECK --walls --compress 6)
sphdem_io_case(io_compress_double_np2 2 WRITE -out_precision double -out_compress 1 CHECK --double --compress 1)

# -out_none writes nothing: not even the directory.
set(io_none_dir ${CMAKE_CURRENT_BINARY_DIR}/io_none)
add_test(NAME io_none_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${io_none_dir})
set_tests_properties(io_none_clean PROPERTIES FIXTURES_SETUP io_none_clean)
sphdem_c_test(io_none_write test_io.c 2 -out_dir ${io_none_dir} -out_none)
set_tests_properties(io_none_write PROPERTIES FIXTURES_REQUIRED io_none_clean FIXTURES_SETUP io_none TIMEOUT 120)
add_test(NAME io_none_check COMMAND ${SPHDEM_PYTHON} -c
  "import os, sys; sys.exit('-out_none created ' + sys.argv[1] if os.path.exists(sys.argv[1]) else 0)" ${io_none_dir})
set_tests_properties(io_none_check PROPERTIES FIXTURES_REQUIRED io_none TIMEOUT 60)

# Bad options and an uncreatable directory must fail on every rank with the message, not hang
# (check_fails.py: non-zero exit within 50 s). The directory lies under a regular file (this
# source), which fails even when the tests run as root.
sphdem_c_test_fails(io_bad_interval test_io.c 2 "-out_interval must be >= 0"
                    -out_dir ${CMAKE_CURRENT_BINARY_DIR}/io_bad_interval -out_interval -1)
sphdem_c_test_fails(io_bad_dir test_io.c 2 "Cannot create output directory .*test_io.c/out"
                    -out_dir ${CMAKE_CURRENT_SOURCE_DIR}/test_io.c/out)
sphdem_c_test_fails(io_bad_precision test_io.c 2 "Unknown option half for -out_precision. Available options: single double"
                    -out_dir ${CMAKE_CURRENT_BINARY_DIR}/io_bad_precision -out_precision half)
sphdem_c_test_fails(io_bad_compress test_io.c 2 "-out_compress must be a deflate level in \\[0, 9\\] \\(got 10\\)"
                    -out_dir ${CMAKE_CURRENT_BINARY_DIR}/io_bad_compress -out_compress 10)

# An output field registered by the test itself (one table, one registration line): written into
# every particle file (equal to |velocity| row by row) and listed in every step of sphdem.xmf.
sphdem_c_test(io_field_plugin test_iofield.c 2 -options_file ${CMAKE_CURRENT_SOURCE_DIR}/scenes/tiny_tank.opts -out_dir ${CMAKE_CURRENT_BINARY_DIR}/io_field_plugin)

# ParaView's readers on a real run's sphdem.xmf (check_paraview.py through pvpython): Xdmf3ReaderS,
# Xdmf3ReaderT and the legacy XDMFReader each give every output time, its two grids (the particles,
# the walls from walls.h5 and the file's /walls), one vertex cell per particle and every field equal
# to the HDF5 files, on 1 and 2 ranks, and from compressed files (the HDF5 1.10 format).
# Skipped (exit 77) without pvpython.
find_program(SPHDEM_PVPYTHON NAMES pvpython)
function(sphdem_io_paraview name np)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
  add_test(NAME ${name}_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir})
  set_tests_properties(${name}_clean PROPERTIES FIXTURES_SETUP ${name}_clean)
  add_test(NAME ${name}_run COMMAND ${SPHDEM_MPIEXEC} -n ${np} $<TARGET_FILE:sphdem>
           -options_file ${CMAKE_CURRENT_SOURCE_DIR}/scenes/tiny_tank.opts -out_dir ${dir} ${ARGN})
  set_tests_properties(${name}_run PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS ${np} TIMEOUT 120
                       FIXTURES_REQUIRED ${name}_clean FIXTURES_SETUP ${name})
  add_test(NAME ${name}_check COMMAND ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_paraview.py ${dir}
           --pvpython ${SPHDEM_PVPYTHON} --nranks ${np})
  set_tests_properties(${name}_check PROPERTIES FIXTURES_REQUIRED ${name} TIMEOUT 300 SKIP_RETURN_CODE 77)
endfunction()
sphdem_io_paraview(io_paraview_np1 1)
sphdem_io_paraview(io_paraview_np2 2)
sphdem_io_paraview(io_paraview_compress_np2 2 -out_compress 6)
