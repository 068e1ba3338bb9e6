/* An output field registered from outside the library: what adding a field takes
   (doc/architecture.md) is one table and one SphIOFieldRegister line. The field below, "speed",
   is |v| of every particle; a short run of the tiny tank (tests/scenes/tiny_tank.opts, given on the
   command line) must write it into every particle file, equal to the norm of the file's own
   /velocity row by row (to the files' single precision), 0 for the walls at rest (the file's
   /walls/speed: the field changes from step to step, as far as the writer knows), and list it in
   sphdem.xmf as a scalar attribute of every grid of every step. */
#include <sphdem/app.h>
#include <sphdem/iofield.h>
#include <hdf5.h>
#include <float.h>
#include <stdio.h>
#include <string.h>

static void GetSpeed(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  PetscReal *s = (PetscReal *)buf;
  for (PetscInt i = 0; i < f->n; i++) s[i] = PetscSqrtReal(f->v[3 * i] * f->v[3 * i] + f->v[3 * i + 1] * f->v[3 * i + 1] + f->v[3 * i + 2] * f->v[3 * i + 2]);
  *data = s;
}

static const SphIOFieldOps Speed = {.ncol = 1, .type = SPH_IO_REAL, .units = "m/s", .Get = GetSpeed};

/* Rank 0: the largest |speed - |v|| over the rows of one particle file relative to the largest
   speed, its row count, and the largest |speed| of its walls. */
static PetscErrorCode CheckFile(const char path[], PetscReal *err, hsize_t *rows, PetscReal *wall)
{
  hid_t   fid, ds, sp;
  hsize_t dims[2];
  double *v, *s;

  PetscFunctionBeginUser;
  fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  PetscCheck(fid >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open %s", path);
  PetscCheck(H5Lexists(fid, "speed", H5P_DEFAULT) > 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s has no /speed", path);
  ds = H5Dopen2(fid, "velocity", H5P_DEFAULT);
  sp = H5Dget_space(ds);
  H5Sget_simple_extent_dims(sp, dims, NULL);
  H5Sclose(sp);
  *rows = dims[0];
  PetscCall(PetscMalloc2(3 * dims[0] + 1, &v, dims[0] + 1, &s));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  H5Dclose(ds);
  ds = H5Dopen2(fid, "speed", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s);
  H5Dclose(ds);
  {
    PetscReal smax = 0;
    *err           = 0;
    for (hsize_t i = 0; i < dims[0]; i++) {
      *err = PetscMax(*err, PetscAbsReal(s[i] - PetscSqrtReal(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2])));
      smax = PetscMax(smax, s[i]);
    }
    *err /= PetscMax(smax, PETSC_SMALL);
  }
  PetscCall(PetscFree2(v, s));
  *wall = 0;
  PetscCheck(H5Lexists(fid, "walls", H5P_DEFAULT) > 0 && H5Lexists(fid, "walls/speed", H5P_DEFAULT) > 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s has no /walls/speed", path);
  ds = H5Dopen2(fid, "walls/speed", H5P_DEFAULT);
  sp = H5Dget_space(ds);
  H5Sget_simple_extent_dims(sp, dims, NULL);
  H5Sclose(sp);
  PetscCall(PetscMalloc1(dims[0] + 1, &s));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s);
  H5Dclose(ds);
  for (hsize_t i = 0; i < dims[0]; i++) *wall = PetscMax(*wall, PetscAbsReal(s[i]));
  PetscCall(PetscFree(s));
  H5Fclose(fid);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  SphSim      sim;
  const char *dir;
  PetscMPIInt rank;
  PetscInt    nfile = 0;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(SphIOFieldRegister("speed", &Speed)); /* the one line that adds the field */
  PetscCall(SphSimCreate(PETSC_COMM_WORLD, &sim));
  PetscCall(SphSimSetUp(&sim));
  PetscCall(SphSimRun(&sim));
  PetscCall(SphIOGetDirectory(sim.io, &dir));
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    char  path[PETSC_MAX_PATH_LEN], line[1024];
    FILE *fp;
    int   nattr = 0, ngrid = 0, nstep = 0;
    for (;; nfile++) {
      PetscReal err, wall;
      hsize_t   rows;
      PetscBool exists;
      PetscCall(PetscSNPrintf(path, sizeof(path), "%s/particles_%05" PetscInt_FMT ".h5", dir, nfile));
      PetscCall(PetscTestFile(path, 'r', &exists));
      if (!exists) break;
      PetscCall(CheckFile(path, &err, &rows, &wall));
      /* the speed and the velocity components each rounded to float32 */
      PetscCheck(err <= 4 * FLT_EPSILON, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: /speed differs from |/velocity| by %g of the largest speed", path, (double)err);
      PetscCheck(wall == 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: /walls/speed up to %g m/s: the walls are at rest", path, (double)wall);
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %s: /speed of %llu particles = |velocity| to %.1e of the largest, /walls/speed 0\n", path, (unsigned long long)rows, (double)err));
    }
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/sphdem.xmf", dir));
    fp = fopen(path, "r");
    PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open %s", path);
    while (fgets(line, sizeof(line), fp)) {
      if (strstr(line, "<Attribute Name=\"speed\" AttributeType=\"Scalar\"")) nattr++;
      if (strstr(line, "GridType=\"Uniform\"")) ngrid++;
      if (strstr(line, "<Time ")) nstep++;
    }
    fclose(fp);
    PetscCheck(nfile > 1 && nstep == nfile && nattr == ngrid && ngrid == 2 * nfile, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%" PetscInt_FMT " particle files, %d steps in sphdem.xmf, %d grids (two per step), %d with the speed attribute", nfile, nstep,
               ngrid, nattr);
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "output field plug-in: %" PetscInt_FMT " files and the %d grids of the %d XDMF steps hold speed: OK\n", nfile, nattr, nstep));
  }
  PetscCall(SphSimDestroy(&sim));
  PetscCall(PetscFinalize());
  return 0;
}
