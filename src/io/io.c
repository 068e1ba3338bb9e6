/* Output: collective parallel-HDF5 particle files, an XDMF 3 index over them, and the diagnostics
   CSV. Only rank 0 touches the file system outside HDF5; its outcome is broadcast so that a
   failure is reported on every rank instead of leaving the others waiting in the next collective. */
#define _POSIX_C_SOURCE 200809L /* mkdir, stat under -std=c11 */
#include <sphdem/io.h>
#include <sphdem/iofield.h>
#include <sphdem/options.h>
#include <sphdem/log.h>
#include <sphdem/h5util.h>
#include <sphdem/version.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#if !defined(PETSC_USE_REAL_DOUBLE)
#error "sphdem io writes PetscReal as float64 without conversion; build PETSc with double precision"
#endif

#define SPH_IO_NAME_LEN 32 /* "particles_NNNNN.h5" and room to spare */

typedef struct {
  PetscReal  time;
  PetscInt64 n; /* global particle count */
  char       file[SPH_IO_NAME_LEN];
  PetscInt   fields; /* the registered fields the file holds: bit k for field k (iofield.h) */
} SphIOEntry;

struct _n_SphIO {
  MPI_Comm    comm;
  PetscMPIInt rank, size;
  char        dir[PETSC_MAX_PATH_LEN];
  PetscReal   interval; /* s of simulated time; 0: first state and forced writes only */
  PetscReal   next;     /* next output time, valid once nout > 0 */
  PetscBool   none, setup;
  FILE       *csv; /* rank 0 only */
  PetscInt    nout, maxout;
  SphIOEntry *out;      /* every written step, for rewriting the XDMF index */
  PetscReal  *buf;      /* scratch of three values per particle, grown on demand: a field's values (iofield.h) */
  PetscInt    buf_size; /* entries */
  PetscBool   restart;  /* SphIOSetHistory: continue a run from time t_restart */
  PetscReal   t_restart;
};

PetscErrorCode SphIOCreate(MPI_Comm comm, SphIO *io)
{
  SphIO s;

  PetscFunctionBeginUser;
  PetscCheck(io, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Null pointer argument io");
  PetscCall(PetscNew(&s));
  s->comm = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &s->rank));
  PetscCallMPI(MPI_Comm_size(comm, &s->size));
  PetscCall(PetscStrncpy(s->dir, "output", sizeof(s->dir)));
  s->interval = 0.01;
  s->none     = PETSC_FALSE;
  *io         = s;
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOSetFromOptions(SphIO io)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(io->comm, NULL, "Output options", NULL);
  PetscCall(PetscOptionsString("-out_dir", "Output directory, created if missing (default output)", "SphIOSetFromOptions", io->dir, io->dir, sizeof(io->dir), NULL));
  PetscCall(PetscOptionsReal("-out_interval", "Simulated time between particle outputs [s] (default 0.01; 0: the first and the last state only)", "SphIOSetFromOptions", io->interval, &io->interval, NULL));
  PetscCall(SphOptionsCheckBool(io->comm, "-out_none"));
  PetscCall(PetscOptionsBool("-out_none", "Write no output at all: no directory, HDF5, XDMF or CSV (default false)", "SphIOSetFromOptions", io->none, &io->none, NULL));
  PetscOptionsEnd();
  PetscCheck(io->interval >= 0, io->comm, PETSC_ERR_ARG_OUTOFRANGE, "-out_interval must be >= 0 (got %g)", (double)io->interval);
  PetscCheck(io->dir[0], io->comm, PETSC_ERR_ARG_WRONG, "-out_dir must not be empty");
  PetscFunctionReturn(0);
}

/* mkdir -p; returns 0 or an errno value. Rank 0 only, so no PETSc error handling inside. */
static int MkdirP(const char *dir)
{
  char        path[PETSC_MAX_PATH_LEN];
  size_t      len = strlen(dir);
  struct stat st;

  if (len >= sizeof(path)) return ENAMETOOLONG;
  memcpy(path, dir, len + 1);
  for (size_t i = 1; i <= len; i++) {
    if (path[i] != '/' && path[i] != '\0') continue;
    if (path[i - 1] == '/') continue; /* repeated or trailing slash */
    path[i] = '\0';
    if (mkdir(path, 0777) != 0 && errno != EEXIST) return errno;
    path[i] = (i == len) ? '\0' : '/';
  }
  /* EEXIST also covers a regular file of that name */
  if (stat(dir, &st) != 0) return errno;
  if (!S_ISDIR(st.st_mode)) return ENOTDIR;
  return 0;
}

/* A restart continues D/diagnostics.csv: keep its header and the rows up to time t (a run restarted
   from an earlier checkpoint drops the rows after it); no file yet: a new one with the header.
   Returns 0 or an errno. */
static int TruncateDiagnostics(const char *path, PetscReal t)
{
  FILE  *fp   = fopen(path, "r");
  char **keep = NULL, line[1024];
  size_t n = 0, cap = 0;
  int    err = 0;

  if (!fp) {
    if (errno != ENOENT) return errno;
    fp = fopen(path, "w");
    if (!fp) return errno;
    if (fprintf(fp, "time,dt,step,ekin,epot,vmax,rhomin,rhomax,nparticles\n") < 0) err = EIO;
    if (fclose(fp) != 0 && !err) err = errno;
    return err;
  }
  while (fgets(line, sizeof(line), fp)) {
    const int header = n == 0;
    if (!header && !(strtod(line, NULL) <= t * (1 + 1e-12) + 1e-300)) break;
    if (n == cap) {
      char **g = (char **)realloc(keep, (cap = 2 * cap + 64) * sizeof(char *));
      if (!g) {
        err = ENOMEM;
        break;
      }
      keep = g;
    }
    if (!(keep[n] = strdup(line))) {
      err = ENOMEM;
      break;
    }
    n++;
  }
  fclose(fp);
  if (!err) {
    fp = fopen(path, "w");
    if (!fp) err = errno;
    for (size_t i = 0; fp && i < n && !err; i++)
      if (fputs(keep[i], fp) < 0) err = EIO;
    if (fp && fclose(fp) != 0 && !err) err = errno;
  }
  for (size_t i = 0; i < n; i++) free(keep[i]);
  free(keep);
  return err;
}

PetscErrorCode SphIOGetHistory(SphIO io, PetscInt *n, PetscReal **t, PetscInt64 **np, PetscInt **fields, PetscReal *next)
{
  PetscFunctionBeginUser;
  *n    = io->nout;
  *next = io->next;
  PetscCall(PetscMalloc3(io->nout + 1, t, io->nout + 1, np, io->nout + 1, fields));
  for (PetscInt k = 0; k < io->nout; k++) {
    (*t)[k]      = io->out[k].time;
    (*np)[k]     = io->out[k].n;
    (*fields)[k] = io->out[k].fields;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOSetHistory(SphIO io, PetscInt n, const PetscReal t[], const PetscInt64 np[], const PetscInt fields[], PetscReal next, PetscReal t_restart)
{
  PetscFunctionBeginUser;
  PetscCheck(!io->setup, io->comm, PETSC_ERR_ORDER, "Call SphIOSetHistory() before SphIOSetUp()");
  PetscCheck(n >= 0, io->comm, PETSC_ERR_ARG_OUTOFRANGE, "Negative number of written steps %" PetscInt_FMT, n);
  PetscCall(PetscFree(io->out));
  io->maxout = n + 64;
  PetscCall(PetscMalloc1(io->maxout, &io->out));
  for (PetscInt k = 0; k < n; k++) {
    io->out[k].time   = t[k];
    io->out[k].n      = np[k];
    io->out[k].fields = fields[k];
    PetscCall(PetscSNPrintf(io->out[k].file, sizeof(io->out[k].file), "particles_%05" PetscInt_FMT ".h5", k));
  }
  io->nout      = n;
  io->next      = next;
  io->restart   = PETSC_TRUE;
  io->t_restart = t_restart;
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOSetUp(SphIO io)
{
  int  status[2] = {0, 0}; /* stage that failed (1 mkdir, 2 csv), errno */
  char path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  if (io->setup) PetscFunctionReturn(0);
  io->setup = PETSC_TRUE;
  if (io->none) PetscFunctionReturn(0);
  if (io->rank == 0) {
    int err = MkdirP(io->dir);

    if (err) {
      status[0] = 1;
      status[1] = err;
    } else {
      PetscCall(PetscSNPrintf(path, sizeof(path), "%s/diagnostics.csv", io->dir));
      if (io->restart) status[1] = TruncateDiagnostics(path, io->t_restart);
      if (status[1]) status[0] = 2;
      else if (io->restart) io->csv = fopen(path, "a");
      else io->csv = fopen(path, "w");
      if (!status[0] && !io->csv) {
        status[0] = 2;
        status[1] = errno;
      } else if ((!io->restart && fprintf(io->csv, "time,dt,step,ekin,epot,vmax,rhomin,rhomax,nparticles\n") < 0) || fflush(io->csv) != 0) {
        status[0] = 2;
        status[1] = errno;
      }
    }
  }
  PetscCallMPI(MPI_Bcast(status, 2, MPI_INT, 0, io->comm));
  PetscCheck(status[0] != 1, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot create output directory %s: %s", io->dir, strerror(status[1]));
  PetscCheck(status[0] != 2, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write %s/diagnostics.csv in output directory %s: %s", io->dir, io->dir, strerror(status[1]));
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOView(SphIO io, PetscViewer viewer)
{
  PetscBool iascii;

  PetscFunctionBeginUser;
  if (!viewer) viewer = PETSC_VIEWER_STDOUT_(io->comm);
  PetscCall(PetscObjectTypeCompare((PetscObject)viewer, PETSCVIEWERASCII, &iascii));
  if (!iascii) PetscFunctionReturn(0);
  PetscCall(PetscViewerASCIIPrintf(viewer, "Output:\n"));
  PetscCall(PetscViewerASCIIPushTab(viewer));
  if (io->none) {
    PetscCall(PetscViewerASCIIPrintf(viewer, "none (-out_none)\n"));
  } else {
    PetscCall(PetscViewerASCIIPrintf(viewer, "directory: %s\n", io->dir));
    if (io->interval > 0) PetscCall(PetscViewerASCIIPrintf(viewer, "interval: %g s\n", (double)io->interval));
    else PetscCall(PetscViewerASCIIPrintf(viewer, "interval: 0 (first state and forced writes only)\n"));
    PetscCall(PetscViewerASCIIPrintf(viewer, "files: particles_NNNNN.h5 (parallel HDF5), sphdem.xmf (XDMF 3), diagnostics.csv\n"));
    PetscCall(PetscViewerASCIIPrintf(viewer, "written so far: %" PetscInt_FMT "\n", io->nout));
  }
  PetscCall(PetscViewerASCIIPopTab(viewer));
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOOutputDue(SphIO io, PetscReal t, PetscBool *due)
{
  PetscFunctionBeginUser;
  PetscCheck(due, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Null pointer argument due");
  if (io->none) *due = PETSC_FALSE;
  else if (io->nout == 0) *due = PETSC_TRUE; /* the first state is always written */
  else *due = (io->interval > 0 && t >= io->next - 1e-9 * io->interval) ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(0);
}

static void XdmfItem(FILE *fp, const char *file, const char *dset, PetscInt64 n, int ncol, const char *ntype, int prec)
{
  if (ncol > 1) fprintf(fp, "          <DataItem Dimensions=\"%" PetscInt64_FMT " %d\" NumberType=\"%s\" Precision=\"%d\" Format=\"HDF\">%s:/%s</DataItem>\n", n, ncol, ntype, prec, file, dset);
  else fprintf(fp, "          <DataItem Dimensions=\"%" PetscInt64_FMT "\" NumberType=\"%s\" Precision=\"%d\" Format=\"HDF\">%s:/%s</DataItem>\n", n, ntype, prec, file, dset);
}

/* The topology's connectivity dataset (point i is vertex cell i): int32 while the count fits, so
   that it costs 4 bytes per particle. */
static int ConnectivityPrecision(PetscInt64 n)
{
  return n <= INT32_MAX ? 4 : 8;
}

static void XdmfAttribute(FILE *fp, const SphIOEntry *e, const char *name, const char *atype, int ncol, const char *ntype, int prec)
{
  fprintf(fp, "        <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n", name, atype);
  XdmfItem(fp, e->file, name, e->n, ncol, ntype, prec);
  fprintf(fp, "        </Attribute>\n");
}

/* Rewrite D/sphdem.xmf from the list of written steps (rank 0). Written to a temporary name and
   renamed, so a reader (or a crash) never sees a half-written index. Returns 0 or an errno. */
static int WriteXdmf(SphIO io, PetscInt nfield, const SphIOFieldOps *const *field)
{
  char  path[PETSC_MAX_PATH_LEN], tmp[PETSC_MAX_PATH_LEN];
  FILE *fp;
  int   bad;

  if (snprintf(path, sizeof(path), "%s/sphdem.xmf", io->dir) >= (int)sizeof(path)) return ENAMETOOLONG;
  if (snprintf(tmp, sizeof(tmp), "%s/sphdem.xmf.tmp", io->dir) >= (int)sizeof(tmp)) return ENAMETOOLONG;
  if (!(fp = fopen(tmp, "w"))) return errno;
  fprintf(fp, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n  <Domain>\n");
  fprintf(fp, "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  for (PetscInt k = 0; k < io->nout; k++) {
    const SphIOEntry *e = &io->out[k];

    fprintf(fp, "      <Grid Name=\"step_%05" PetscInt_FMT "\" GridType=\"Uniform\">\n", k);
    fprintf(fp, "        <Time Value=\"%.17g\"/>\n", (double)e->time);
    /* explicit connectivity: without it the Xdmf3 readers (ParaView's default) and meshio build no cells */
    fprintf(fp, "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%" PetscInt64_FMT "\" NodesPerElement=\"1\">\n", e->n);
    XdmfItem(fp, e->file, "connectivity", e->n, 1, "Int", ConnectivityPrecision(e->n));
    fprintf(fp, "        </Topology>\n");
    fprintf(fp, "        <Geometry GeometryType=\"XYZ\">\n");
    XdmfItem(fp, e->file, "position", e->n, 3, "Float", 8);
    fprintf(fp, "        </Geometry>\n");
    for (PetscInt q = 0; q < nfield; q++) {
      static const char *const ntype[] = {"Float", "Int", "Int"};
      static const int         prec[]  = {8, 4, 8};
      if (e->fields & ((PetscInt)1 << q)) XdmfAttribute(fp, e, field[q]->name, field[q]->ncol == 3 ? "Vector" : "Scalar", field[q]->ncol, ntype[field[q]->type], prec[field[q]->type]);
    }
    fprintf(fp, "      </Grid>\n");
  }
  fprintf(fp, "    </Grid>\n  </Domain>\n</Xdmf>\n");
  bad = ferror(fp);
  if (fclose(fp) != 0 || bad) {
    int err = bad ? EIO : errno;

    remove(tmp);
    return err;
  }
  if (rename(tmp, path) != 0) return errno;
  return 0;
}

PetscErrorCode SphIOWriteParticles(SphIO io, PetscReal t, PetscInt step, const SphFields *f, const SphFluid *fl, const SphBoundary *bd, const SphBodies *bs)
{
  char        fname[PETSC_MAX_PATH_LEN];
  SphIOEntry *e;
  PetscInt64  nloc, off = 0, nglob;
  hid_t       fapl, fid, dxpl;
  int         xerr;
  PetscInt    nfield;

  const SphIOFieldOps *const *field;
  SphIOFieldContext           fctx;

  PetscFunctionBeginUser;
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Null pointer argument f");
  if (io->none) PetscFunctionReturn(0);
  PetscCheck(io->setup, io->comm, PETSC_ERR_ORDER, "Call SphIOSetUp() before SphIOWriteParticles()");
  PetscCheck(f->n >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Negative particle count %" PetscInt_FMT, f->n);
  PetscCheck(f->n == 0 || (f->x && f->v && f->rho && f->m && f->kind && f->id), PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "SphFields is missing a field written to HDF5");
  PetscCall(PetscLogEventBegin(SPH_Output, 0, 0, 0, 0));

  nloc = f->n;
  PetscCallMPI(MPI_Exscan(&nloc, &off, 1, MPIU_INT64, MPI_SUM, io->comm));
  if (io->rank == 0) off = 0; /* MPI_Exscan leaves rank 0's result undefined */
  PetscCallMPI(MPI_Allreduce(&nloc, &nglob, 1, MPIU_INT64, MPI_SUM, io->comm));

  if (io->nout == io->maxout) { /* grow the step list geometrically */
    SphIOEntry *grown;

    io->maxout = io->maxout ? 2 * io->maxout : 64;
    PetscCall(PetscMalloc1(io->maxout, &grown));
    if (io->nout) PetscCall(PetscArraycpy(grown, io->out, io->nout));
    PetscCall(PetscFree(io->out));
    io->out = grown;
  }
  e       = &io->out[io->nout];
  e->time = t;
  e->n    = nglob;
  PetscCall(SphIOFieldList(&nfield, &field));
  fctx.fluid    = fl;
  fctx.boundary = bd;
  fctx.bodies   = bs;
  fctx.rank     = io->rank;
  e->fields     = 0;
  for (PetscInt q = 0; q < nfield; q++)
    if (!field[q]->Present || field[q]->Present(f, &fctx)) e->fields |= (PetscInt)1 << q;
  PetscCall(PetscSNPrintf(e->file, sizeof(e->file), "particles_%05" PetscInt_FMT ".h5", io->nout));
  PetscCall(PetscSNPrintf(fname, sizeof(fname), "%s/%s", io->dir, e->file));

  if (3 * f->n > io->buf_size) {
    PetscCall(PetscFree(io->buf));
    PetscCall(PetscMalloc1(3 * f->n, &io->buf));
    io->buf_size = 3 * f->n;
  }

  SphH5Call(fapl = H5Pcreate(H5P_FILE_ACCESS), fname);
  SphH5Call(H5Pset_fapl_mpio(fapl, io->comm, MPI_INFO_NULL), fname);
  SphH5Call(H5Pset_coll_metadata_write(fapl, 1), fname);
  SphH5Call(fid = H5Fcreate(fname, H5F_ACC_TRUNC, H5P_DEFAULT, fapl), fname);
  SphH5Call(H5Pclose(fapl), fname);
  SphH5Call(dxpl = H5Pcreate(H5P_DATASET_XFER), fname);
  SphH5Call(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE), fname);

  {
    const hsize_t N = (hsize_t)nglob, o = (hsize_t)off, n = (hsize_t)f->n;
    const hid_t   F64 = H5T_IEEE_F64LE, D = H5T_NATIVE_DOUBLE;
    const int64_t step64 = step;
    const double  time64 = t;

    PetscCall(SphH5WriteDataset(fid, dxpl, "position", F64, D, 3, N, o, n, f->x, fname));
    if (ConnectivityPrecision(nglob) == 4) { /* this rank's rows: off, ..., off + n - 1 */
      int32_t *c = (int32_t *)io->buf;
      for (PetscInt i = 0; i < f->n; i++) c[i] = (int32_t)(off + i);
      PetscCall(SphH5WriteDataset(fid, dxpl, "connectivity", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, N, o, n, c, fname));
    } else {
      int64_t *c = (int64_t *)io->buf;
      for (PetscInt i = 0; i < f->n; i++) c[i] = off + i;
      PetscCall(SphH5WriteDataset(fid, dxpl, "connectivity", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, N, o, n, c, fname));
    }
    for (PetscInt q = 0; q < nfield; q++) {
      const SphIOFieldType ty   = field[q]->type;
      const void          *data = NULL;
      if (!(e->fields & ((PetscInt)1 << q))) continue;
      field[q]->Get(f, &fctx, io->buf, &data);
      PetscCall(SphH5WriteDataset(fid, dxpl, field[q]->name,
                                  ty == SPH_IO_F64   ? F64
                                  : ty == SPH_IO_I32 ? H5T_STD_I32LE
                                                     : H5T_STD_I64LE,
                                  ty == SPH_IO_F64   ? D
                                  : ty == SPH_IO_I32 ? H5T_NATIVE_INT32
                                                     : H5T_NATIVE_INT64,
                                  field[q]->ncol, N, o, n, data, fname));
    }
    PetscCall(SphH5WriteAttribute(fid, "time", F64, D, &time64, fname));
    PetscCall(SphH5WriteStringAttribute(fid, "sphdem_version", SPHDEM_VERSION, fname));
    PetscCall(SphH5WriteAttribute(fid, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step64, fname));
  }
  SphH5Call(H5Pclose(dxpl), fname);
  SphH5Call(H5Fclose(fid), fname);
  io->nout++;

  /* the HDF5 file is complete on disk (H5Fclose is collective) before the index points at it */
  xerr = 0;
  if (io->rank == 0) xerr = WriteXdmf(io, nfield, field);
  PetscCallMPI(MPI_Bcast(&xerr, 1, MPI_INT, 0, io->comm));
  PetscCheck(!xerr, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot write %s/sphdem.xmf: %s", io->dir, strerror(xerr));

  if (io->interval > 0) io->next = (PetscFloorReal(t / io->interval + 1e-9) + 1) * io->interval;
  else io->next = PETSC_MAX_REAL;
  PetscCall(PetscLogEventEnd(SPH_Output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOWriteDiagnostics(SphIO io, const SphDiagnostics *d)
{
  int bad = 0;

  PetscFunctionBeginUser;
  PetscCheck(d, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Null pointer argument d");
  if (io->none || io->rank != 0) PetscFunctionReturn(0);
  PetscCheck(io->csv, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Call SphIOSetUp() before SphIOWriteDiagnostics()");
  PetscCall(PetscLogEventBegin(SPH_Output, 0, 0, 0, 0));
  if (fprintf(io->csv, "%.10e,%.10e,%" PetscInt_FMT ",%.10e,%.10e,%.10e,%.10e,%.10e,%" PetscInt_FMT "\n", (double)d->time, (double)d->dt, d->step, (double)d->ekin, (double)d->epot, (double)d->vmax, (double)d->rhomin, (double)d->rhomax,
              d->nparticles) < 0)
    bad = 1;
  /* flushed every row so that a run that dies still leaves its history */
  if (fflush(io->csv) != 0) bad = 1;
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot write %s/diagnostics.csv: %s", io->dir, strerror(errno));
  PetscCall(PetscLogEventEnd(SPH_Output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOIsOff(SphIO io, PetscBool *none)
{
  PetscFunctionBeginUser;
  *none = io->none;
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOGetDirectory(SphIO io, const char **dir)
{
  PetscFunctionBeginUser;
  PetscCheck(dir, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Null pointer argument dir");
  *dir = io->dir;
  PetscFunctionReturn(0);
}

PetscErrorCode SphIODestroy(SphIO *io)
{
  int  err = 0, cerr = 0;
  char dir[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  if (!io || !*io) PetscFunctionReturn(0);
  if ((*io)->csv && fclose((*io)->csv) != 0) {
    cerr = 1;
    err  = errno;
  }
  PetscCall(PetscStrncpy(dir, (*io)->dir, sizeof(dir)));
  PetscCall(PetscFree((*io)->out));
  PetscCall(PetscFree((*io)->buf));
  PetscCall(PetscFree(*io));
  /* reported after freeing so that a full disk does not also leak */
  PetscCheck(!cerr, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot close %s/diagnostics.csv: %s", dir, strerror(err));
  PetscFunctionReturn(0);
}

/* Checkpoint part: what the particle output has written (times, counts, fields) and its next
   time, so that a restart continues the series. */
PetscErrorCode SphIOCheckpointSave(SphIO io, SphCheckpointFile *cf)
{
  PetscInt       nout, *hb;
  PetscReal     *tt, next;
  PetscInt64    *np;
  int32_t       *hb32;
  double         next64;
  const PetscInt mine = cf->rank == 0 ? 1 : 0;

  PetscFunctionBeginUser;
  PetscCall(SphIOGetHistory(io, &nout, &tt, &np, &hb, &next));
  PetscCall(PetscMalloc1(nout + 1, &hb32));
  for (PetscInt k = 0; k < nout; k++) hb32[k] = (int32_t)hb[k];
  next64 = next;
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, (hsize_t)nout, 0, mine * nout, tt, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_n", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, (hsize_t)nout, 0, mine * nout, np, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_fields", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, (hsize_t)nout, 0, mine * nout, hb32, cf->fname));
  PetscCall(SphH5WriteAttribute(cf->fid, "out_next", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &next64, cf->fname));
  PetscCall(PetscFree(hb32));
  PetscCall(PetscFree3(tt, np, hb));
  PetscFunctionReturn(0);
}

/* Load before SphIOSetUp: the files after the checkpoint's time are dropped from the series. */
PetscErrorCode SphIOCheckpointLoad(SphIO io, SphCheckpointFile *cf)
{
  hsize_t     nout;
  PetscReal  *tt;
  PetscInt64 *np;
  int32_t    *hb32;
  PetscInt   *hb;
  double      next, t;

  PetscFunctionBeginUser;
  PetscCall(SphH5ReadAttribute(cf->fid, "time", H5T_NATIVE_DOUBLE, &t, cf->fname));
  PetscCall(SphH5DatasetRows(cf->fid, "out_time", 1, &nout, cf->fname));
  PetscCall(PetscMalloc4(nout + 1, &tt, nout + 1, &np, nout + 1, &hb32, nout + 1, &hb));
  PetscCall(SphH5ReadDataset(cf->fid, cf->dxpl, "out_time", H5T_NATIVE_DOUBLE, 1, 0, nout, tt, cf->fname));
  PetscCall(SphH5ReadDataset(cf->fid, cf->dxpl, "out_n", H5T_NATIVE_INT64, 1, 0, nout, np, cf->fname));
  PetscCall(SphH5ReadDataset(cf->fid, cf->dxpl, "out_fields", H5T_NATIVE_INT32, 1, 0, nout, hb32, cf->fname));
  PetscCall(SphH5ReadAttribute(cf->fid, "out_next", H5T_NATIVE_DOUBLE, &next, cf->fname));
  for (hsize_t k = 0; k < nout; k++) hb[k] = hb32[k];
  PetscCall(SphIOSetHistory(io, (PetscInt)nout, tt, np, hb, next, t));
  PetscCall(PetscFree4(tt, np, hb32, hb));
  PetscFunctionReturn(0);
}
