static const char help[] = "sphdem: weakly compressible SPH for free-surface water, in 3D, on any number of MPI ranks.\n"
                           "Usage: mpiexec -n 2 sphdem -options_file examples/<case>/<case>.opts [-out_dir D] [-log_view]\n\n";

#include <sphdem/app.h>
#include <sphdem/stopsignal.h>
#include <sphdem/version.h>
#include <hdf5.h>
#include <metis.h>
#include <string.h>

/* Errors read as one message per rank, naming what was wrong and where it was found, without
   PETSc's configure banner (set -sph_error_traceback for PETSc's full traceback). */
/* How long the ranks that failed in the set-up wait for each other before deciding that the error
   was one rank's own [s]: they raise it within milliseconds of each other. */
#define SPH_ERROR_AGREE_S 10.0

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
  int            running = 0, version = 0, status;
  PetscBool      traceback = PETSC_FALSE;
  MPI_Comm       errcomm;

  /* -version: ours, without PETSc's banner (PetscInitialize would print it and go on) */
  for (int i = 1; i < argc; i++)
    if (!strcmp(argv[i], "-version")) {
      version = 1;
      for (int j = i; j < argc; j++) argv[j] = argv[j + 1];
      argc--;
      break;
    }
  ierr = PetscInitialize(&argc, &argv, NULL, help);
  if (ierr) {
    /* bad input found before PETSc is usable (an -options_file that cannot be read): exit status 1
       as for any set-up error; aborting, since PETSc cannot be finalized and no rank may be left
       waiting */
    int mpi = 0;
    (void)MPI_Initialized(&mpi);
    if (mpi) MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
  /* after PetscInitialize, so that ours and not PETSc's handles the stop signals (stopsignal.h) */
  PetscCall(SphStopSignalInstall());
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-sph_error_traceback", &traceback, NULL));
  if (version) {
    unsigned hmaj, hmin, hrel;
    (void)H5get_libversion(&hmaj, &hmin, &hrel);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "sphdem %s (PETSc %d.%d.%d, HDF5 %u.%u.%u, METIS %d.%d.%d)\n", SPHDEM_VERSION, PETSC_VERSION_MAJOR, PETSC_VERSION_MINOR, PETSC_VERSION_SUBMINOR, hmaj, hmin, hrel, METIS_VER_MAJOR, METIS_VER_MINOR,
                          METIS_VER_SUBMINOR));
    PetscCall(PetscFinalize());
    return 0;
  }
  if (!traceback) PetscCall(PetscPushErrorHandler(SphErrorHandler, NULL));
  PetscCallMPI(MPI_Comm_dup(PETSC_COMM_WORLD, &errcomm));
  ierr = SphSimCreate(PETSC_COMM_WORLD, &sim);
  if (!ierr) ierr = SphSimSetUp(&sim);
  if (!ierr) {
    running = 1;
    ierr    = SphSimRun(&sim);
  }
  if (ierr) {
    /* Set-up errors are raised identically on every rank (a check only one rank can make goes
       through SphCheckCollective), so all ranks can finish together; should one still be raised on
       one rank alone, the others wait in their next collective, and an abort (status 1, as any
       set-up error) ends them. An error in the run may be on one rank only: abort at once. */
    if (running) MPI_Abort(PETSC_COMM_WORLD, (int)ierr);
    if (!SphErrorOnAllRanks(errcomm, SPH_ERROR_AGREE_S)) {
      fprintf(stderr, "sphdem: the error above was raised on this rank only; ending every rank\n");
      MPI_Abort(PETSC_COMM_WORLD, 1);
    }
    (void)MPI_Comm_free(&errcomm);
    (void)PetscFinalize();
    return 1;
  }
  PetscCallMPI(MPI_Comm_free(&errcomm));
  status = SphSimExitStatus(&sim);
  PetscCall(SphSimDestroy(&sim));
  PetscCall(PetscFinalize());
  return status;
}
