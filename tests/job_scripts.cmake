# The batch scripts job_scripts/slurm_example.sh and pbs_example.sh, run outside a batch system with
# its commands faked (tests/check_job_scripts.sh):
#   job_scripts_logic       the -ts_max_walltime from Slurm's and PBS's time left, the newest
#                           checkpoint's -ts_restart, the binary found from the script's checkout,
#                           SIGUSR1 forwarded, SIGTERM waited out, the PBS script's own SIGUSR1
#   job_scripts_run         the real sphdem on 2 ranks through three jobs: stopped at its wall-time
#                           limit, continued and stopped by a forwarded SIGUSR1, continued by the PBS
#                           script and stopped by its timer
#   job_scripts_shellcheck  shellcheck on the scripts and env.sh (when shellcheck is installed)
find_program(SPHDEM_BASH bash REQUIRED)
set(js_chk ${CMAKE_CURRENT_SOURCE_DIR}/check_job_scripts.sh)
add_test(NAME job_scripts_logic COMMAND ${SPHDEM_BASH} ${js_chk} logic)
set_tests_properties(job_scripts_logic PROPERTIES TIMEOUT 60)
add_test(NAME job_scripts_run COMMAND ${SPHDEM_BASH} ${js_chk} run $<TARGET_FILE:sphdem> ${CMAKE_CURRENT_SOURCE_DIR}/scenes/tiny_tank.opts ${SPHDEM_MPIEXEC})
set_tests_properties(job_scripts_run PROPERTIES ENVIRONMENT "${SPHDEM_TEST_ENV}" PROCESSORS 2 TIMEOUT 120)
find_program(SPHDEM_SHELLCHECK shellcheck)
if(SPHDEM_SHELLCHECK)
  set(js ${PROJECT_SOURCE_DIR}/job_scripts)
  add_test(NAME job_scripts_shellcheck COMMAND ${SPHDEM_SHELLCHECK} ${js}/slurm_example.sh ${js}/pbs_example.sh ${js}/env.sh ${js_chk})
  set_tests_properties(job_scripts_shellcheck PROPERTIES TIMEOUT 60)
endif()
