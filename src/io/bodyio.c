#include <sphdem/bodyio.h>
#include <sphdem/log.h>
#include <hdf5.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>

static const char *const sph_body_columns = "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,fx,fy,fz,mx,my,mz,cfx,cfy,cfz";
static const char *const sph_body_units   = "s,1,m,m,m,1,1,1,1,m/s,m/s,m/s,rad/s,rad/s,rad/s,N,N,N,N m,N m,N m,N,N,N"; /* per column */

PetscErrorCode SphBodyIOSetUp(SphBodyIO *io, MPI_Comm comm, SphIO out, PetscReal interval, PetscBool active)
{
  int         err = 0;
  const char *dir;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(io, sizeof(*io)));
  io->comm     = comm;
  io->active   = active;
  io->interval = interval;
  io->next     = 0;
  io->out      = out;
  PetscCallMPI(MPI_Comm_rank(comm, &io->rank));
  if (!active) PetscFunctionReturn(0);
  PetscCall(SphIOGetDirectory(out, &dir));
  PetscCall(PetscStrncpy(io->dir, dir, sizeof(io->dir)));
  if (io->rank == 0) {
    char  path[PETSC_MAX_PATH_LEN];
    FILE *fp;
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/bodies.csv", dir));
    fp = fopen(path, "w");
    if (!fp || fprintf(fp, "%s\n", sph_body_columns) < 0) err = fp ? EIO : errno;
    io->csv = fp;
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write %s/bodies.csv: %s", dir, strerror(err));
  PetscFunctionReturn(0);
}

/* One row of bodies.csv (column 1, the body index, as an integer); nonzero if the write failed. */
static int WriteRow(FILE *fp, const double *r)
{
  int bad = fprintf(fp, "%.10g,%d", r[0], (int)r[1]) < 0;
  for (int c = 2; c < SPH_BODYIO_NCOL; c++) bad |= fprintf(fp, ",%.10g", r[c]) < 0;
  bad |= fprintf(fp, "\n") < 0;
  return bad;
}

PetscErrorCode SphBodyIOSetHistory(SphBodyIO *io, PetscInt nrows, const double rows[], PetscReal next)
{
  int err = 0;

  PetscFunctionBeginUser;
  io->next = next;
  if (!io->active || io->rank) PetscFunctionReturn(0);
  if (nrows > io->cap) {
    PetscCall(PetscFree(io->rows));
    io->cap = nrows + 1024;
    PetscCall(PetscMalloc1((size_t)io->cap * SPH_BODYIO_NCOL, &io->rows));
  }
  if (nrows) PetscCall(PetscArraycpy(io->rows, rows, (size_t)nrows * SPH_BODYIO_NCOL));
  io->nrows = nrows;
  /* bodies.csv again from the header and the rows up to the restart (SetUp opened it anew) */
  for (PetscInt r = 0; r < nrows && !err; r++) err = WriteRow((FILE *)io->csv, rows + (size_t)r * SPH_BODYIO_NCOL);
  if (err) io->failed = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodyIOWrite(SphBodyIO *io, PetscReal t, const SphBodies *bs, PetscBool force)
{
  PetscFunctionBeginUser;
  if (!io->active) PetscFunctionReturn(0);
  if (!force && t < io->next * (1 - 1e-12)) PetscFunctionReturn(0);
  if (io->interval > 0) io->next = (PetscFloorReal(t / io->interval + 1e-9) + 1) * io->interval;
  if (io->rank) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_Output, 0, 0, 0, 0));
  if (io->nrows + bs->n > io->cap) {
    double *grown;
    io->cap = PetscMax(2 * io->cap, io->nrows + bs->n + 1024);
    PetscCall(PetscMalloc1((size_t)io->cap * SPH_BODYIO_NCOL, &grown));
    if (io->nrows) PetscCall(PetscArraycpy(grown, io->rows, (size_t)io->nrows * SPH_BODYIO_NCOL));
    PetscCall(PetscFree(io->rows));
    io->rows = grown;
  }
  for (PetscInt k = 0; k < bs->n; k++) {
    const SphBody *b = &bs->b[k];
    double        *r = io->rows + (size_t)io->nrows * SPH_BODYIO_NCOL;
    r[0]             = t;
    r[1]             = (double)k;
    for (int d = 0; d < 3; d++) {
      r[2 + d]  = b->x[d];
      r[9 + d]  = b->v[d];
      r[12 + d] = b->w[d];
      r[15 + d] = bs->Ff[3 * k + d];
      r[18 + d] = bs->Tf[3 * k + d];
      r[21 + d] = bs->Fc[3 * k + d];
    }
    for (int d = 0; d < 4; d++) r[5 + d] = b->q[d];
    io->nrows++;
    if (io->csv && !io->failed) {
      if (WriteRow((FILE *)io->csv, r)) io->failed = PETSC_TRUE;
    }
  }
  PetscCall(PetscLogEventEnd(SPH_Output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* rank 0: bodies.h5 to a temporary name, then renamed, so a reader never sees half a table */
static int WriteH5(SphBodyIO *io)
{
  char    path[PETSC_MAX_PATH_LEN], tmp[PETSC_MAX_PATH_LEN];
  hid_t   fid, space, dset, aspace, atype, attr;
  hsize_t dims[2] = {(hsize_t)io->nrows, SPH_BODYIO_NCOL};
  int     bad     = 0;

  if (snprintf(path, sizeof(path), "%s/bodies.h5", io->dir) >= (int)sizeof(path)) return ENAMETOOLONG;
  if (snprintf(tmp, sizeof(tmp), "%s/bodies.h5.tmp", io->dir) >= (int)sizeof(tmp)) return ENAMETOOLONG;
  if ((fid = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) < 0) return EIO;
  space = H5Screate_simple(2, dims, NULL);
  dset  = H5Dcreate2(fid, "bodies", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (space < 0 || dset < 0) bad = 1;
  if (!bad && io->nrows && H5Dwrite(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, io->rows) < 0) bad = 1;
  aspace = H5Screate(H5S_SCALAR);
  atype  = H5Tcopy(H5T_C_S1);
  H5Tset_size(atype, strlen(sph_body_columns) + 1);
  attr = H5Acreate2(dset, "columns", atype, aspace, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0 || H5Awrite(attr, atype, sph_body_columns) < 0) bad = 1;
  H5Aclose(attr);
  H5Tset_size(atype, strlen(sph_body_units) + 1);
  attr = H5Acreate2(dset, "units", atype, aspace, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0 || H5Awrite(attr, atype, sph_body_units) < 0) bad = 1;
  H5Aclose(attr);
  if (SphIOWriteRunAttributes(io->out, fid) != 0) bad = 1; /* sphdem_version among them */
  H5Tclose(atype);
  H5Sclose(aspace);
  H5Dclose(dset);
  H5Sclose(space);
  if (H5Fclose(fid) < 0) bad = 1;
  if (bad) {
    remove(tmp);
    return EIO;
  }
  if (rename(tmp, path) != 0) return errno;
  return 0;
}

PetscErrorCode SphBodyIOFlush(SphBodyIO *io)
{
  int err = 0;

  PetscFunctionBeginUser;
  if (!io->active) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_Output, 0, 0, 0, 0));
  if (io->rank == 0) {
    if (io->failed || (io->csv && fflush((FILE *)io->csv) != 0)) err = EIO;
    if (!err) err = WriteH5(io);
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, io->comm));
  PetscCall(PetscLogEventEnd(SPH_Output, 0, 0, 0, 0));
  PetscCheck(!err, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot write the body output (bodies.csv, bodies.h5) in %s: %s", io->dir, strerror(err));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodyIODestroy(SphBodyIO *io)
{
  PetscFunctionBeginUser;
  if (io->csv) fclose((FILE *)io->csv);
  io->csv = NULL;
  PetscCall(PetscFree(io->rows));
  io->nrows = io->cap = 0;
  PetscFunctionReturn(0);
}

/* Checkpoint part: the body output's rows so far and its next time (rank 0 holds the rows). */
PetscErrorCode SphBodyIOCheckpointSave(SphBodyIO *io, SphCheckpointFile *cf)
{
  PetscInt64   nrows = cf->rank == 0 ? io->nrows : 0;
  const double next  = io->next;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&nrows, 1, MPIU_INT64, 0, cf->comm));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "body_rows", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, SPH_BODYIO_NCOL, (hsize_t)nrows, 0, cf->rank == 0 ? nrows : 0, cf->rank == 0 ? io->rows : NULL, cf->fname));
  PetscCall(SphH5WriteAttribute(cf->fid, "body_next", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &next, cf->fname));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodyIOCheckpointLoad(SphBodyIO *io, SphCheckpointFile *cf)
{
  hsize_t  nrows;
  PetscInt mine;
  double  *rows, next;

  PetscFunctionBeginUser;
  PetscCall(SphH5DatasetRows(cf->comm, cf->fid, "body_rows", SPH_BODYIO_NCOL, &nrows, cf->fname));
  mine = cf->rank == 0 ? (PetscInt)nrows : 0;
  PetscCall(PetscMalloc1((size_t)mine * SPH_BODYIO_NCOL + 1, &rows));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "body_rows", H5T_NATIVE_DOUBLE, SPH_BODYIO_NCOL, 0, (hsize_t)mine, rows, cf->fname));
  PetscCall(SphH5ReadAttribute(cf->comm, cf->fid, "body_next", H5T_NATIVE_DOUBLE, &next, cf->fname));
  PetscCall(SphBodyIOSetHistory(io, mine, rows, next));
  PetscCall(PetscFree(rows));
  PetscFunctionReturn(0);
}
