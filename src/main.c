static const char help[] = "sphdem: weakly compressible SPH for free-surface water, in 3D, on any number of MPI ranks.\n"
                           "Usage: mpiexec -n 2 sphdem -options_file examples/<case>/<case>.opts [-out_dir D] [-log_view]\n\n";

#include <sphdem/app.h>

int main(int argc, char **argv)
{
  SphSim         sim;
  PetscErrorCode ierr;
  int            running = 0;

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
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
