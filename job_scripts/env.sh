# shellcheck shell=bash
# Sourced before running sphdem by hand or from the scripts here: Open MPI settings.
# Open MPI refuses to run as root (containers, CI) without these; elsewhere they change nothing.
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# One machine only (a laptop, a container, CI), when SPHDEM_MPI_LOCAL=1 asks for it: shared memory
# as the only transport (no hunting for network devices), more ranks than cores allowed, and ranks
# waiting in a collective yield the core instead of spinning (a run that shares its cores, as ctest
# on 2 cores or a second job, would otherwise lose much of its time to the spinning). Not on a
# cluster: without a network transport, ranks on different nodes cannot reach each other.
if [ "${SPHDEM_MPI_LOCAL:-0}" = 1 ]; then
  export OMPI_MCA_btl=self,vader
  export OMPI_MCA_rmaps_base_oversubscribe=1
  export OMPI_MCA_mpi_yield_when_idle=1
fi
