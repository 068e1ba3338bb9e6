static const char help[] = "sphdem: weakly compressible SPH for free-surface water, in 3D, on any number of MPI ranks.\n"
                           "Usage: mpiexec -n 2 sphdem -options_file examples/<case>/<case>.opts [-out_dir D] [-log_view]\n\n";

#include <sphdem/app.h>

/* Errors read as one message per rank, naming what was wrong and where it was found, without
   PETSc's configure banner (set -sph_error_traceback for PETSc's full traceback). */
static PetscErrorCode SphErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  PetscMPIInt rank = 0;

  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (p == PETSC_ERROR_INITIAL) {
    fprintf(stderr, "[%d] sphdem ERROR: %s\n", rank, mess && mess[0] ? mess : "(no message)");
    fprintf(stderr, "[%d]   raised in %s() at %s:%d\n", rank, fun, file, line);
  }
  return n;
}

int main(int argc, char **argv)
{
  SphSim         sim;
  PetscErrorCode ierr;
  int            running = 0;

  PetscBool      traceback = PETSC_FALSE;

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-sph_error_traceback", &traceback, NULL));
  if (!traceback) PetscCall(PetscPushErrorHandler(SphErrorHandler, NULL));
  ierr = SphSimCreate(PETSC_COMM_WORLD, &sim);
  if (!ierr) ierr = SphSimSetUp(&sim);
  if (!ierr) { running = 1; ierr = SphSimRun(&sim); }
  if (ierr) {
    /* Set-up errors are raised identically on every rank, so all ranks can finish together; an
       error in the run may be on one rank only, and the others must not be left waiting. */
    if (running) MPI_Abort(PETSC_COMM_WORLD, (int)ierr);
    (void)PetscFinalize();
    return 1;
  }
  PetscCall(SphSimDestroy(&sim));
  PetscCall(PetscFinalize());
  return 0;
}
