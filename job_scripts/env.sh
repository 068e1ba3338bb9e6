# Sourced by the job scripts: lets Open MPI run as root (containers, CI).
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Plain shared-memory transport; no hunting for network devices on a laptop or CI box.
export OMPI_MCA_btl=self,vader
export OMPI_MCA_rmaps_base_oversubscribe=1
