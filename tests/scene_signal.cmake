# Stop signals (include/sphdem/stopsignal.h): the tiny tank, given a -ts_max_time it cannot reach
# within the test, is signalled once its time loop runs (tests/check_signal.py); it must finish the
# step, write its checkpoint and final output, print one line naming the signal and the file, and
# exit 3; the checkpoint is then continued for 8 steps (exit 0). Each run writes its own directory
# under build/tests/scene_signal/, which the checker empties first.
#   signal_term_rank1     SIGTERM to rank 1 only: rank 0 learns of it in the step's reduction
#   signal_usr1_mpiexec   SIGUSR1 to mpiexec, which forwards it to every rank (Slurm's --signal, as
#                         the job script forwards it)
#   signal_term_ranks     SIGTERM to every rank, as Slurm and PBS send it at the time limit
#   signal_term_mpiexec   SIGTERM to mpiexec: Open MPI sends the ranks SIGCONT, then SIGTERM after
#                         odls_base_sigkill_timeout (5 s here), then SIGKILL as long after; the ranks
#                         stop as above, but Open MPI's mpiexec (4.1) then exits 1 whatever they return
#   signal_usr2_out_none  SIGUSR2 to rank 0 of a run without files: exit 4, no checkpoint
set(sig_out ${SPHDEM_SCENE_OUT}/scene_signal)
set(sig_run ${SPHDEM_MPIEXEC} -n 2 $<TARGET_FILE:sphdem> -options_file ${SPHDEM_SCENES}/tiny_tank.opts -ts_max_time 100 -out_interval 0.005 -ts_monitor_interval 50)
set(sig_chk ${SPHDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_signal.py)
# sphdem_signal_test(name signal whom [checker options]): scene_<name>, the run into sig_out/<name>.
function(sphdem_signal_test name sig whom)
  add_test(NAME scene_${name} COMMAND ${sig_chk} --signal ${sig} --to ${whom} --out ${sig_out}/${name} --restart-steps 8 ${ARGN}
           -- ${sig_run} -out_dir ${sig_out}/${name})
  set_tests_properties(scene_${name} PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60)
endfunction()
sphdem_signal_test(signal_term_rank1 TERM rank1)
sphdem_signal_test(signal_usr1_mpiexec USR1 mpiexec)
sphdem_signal_test(signal_term_ranks TERM ranks)
sphdem_signal_test(signal_term_mpiexec TERM mpiexec --exit 1)
set_tests_properties(scene_signal_term_mpiexec PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV};OMPI_MCA_odls_base_sigkill_timeout=5")
add_test(NAME scene_signal_usr2_out_none COMMAND ${sig_chk} --signal USR2 --to rank0 --exit 4 -- ${sig_run} -out_none)
set_tests_properties(scene_signal_usr2_out_none PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 60)
