/* Writes two particle outputs and two diagnostics rows from a synthetic particle set whose values
   are a known function of the global id (see tests/check_io.py, which reads them back).
   Rank r owns 10 r + 3 particles, except rank 1 owns none when there are 3 or more ranks. The second
   output reverses the global id order and omits the rank array (the writer must use the MPI rank).
   -test_empty gives every rank zero particles. Kinds: id mod 3 (the fixed ones, kind 1, are no
   range of ids: they stay in the particle files), or with -test_walls the ids of the middle third
   fixed (written apart, walls.h5), the first third water, the last a body's (kind 2). */
#include <sphdem/io.h>
#include <sphdem/log.h>

static PetscBool empty = PETSC_FALSE; /* -test_empty: no particles anywhere */
static PetscBool walls = PETSC_FALSE; /* -test_walls: kinds by thirds of the ids */

/* check_io.py's Kind() */
static PetscInt Kind(PetscInt64 id, PetscInt64 nglob)
{
  if (!walls) return (PetscInt)(id % 3);
  return 3 * id < nglob ? 0 : 3 * id < 2 * nglob ? 1 : 2;
}

static PetscInt LocalCount(PetscMPIInt rank, PetscMPIInt size)
{
  if (empty) return 0;
  return (size >= 3 && rank == 1) ? 0 : 10 * (PetscInt)rank + 3;
}

/* Fill the n particles starting at global index off; reversed: id = N-1-(off+i). */
static void Fill(SphFields *f, PetscInt64 off, PetscInt64 nglob, PetscBool reversed, PetscReal t, PetscMPIInt rank)
{
  for (PetscInt i = 0; i < f->n; i++) {
    const PetscInt64 id = reversed ? nglob - 1 - (off + i) : off + i;
    const PetscReal  d  = (PetscReal)id;

    f->id[i]        = id;
    f->x[3 * i + 0] = 1e-3 * d;
    f->x[3 * i + 1] = 2e-3 * d;
    f->x[3 * i + 2] = 3e-3 * d;
    f->v[3 * i + 0] = d + 0.5;
    f->v[3 * i + 1] = -d;
    f->v[3 * i + 2] = 0.25 * d;
    f->rho[i]       = 1000 + d;
    f->m[i]         = 1e-3 * (1 + d);
    f->kind[i]      = Kind(id, nglob);
    f->rank[i]      = rank;
  }
}

int main(int argc, char **argv)
{
  SphIO          io;
  SphFields      f;
  SphFluid       fl;
  SphDiagnostics d;
  PetscMPIInt    rank, size;
  PetscInt64     off = 0, nglob = 0;
  PetscInt      *rankbuf;
  PetscReal      interval = 0.01;
  PetscBool      none     = PETSC_FALSE, due;
  const char    *dir;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Parallel HDF5/XDMF/CSV output test\n"));
  PetscFunctionBeginUser;
  PetscCall(SphLogRegister());
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  /* the expectations below follow the same options the writer reads */
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-out_interval", &interval, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-out_none", &none, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-test_empty", &empty, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-test_walls", &walls, NULL));

  PetscCall(PetscMemzero(&f, sizeof(f)));
  /* the equation of state the writer takes the pressure from (check_io.py: B = 1e5 Pa, rho0 = 1000,
     gamma = 7), and the constants of the run's attributes (check_io.py RUN) */
  PetscCall(PetscMemzero(&fl, sizeof(fl)));
  fl.active = PETSC_TRUE;
  fl.rho0   = 1000;
  fl.gamma  = 7;
  fl.B      = 1e5;
  fl.dp     = 0.002;
  fl.h      = 0.0025;
  fl.c0     = 26.5;
  fl.ktype  = SPH_KERNEL_CUBIC;
  f.n       = LocalCount(rank, size);
  for (PetscMPIInt r = 0; r < size; r++) {
    if (r < rank) off += LocalCount(r, size);
    nglob += LocalCount(r, size);
  }
  PetscCall(PetscMalloc1(3 * f.n, &f.x));
  PetscCall(PetscMalloc1(3 * f.n, &f.v));
  PetscCall(PetscMalloc1(f.n, &f.rho));
  PetscCall(PetscMalloc1(f.n, &f.m));
  PetscCall(PetscMalloc1(f.n, &f.kind));
  PetscCall(PetscMalloc1(f.n, &f.id));
  PetscCall(PetscMalloc1(f.n, &f.rank));
  rankbuf = f.rank;

  PetscCall(SphIOCreate(PETSC_COMM_WORLD, &io));
  PetscCall(SphIOSetFromOptions(io));
  PetscCall(SphIOSetUp(io, &fl, NULL));
  PetscCall(SphIOView(io, PETSC_VIEWER_STDOUT_WORLD));
  PetscCall(SphIOGetDirectory(io, &dir));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Writing to %s, %" PetscInt64_FMT " particles on %d ranks\n", dir, nglob, size));

  PetscCall(SphIOOutputDue(io, 0, &due));
  PetscCheck(due == !none, PETSC_COMM_SELF, PETSC_ERR_PLIB, "First output due = %d, expected %d", (int)due, (int)!none);
  Fill(&f, off, nglob, PETSC_FALSE, 0, rank);
  PetscCall(SphIOWriteParticles(io, 0, 0, &f, &fl, NULL, NULL));
  if (!none && interval > 0) {
    PetscCall(SphIOOutputDue(io, 0.5 * interval, &due));
    PetscCheck(!due, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Output due before the interval has passed");
    PetscCall(SphIOOutputDue(io, interval * (1 - 1e-12), &due));
    PetscCheck(due, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Output not due within tolerance of the interval");
  }
  if (!none) {
    PetscCall(SphIOOutputDue(io, 0.5, &due));
    PetscCheck(due == (interval > 0), PETSC_COMM_SELF, PETSC_ERR_PLIB, "Output at t = 0.5: due = %d with -out_interval %g", (int)due, (double)interval);
  }
  d.time       = 0;
  d.dt         = 1e-4;
  d.step       = 0;
  d.ekin       = 1.25;
  d.epot       = -2.5;
  d.vmax       = 0.125;
  d.rhomin     = 999.5;
  d.rhomax     = 1000.5;
  d.nparticles = (PetscInt)nglob;
  PetscCall(SphIOWriteDiagnostics(io, &d));

  /* second output: ids permuted, rank array absent */
  Fill(&f, off, nglob, PETSC_TRUE, 0.5, rank);
  f.rank = NULL;
  PetscCall(SphIOWriteParticles(io, 0.5, 10, &f, &fl, NULL, NULL));
  f.rank = rankbuf;
  if (!none && interval > 0) {
    PetscCall(SphIOOutputDue(io, 0.5 + 0.5 * interval, &due));
    PetscCheck(!due, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Next output time not advanced past t = 0.5");
    PetscCall(SphIOOutputDue(io, 0.5 + interval, &due));
    PetscCheck(due, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Output not due one interval after t = 0.5");
  }
  d.time = 0.5;
  d.step = 10;
  d.ekin = 3.0;
  PetscCall(SphIOWriteDiagnostics(io, &d));
  PetscCall(SphIODestroy(&io));
  PetscCheck(!io, PETSC_COMM_SELF, PETSC_ERR_PLIB, "SphIODestroy did not zero the handle");

  PetscCall(PetscFree(f.x));
  PetscCall(PetscFree(f.v));
  PetscCall(PetscFree(f.rho));
  PetscCall(PetscFree(f.m));
  PetscCall(PetscFree(f.kind));
  PetscCall(PetscFree(f.id));
  PetscCall(PetscFree(f.rank));
  PetscCall(PetscFinalize());
  return 0;
}
