/* The last line of defence against a set-up error raised on one rank alone (sphdem's main): the
   failing ranks meet on a communicator of their own (SphErrorOnAllRanks) and, if some rank never
   arrives because it waits in a collective elsewhere, the run is aborted with status 1 instead of
   hanging. -test_fail all: every rank fails, they agree and finish; -test_fail one: the last rank
   fails, the others wait in a barrier on PETSC_COMM_WORLD for ever. Both must exit 1 in seconds. */
#include <sphdem/options.h>

int main(int argc, char **argv)
{
  char        mode[16] = "all";
  PetscMPIInt rank, size;
  MPI_Comm    errcomm;
  PetscBool   fail;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-test_fail", mode, sizeof(mode), NULL));
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCallMPI(MPI_Comm_dup(PETSC_COMM_WORLD, &errcomm));
  fail = (PetscBool)(!strcmp(mode, "all") || rank == size - 1);
  if (!fail) {
    PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD)); /* never completes: the last rank does not come */
    PetscCall(PetscFinalize());
    return 0;
  }
  fprintf(stderr, "[%d] test error: raised on %s\n", rank, !strcmp(mode, "all") ? "every rank" : "this rank only");
  if (!SphErrorOnAllRanks(errcomm, 2.0)) {
    fprintf(stderr, "[%d] test error: not every rank failed, aborting\n", rank);
    MPI_Abort(PETSC_COMM_WORLD, 1);
  }
  fprintf(stderr, "[%d] test error: every rank failed, finishing together\n", rank);
  PetscCallMPI(MPI_Comm_free(&errcomm));
  PetscCall(PetscFinalize());
  return 1;
}
