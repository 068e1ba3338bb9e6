# Sourced by the job scripts: lets Open MPI run as root (containers, CI).
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Plain shared-memory transport; no hunting for network devices on a laptop or CI box.
export OMPI_MCA_btl=self,vader
export OMPI_MCA_rmaps_base_oversubscribe=1
# Ranks that wait in a collective yield the core instead of spinning: a run that shares its cores
# (ctest on 2 cores, a second job) would otherwise lose much of its time to the spinning.
export OMPI_MCA_mpi_yield_when_idle=1
