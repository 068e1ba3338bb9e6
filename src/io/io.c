/* Output: collective parallel-HDF5 particle files, the walls file, an XDMF 3 index over them, and
   the diagnostics CSV. Only rank 0 touches the file system outside HDF5; its outcome is broadcast
   so that a failure is reported on every rank instead of leaving the others waiting in the next
   collective. */
#define _POSIX_C_SOURCE 200809L /* mkdir, stat under -std=c11 */
#include <sphdem/io.h>
#include <sphdem/iofield.h>
#include <sphdem/options.h>
#include <sphdem/log.h>
#include <sphdem/h5util.h>
#include <sphdem/version.h>
#include <petscsf.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#if !defined(PETSC_USE_REAL_DOUBLE)
#error "sphdem io converts PetscReal as a double; build PETSc with double precision"
#endif

#define SPH_IO_NAME_LEN 32              /* "particles_NNNNN.h5" and room to spare */
#define SPH_IO_WALLS    "walls.h5"      /* the fixed boundary particles' constant part */
#define SPH_IO_OPTS_MAX (32 * 1024 - 1) /* longest options attribute: HDF5's compact attributes end at 64 KiB */

typedef struct {
  PetscReal  time;
  PetscInt64 n;     /* global particle count of the file's own datasets */
  PetscInt64 nwall; /* fixed boundary particles written apart (walls.h5, the file's /walls); 0: none */
  char       file[SPH_IO_NAME_LEN];
  PetscInt   fields; /* the registered fields the file holds: bit k for field k (iofield.h) */
  PetscInt   prec;   /* bytes of its reals: 4 or 8 */
} SphIOEntry;

/* What every output file records about the run (SphIOWriteRunAttributes). */
typedef struct {
  PetscBool fluid, water; /* fl was given; the scene has water */
  double    dp, h, rho0, c0;
  char      kernel[32], walls[64], bodies[64], scheme[16];
  PetscBool boundary; /* bd was given */
  char     *options;  /* the options database as one string, rank 0's */
} SphIORun;

struct _n_SphIO {
  MPI_Comm    comm;
  PetscMPIInt rank, size;
  char        dir[PETSC_MAX_PATH_LEN];
  PetscReal   interval; /* s of simulated time; 0: first state and forced writes only */
  PetscReal   next;     /* next output time, valid once nout > 0 */
  PetscBool   none, setup;
  FILE       *csv; /* rank 0 only */
  PetscInt    nout, maxout;
  SphIOEntry *out;              /* every written step, for rewriting the XDMF index */
  PetscReal  *buf;              /* scratch of three values per particle, grown on demand: a field's values (iofield.h) */
  PetscInt    buf_size;         /* entries */
  void       *pk, *wb;          /* rows packed for writing (converted to the precision), the walls' rows of this rank's block */
  size_t      pk_size, wb_size; /* bytes */
  PetscBool   restart;          /* SphIOSetHistory: continue a run from time t_restart */
  PetscReal   t_restart;
  PetscInt    prec;           /* -out_precision: bytes of the reals written, 4 or 8 */
  PetscInt    compress;       /* -out_compress: deflate level, 0 for none */
  PetscInt    walls;          /* fixed boundary particles: -1 not seen yet, 0 written with the others, 1 apart (walls.h5) */
  PetscInt64  wall_lo, nwall; /* with walls = 1: their ids, wall_lo .. wall_lo + nwall - 1, walls.h5's rows in order */
  PetscBool   walls_written;  /* walls.h5 written by this run */
  SphIORun    run;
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
  s->prec     = 4;
  s->walls    = -1;
  *io         = s;
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOSetFromOptions(SphIO io)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(io->comm, NULL, "Output options", NULL);
  PetscCall(PetscOptionsString("-out_dir", "Output directory, created if missing (default output)", "SphIOSetFromOptions", io->dir, io->dir, sizeof(io->dir), NULL));
  PetscCall(SphOptionsReal("-out_interval", "Simulated time between particle outputs [s] (default 0.01; 0: the first and the last state only)", "SphIOSetFromOptions", io->interval, &io->interval, NULL));
  PetscCall(SphOptionsCheckBool(io->comm, "-out_none"));
  PetscCall(PetscOptionsBool("-out_none", "Write no output at all: no directory, HDF5, XDMF or CSV (default false)", "SphIOSetFromOptions", io->none, &io->none, NULL));
  {
    static const char *const precisions[] = {"single", "double"};
    PetscInt                 p            = io->prec == 8 ? 1 : 0;
    PetscCall(PetscOptionsEList("-out_precision", "Reals of the particle files and walls.h5: single (float32) or double (float64); checkpoints are always double (default single)", "SphIOSetFromOptions", precisions, 2, precisions[p], &p, NULL));
    io->prec = p ? 8 : 4;
  }
  PetscCall(SphOptionsInt("-out_compress", "Deflate level (with shuffle) of the particle files' and walls.h5's datasets, 0-9 (default 0: none)", "SphIOSetFromOptions", io->compress, &io->compress, NULL));
  PetscOptionsEnd();
  PetscCheck(io->interval >= 0, io->comm, PETSC_ERR_ARG_OUTOFRANGE, "-out_interval must be >= 0 (got %g)", (double)io->interval);
  PetscCheck(io->dir[0], io->comm, PETSC_ERR_ARG_WRONG, "-out_dir must not be empty");
  PetscCheck(io->compress >= 0 && io->compress <= 9, io->comm, PETSC_ERR_ARG_OUTOFRANGE, "-out_compress must be a deflate level in [0, 9] (got %" PetscInt_FMT ")", io->compress);
  if (io->compress > 0) {
    unsigned info = 0;
    /* parallel HDF5 applies filters in collective writes from 1.10.2 on (and needs MPI-3 for it);
       before, it refuses them outright */
#if !H5_VERSION_GE(1, 10, 2) || MPI_VERSION < 3
    SETERRQ(io->comm, PETSC_ERR_SUP, "-out_compress %" PetscInt_FMT ": this HDF5 (%s) cannot write compressed datasets in parallel (HDF5 >= 1.10.2 on MPI-3 can); remove -out_compress", io->compress, H5_VERSION);
#endif
    PetscCheck(H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0 && H5Zget_filter_info(H5Z_FILTER_DEFLATE, &info) >= 0 && (info & H5Z_FILTER_CONFIG_ENCODE_ENABLED), io->comm, PETSC_ERR_SUP,
               "-out_compress %" PetscInt_FMT ": this HDF5 (%s) has no deflate (zlib) encoder; remove -out_compress", io->compress, H5_VERSION);
  }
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

PetscErrorCode SphIOGetHistory(SphIO io, PetscInt *n, PetscReal **t, PetscInt64 **np, PetscInt **fields, PetscInt **prec, PetscInt64 **nwall, PetscReal *next)
{
  PetscFunctionBeginUser;
  *n    = io->nout;
  *next = io->next;
  PetscCall(PetscMalloc5(io->nout + 1, t, io->nout + 1, np, io->nout + 1, fields, io->nout + 1, prec, io->nout + 1, nwall));
  for (PetscInt k = 0; k < io->nout; k++) {
    (*t)[k]      = io->out[k].time;
    (*np)[k]     = io->out[k].n;
    (*fields)[k] = io->out[k].fields;
    (*prec)[k]   = io->out[k].prec;
    (*nwall)[k]  = io->out[k].nwall;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOSetHistory(SphIO io, PetscInt n, const PetscReal t[], const PetscInt64 np[], const PetscInt fields[], const PetscInt prec[], const PetscInt64 nwall[], PetscReal next, PetscReal t_restart)
{
  PetscFunctionBeginUser;
  PetscCheck(!io->setup, io->comm, PETSC_ERR_ORDER, "Call SphIOSetHistory() before SphIOSetUp()");
  PetscCheck(n >= 0, io->comm, PETSC_ERR_ARG_OUTOFRANGE, "Negative number of written steps %" PetscInt_FMT, n);
  PetscCall(PetscFree(io->out));
  io->maxout = n + 64;
  PetscCall(PetscMalloc1(io->maxout, &io->out));
  for (PetscInt k = 0; k < n; k++) {
    PetscCheck(prec[k] == 4 || prec[k] == 8, io->comm, PETSC_ERR_ARG_OUTOFRANGE, "Output step %" PetscInt_FMT ": %" PetscInt_FMT "-byte reals, expected 4 or 8", k, prec[k]);
    io->out[k].time   = t[k];
    io->out[k].n      = np[k];
    io->out[k].fields = fields[k];
    io->out[k].prec   = prec[k];
    io->out[k].nwall  = nwall[k];
    PetscCall(PetscSNPrintf(io->out[k].file, sizeof(io->out[k].file), "particles_%05" PetscInt_FMT ".h5", k));
  }
  io->nout      = n;
  io->next      = next;
  io->restart   = PETSC_TRUE;
  io->t_restart = t_restart;
  PetscFunctionReturn(0);
}

/* The run's attributes from the modules that hold them, and the options database as rank 0 has it
   (the same string on every rank: HDF5 metadata must be). */
static PetscErrorCode SetUpRun(SphIO io, const SphFluid *fl, const SphBoundary *bd)
{
  SphIORun   *r = &io->run;
  char       *all;
  const char *opts;
  size_t      len = 0;

  PetscFunctionBeginUser;
  if (fl) {
    r->fluid = PETSC_TRUE;
    r->water = fl->active;
    r->dp    = fl->dp;
    r->h     = fl->h;
    r->rho0  = fl->rho0;
    r->c0    = fl->c0;
    PetscCall(PetscStrncpy(r->kernel, SphKernelTypes[fl->ktype], sizeof(r->kernel)));
    PetscCall(PetscStrncpy(r->scheme, SphSchemeTypes[fl->scheme], sizeof(r->scheme)));
  }
  if (bd) {
    /* a rule is in force where the scene has water and that boundary */
    const PetscBool water = (PetscBool)(fl && fl->active);
    r->boundary           = PETSC_TRUE;
    PetscCall(PetscStrncpy(r->walls, water && bd->nwall > 0 && bd->walls ? bd->walls->name : "none", sizeof(r->walls)));
    PetscCall(PetscStrncpy(r->bodies, water && bd->nb > 0 && bd->bodies ? bd->bodies->name : "none", sizeof(r->bodies)));
  }
  PetscCall(PetscOptionsGetAll(NULL, &all));
  for (opts = all; *opts == ' ';) opts++;
  if (io->rank == 0) {
    len = strlen(opts);
    while (len > 0 && opts[len - 1] == ' ') len--;
    len = PetscMin(len, (size_t)SPH_IO_OPTS_MAX);
  }
  PetscCallMPI(MPI_Bcast(&len, sizeof(len), MPI_BYTE, 0, io->comm));
  PetscCall(PetscMalloc1(len + 1, &r->options));
  if (io->rank == 0) PetscCall(PetscArraycpy(r->options, opts, len));
  PetscCallMPI(MPI_Bcast(r->options, (PetscMPIInt)len, MPI_CHAR, 0, io->comm));
  r->options[len] = '\0';
  PetscCall(PetscFree(all));
  PetscFunctionReturn(0);
}

static int AttrDouble(hid_t loc, const char *name, double v)
{
  hid_t space = H5Screate(H5S_SCALAR), attr = -1;
  int   bad = space < 0;
  if (!bad) attr = H5Acreate2(loc, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0 || H5Awrite(attr, H5T_NATIVE_DOUBLE, &v) < 0) bad = 1;
  if (attr >= 0) H5Aclose(attr);
  if (space >= 0) H5Sclose(space);
  return bad;
}

static int AttrString(hid_t loc, const char *name, const char *v)
{
  hid_t space = H5Screate(H5S_SCALAR), type = H5Tcopy(H5T_C_S1), attr = -1;
  int   bad = space < 0 || type < 0;
  if (!bad) bad = H5Tset_size(type, strlen(v) + 1) < 0 || H5Tset_strpad(type, H5T_STR_NULLTERM) < 0;
  if (!bad) attr = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0 || H5Awrite(attr, type, v) < 0) bad = 1;
  if (attr >= 0) H5Aclose(attr);
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  return bad;
}

int SphIOWriteRunAttributes(SphIO io, hid_t loc)
{
  const SphIORun *r   = &io->run;
  int             bad = AttrString(loc, "sphdem_version", SPHDEM_VERSION);

  if (r->fluid) {
    bad |= AttrDouble(loc, "dp", r->dp);
    bad |= AttrDouble(loc, "h", r->h);
    bad |= AttrString(loc, "kernel", r->kernel);
    if (r->water) {
      bad |= AttrString(loc, "scheme", r->scheme);
      bad |= AttrDouble(loc, "rho0", r->rho0);
      bad |= AttrDouble(loc, "c0", r->c0);
    }
  }
  if (r->boundary) {
    bad |= AttrString(loc, "boundary_walls", r->walls);
    bad |= AttrString(loc, "boundary_bodies", r->bodies);
  }
  bad |= AttrString(loc, "options", r->options ? r->options : "");
  return bad ? -1 : 0;
}

PetscErrorCode SphIOSetUp(SphIO io, const SphFluid *fl, const SphBoundary *bd)
{
  int  status[2] = {0, 0}; /* stage that failed (1 mkdir, 2 csv), errno */
  char path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  if (io->setup) PetscFunctionReturn(0);
  io->setup = PETSC_TRUE;
  if (io->none) PetscFunctionReturn(0);
  PetscCall(SetUpRun(io, fl, bd));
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
    PetscCall(PetscViewerASCIIPrintf(viewer, "files: particles_NNNNN.h5 (parallel HDF5), walls.h5 (the fixed boundary particles, once), sphdem.xmf (XDMF 3), diagnostics.csv\n"));
    if (io->compress) PetscCall(PetscViewerASCIIPrintf(viewer, "reals: %s, deflate level %" PetscInt_FMT " with shuffle\n", io->prec == 4 ? "single (float32)" : "double (float64)", io->compress));
    else PetscCall(PetscViewerASCIIPrintf(viewer, "reals: %s, uncompressed\n", io->prec == 4 ? "single (float32)" : "double (float64)"));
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

/* One DataItem, indented by ind spaces. */
static void XdmfItem(FILE *fp, int ind, const char *file, const char *dset, PetscInt64 n, int ncol, const char *ntype, int prec)
{
  if (ncol > 1) fprintf(fp, "%*s<DataItem Dimensions=\"%" PetscInt64_FMT " %d\" NumberType=\"%s\" Precision=\"%d\" Format=\"HDF\">%s:/%s</DataItem>\n", ind, "", n, ncol, ntype, prec, file, dset);
  else fprintf(fp, "%*s<DataItem Dimensions=\"%" PetscInt64_FMT "\" NumberType=\"%s\" Precision=\"%d\" Format=\"HDF\">%s:/%s</DataItem>\n", ind, "", n, ntype, prec, file, dset);
}

/* The topology's connectivity dataset (point i is vertex cell i): int32 while the count fits, so
   that it costs 4 bytes per particle. */
static int ConnectivityPrecision(PetscInt64 n)
{
  return n <= INT32_MAX ? 4 : 8;
}

/* Bytes of a field's values as written: reals in the output precision prec, integers as they are. */
static int FieldPrecision(const SphIOFieldOps *q, int prec)
{
  return q->type == SPH_IO_REAL ? prec : q->type == SPH_IO_I32 ? 4 : 8;
}

/* One Uniform grid, indented by ind: n particles with the fields of mask, and its time if time is
   not NULL. Without wfile, the position, the connectivity and every field are datasets of file
   (reals of prec bytes). With wfile (walls.h5, reals of wprec bytes), the walls' grid: position,
   connectivity and the fixed_constant fields from wfile, the others from file's group /walls. */
static void XdmfGrid(FILE *fp, int ind, const char *name, const PetscReal *time, const char *file, const char *wfile, PetscInt64 n, PetscInt mask, int prec, int wprec, PetscInt nfield, const SphIOFieldOps *const *field)
{
  const char *geo   = wfile ? wfile : file;
  const int   gprec = wfile ? wprec : prec;
  char        dset[80];

  fprintf(fp, "%*s<Grid Name=\"%s\" GridType=\"Uniform\">\n", ind, "", name);
  if (time) fprintf(fp, "%*s<Time Value=\"%.17g\"/>\n", ind + 2, "", (double)*time);
  /* explicit connectivity: without it the Xdmf3 readers (ParaView's default) and meshio build no cells */
  fprintf(fp, "%*s<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%" PetscInt64_FMT "\" NodesPerElement=\"1\">\n", ind + 2, "", n);
  XdmfItem(fp, ind + 4, geo, "connectivity", n, 1, "Int", ConnectivityPrecision(n));
  fprintf(fp, "%*s</Topology>\n", ind + 2, "");
  fprintf(fp, "%*s<Geometry GeometryType=\"XYZ\">\n", ind + 2, "");
  XdmfItem(fp, ind + 4, geo, "position", n, 3, "Float", gprec);
  fprintf(fp, "%*s</Geometry>\n", ind + 2, "");
  for (PetscInt q = 0; q < nfield; q++) {
    const SphIOFieldOps *o     = field[q];
    const PetscBool      fixed = (PetscBool)(wfile && o->fixed_constant);
    if (!(mask & ((PetscInt)1 << q))) continue;
    snprintf(dset, sizeof(dset), "%s%s", wfile && !fixed ? "walls/" : "", o->name);
    fprintf(fp, "%*s<Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n", ind + 2, "", o->name, o->ncol == 3 ? "Vector" : "Scalar");
    XdmfItem(fp, ind + 4, fixed ? wfile : file, dset, n, o->ncol, o->type == SPH_IO_REAL ? "Float" : "Int", FieldPrecision(o, fixed ? wprec : prec));
    fprintf(fp, "%*s</Attribute>\n", ind + 2, "");
  }
  fprintf(fp, "%*s</Grid>\n", ind, "");
}

/* Rewrite D/sphdem.xmf from the list of written steps (rank 0). Written to a temporary name and
   renamed, so a reader (or a crash) never sees a half-written index. A step with walls written
   apart is a spatial collection of two grids: the particles of its file, and the walls (walls.h5,
   the reals of this run's precision, and the file's /walls group). Returns 0 or an errno. */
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
    char              name[32];

    snprintf(name, sizeof(name), "step_%05" PetscInt_FMT, k);
    if (e->nwall > 0) {
      fprintf(fp, "      <Grid Name=\"%s\" GridType=\"Collection\" CollectionType=\"Spatial\">\n", name);
      fprintf(fp, "        <Time Value=\"%.17g\"/>\n", (double)e->time);
      XdmfGrid(fp, 8, "particles", NULL, e->file, NULL, e->n, e->fields, (int)e->prec, 0, nfield, field);
      XdmfGrid(fp, 8, "walls", NULL, e->file, SPH_IO_WALLS, e->nwall, e->fields, (int)e->prec, (int)io->prec, nfield, field);
      fprintf(fp, "      </Grid>\n");
    } else XdmfGrid(fp, 6, name, &e->time, e->file, NULL, e->n, e->fields, (int)e->prec, 0, nfield, field);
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
/* Room for need bytes in *buf (grown, never shrunk). */
static PetscErrorCode Reserve(void **buf, size_t *size, size_t need)
{
  PetscFunctionBeginUser;
  if (need <= *size) PetscFunctionReturn(0);
  PetscCall(PetscFree(*buf));
  PetscCall(PetscMalloc(need, buf));
  *size = need;
  PetscFunctionReturn(0);
}

static size_t TypeSize(SphIOFieldType ty)
{
  return ty == SPH_IO_REAL ? sizeof(PetscReal) : ty == SPH_IO_I32 ? 4 : 8;
}

/* Write dataset `name` of loc from this rank's n rows of data (values of type ty, ncol per row):
   rows idx[0], ..., idx[n-1] of data, or its first n rows if idx is NULL, at rows [off, off + n) of
   N. The reals go out in the output precision, converted here (an HDF5 conversion would make the
   write independent, and a compressed dataset can only be written collectively). */
static PetscErrorCode WriteRows(SphIO io, hid_t loc, hid_t dxpl, const char *name, SphIOFieldType ty, int ncol, const void *data, const PetscInt *idx, PetscInt n, PetscInt64 N, PetscInt64 off, const char *units, const char *fname)
{
  const PetscBool single = (PetscBool)(ty == SPH_IO_REAL && io->prec == 4);
  const size_t    es = TypeSize(ty), row = es * (size_t)ncol;
  const void     *out = data;
  hid_t           ftype, mtype;

  PetscFunctionBeginUser;
  if (single) {
    float           *o = NULL;
    const PetscReal *d = (const PetscReal *)data;
    PetscCall(Reserve(&io->pk, &io->pk_size, sizeof(float) * (size_t)ncol * (size_t)n + 1));
    o = (float *)io->pk;
    for (PetscInt r = 0; r < n; r++) {
      const PetscInt i = idx ? idx[r] : r;
      for (int c = 0; c < ncol; c++) o[(size_t)ncol * r + c] = (float)d[(size_t)ncol * i + c];
    }
    out = o;
  } else if (idx) {
    char       *o = NULL;
    const char *d = (const char *)data;
    PetscCall(Reserve(&io->pk, &io->pk_size, row * (size_t)n + 1));
    o = (char *)io->pk;
    for (PetscInt r = 0; r < n; r++) PetscCall(PetscMemcpy(o + row * r, d + row * idx[r], row));
    out = o;
  }
  if (ty == SPH_IO_REAL) {
    ftype = single ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
    mtype = single ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE;
  } else if (ty == SPH_IO_I32) {
    ftype = H5T_STD_I32LE;
    mtype = H5T_NATIVE_INT32;
  } else {
    ftype = H5T_STD_I64LE;
    mtype = H5T_NATIVE_INT64;
  }
  PetscCall(SphH5WriteDatasetFiltered(loc, dxpl, name, ftype, mtype, (hsize_t)ncol, (hsize_t)N, (hsize_t)off, (hsize_t)n, out, (int)io->compress, units, fname));
  PetscFunctionReturn(0);
}

/* The topology's connectivity: rows off .. off + n - 1 of N hold their own row number. */
static PetscErrorCode WriteConnectivity(SphIO io, hid_t loc, hid_t dxpl, PetscInt64 N, PetscInt64 off, PetscInt n, const char *fname)
{
  PetscFunctionBeginUser;
  PetscCall(Reserve(&io->wb, &io->wb_size, 8 * (size_t)n + 8));
  if (ConnectivityPrecision(N) == 4) {
    int32_t *c = (int32_t *)io->wb;
    for (PetscInt i = 0; i < n; i++) c[i] = (int32_t)(off + i);
    PetscCall(WriteRows(io, loc, dxpl, "connectivity", SPH_IO_I32, 1, c, NULL, n, N, off, "1", fname));
  } else {
    int64_t *c = (int64_t *)io->wb;
    for (PetscInt i = 0; i < n; i++) c[i] = off + i;
    PetscCall(WriteRows(io, loc, dxpl, "connectivity", SPH_IO_I64, 1, c, NULL, n, N, off, "1", fname));
  }
  PetscFunctionReturn(0);
}

/* The walls' rows of a field in walls.h5's order, this rank's block of them: the fixed particles'
   values (data, ncol of type ty per particle of f) carried by sf to the rank whose block holds
   their row, into io->wb. */
static PetscErrorCode GatherWalls(SphIO io, PetscSF sf, PetscInt nroot, SphIOFieldType ty, int ncol, const void *data, const void **rows)
{
  MPI_Datatype base = ty == SPH_IO_REAL ? MPIU_REAL : ty == SPH_IO_I32 ? MPI_INT32_T : MPI_INT64_T, unit = base;

  PetscFunctionBeginUser;
  PetscCall(Reserve(&io->wb, &io->wb_size, TypeSize(ty) * (size_t)ncol * (size_t)nroot + 8));
  if (ncol > 1) {
    PetscCallMPI(MPI_Type_contiguous(ncol, base, &unit));
    PetscCallMPI(MPI_Type_commit(&unit));
  }
  PetscCall(PetscSFReduceBegin(sf, unit, data, io->wb, MPI_REPLACE));
  PetscCall(PetscSFReduceEnd(sf, unit, data, io->wb, MPI_REPLACE));
  if (ncol > 1) PetscCallMPI(MPI_Type_free(&unit));
  *rows = io->wb;
  PetscFunctionReturn(0);
}

/* Create fname (collective) for the particle output. */
static PetscErrorCode CreateFile(SphIO io, const char *fname, hid_t *fid, hid_t *dxpl)
{
  hid_t fapl;

  PetscFunctionBeginUser;
  SphH5Call(fapl = H5Pcreate(H5P_FILE_ACCESS), fname);
  SphH5Call(H5Pset_fapl_mpio(fapl, io->comm, MPI_INFO_NULL), fname);
  SphH5Call(H5Pset_coll_metadata_write(fapl, 1), fname);
#if H5_VERSION_GE(1, 10, 2)
  /* compressed: the 1.10 file format, whose chunk indexes of a small dataset take a few bytes
     instead of a B-tree node of some 2 KiB each (a compressed particle file 2.5 times smaller) */
  if (io->compress > 0) SphH5Call(H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_LATEST), fname);
#endif
  SphH5Call(*fid = H5Fcreate(fname, H5F_ACC_TRUNC, H5P_DEFAULT, fapl), fname);
  SphH5Call(H5Pclose(fapl), fname);
  SphH5Call(*dxpl = H5Pcreate(H5P_DATASET_XFER), fname);
  /* collective: required for filters, and what keeps the ranks' blocks one write */
  SphH5Call(H5Pset_dxpl_mpio(*dxpl, H5FD_MPIO_COLLECTIVE), fname);
  PetscFunctionReturn(0);
}

/* D/walls.h5 (to a temporary name, renamed once complete): the position, the connectivity and the
   fixed_constant fields of the fixed particles of f (the leaves of sf), rows in the order of their
   ids; this rank writes rows [rstart, rstart + nroot). */
static PetscErrorCode WriteWalls(SphIO io, PetscSF sf, PetscInt nroot, PetscInt64 rstart, const SphFields *f, const SphIOFieldContext *fctx, PetscInt mask, PetscInt nfield, const SphIOFieldOps *const *field)
{
  char        fname[PETSC_MAX_PATH_LEN], final[PETSC_MAX_PATH_LEN];
  hid_t       fid, dxpl;
  const void *rows;
  int         err = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(fname, sizeof(fname), "%s/%s.tmp", io->dir, SPH_IO_WALLS));
  PetscCall(PetscSNPrintf(final, sizeof(final), "%s/%s", io->dir, SPH_IO_WALLS));
  PetscCall(CreateFile(io, fname, &fid, &dxpl));
  PetscCall(GatherWalls(io, sf, nroot, SPH_IO_REAL, 3, f->x, &rows));
  PetscCall(WriteRows(io, fid, dxpl, "position", SPH_IO_REAL, 3, rows, NULL, nroot, io->nwall, rstart, "m", fname));
  PetscCall(WriteConnectivity(io, fid, dxpl, io->nwall, rstart, nroot, fname));
  for (PetscInt q = 0; q < nfield; q++) {
    const void *data = NULL;
    if (!(mask & ((PetscInt)1 << q)) || !field[q]->fixed_constant) continue;
    field[q]->Get(f, fctx, io->buf, &data);
    PetscCall(GatherWalls(io, sf, nroot, field[q]->type, field[q]->ncol, data, &rows));
    PetscCall(WriteRows(io, fid, dxpl, field[q]->name, field[q]->type, field[q]->ncol, rows, NULL, nroot, io->nwall, rstart, field[q]->units, fname));
  }
  PetscCheck(SphIOWriteRunAttributes(io, fid) == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "Cannot write the run attributes of %s", fname);
  SphH5Call(H5Pclose(dxpl), fname);
  SphH5Call(H5Fclose(fid), fname);
  if (io->rank == 0 && rename(fname, final) != 0) err = errno;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, io->comm));
  PetscCheck(!err, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s: %s", fname, final, strerror(err));
  PetscFunctionReturn(0);
}

PetscErrorCode SphIOWriteParticles(SphIO io, PetscReal t, PetscInt step, const SphFields *f, const SphFluid *fl, const SphBoundary *bd, const SphBodies *bs)
{
  char        fname[PETSC_MAX_PATH_LEN];
  SphIOEntry *e;
  PetscInt64  nloc, off = 0, nglob, fx[2], FX[2], nfixg = 0;
  hid_t       fid, dxpl;
  int         xerr;
  PetscInt    nfield, nfix = 0, nkeep, nroot = 0, *keep = NULL, *fix = NULL, *row = NULL;
  PetscInt64  rstart = 0;
  PetscSF     sf     = NULL;
  PetscBool   apart;

  const SphIOFieldOps *const *field;
  SphIOFieldContext           fctx;

  PetscFunctionBeginUser;
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "Null pointer argument f");
  if (io->none) PetscFunctionReturn(0);
  PetscCheck(io->setup, io->comm, PETSC_ERR_ORDER, "Call SphIOSetUp() before SphIOWriteParticles()");
  PetscCheck(f->n >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Negative particle count %" PetscInt_FMT, f->n);
  PetscCheck(f->n == 0 || (f->x && f->v && f->rho && f->m && f->kind && f->id), PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "SphFields is missing a field written to HDF5");
  PetscCall(PetscLogEventBegin(SPH_Output, 0, 0, 0, 0));

  /* the fixed boundary particles: how many, and the range of their ids */
  fx[0] = INT64_MIN;
  fx[1] = INT64_MIN;
  for (PetscInt i = 0; i < f->n; i++)
    if (f->kind[i] == SPH_KIND_FIXED) {
      nfix++;
      fx[0] = PetscMax(fx[0], -f->id[i]);
      fx[1] = PetscMax(fx[1], f->id[i]);
    }
  nloc = nfix;
  PetscCallMPI(MPI_Allreduce(&nloc, &nfixg, 1, MPIU_INT64, MPI_SUM, io->comm));
  PetscCallMPI(MPI_Allreduce(fx, FX, 2, MPIU_INT64, MPI_MAX, io->comm));
  if (io->walls < 0) {
    /* apart when their ids are one range: then a wall's row in walls.h5 is its id's place in it */
    io->walls   = nfixg > 0 && FX[1] + FX[0] + 1 == nfixg ? 1 : 0;
    io->wall_lo = -FX[0];
    io->nwall   = io->walls ? nfixg : 0;
  } else if (io->walls == 1) {
    PetscCheck(nfixg == io->nwall && -FX[0] == io->wall_lo && FX[1] == io->wall_lo + io->nwall - 1, io->comm, PETSC_ERR_ARG_WRONGSTATE,
               "The fixed boundary particles changed since %s/%s was written: %" PetscInt64_FMT " with ids %" PetscInt64_FMT "..%" PetscInt64_FMT ", then %" PetscInt64_FMT " with ids %" PetscInt64_FMT "..%" PetscInt64_FMT, io->dir, SPH_IO_WALLS,
               nfixg, -FX[0], FX[1], io->nwall, io->wall_lo, io->wall_lo + io->nwall - 1);
  }
  apart = (PetscBool)(io->walls == 1);

  /* this file's own rows: every particle, or all but the walls */
  nkeep = apart ? f->n - nfix : f->n;
  nloc  = nkeep;
  PetscCallMPI(MPI_Exscan(&nloc, &off, 1, MPIU_INT64, MPI_SUM, io->comm));
  if (io->rank == 0) off = 0; /* MPI_Exscan leaves rank 0's result undefined */
  PetscCallMPI(MPI_Allreduce(&nloc, &nglob, 1, MPIU_INT64, MPI_SUM, io->comm));
  if (apart) {
    /* the walls' rows in blocks over the ranks; each fixed particle is the leaf of its row */
    PetscLayout lay;
    PetscInt    r0, r1;
    PetscCall(PetscMalloc3(nkeep + 1, &keep, nfix + 1, &fix, nfix + 1, &row));
    for (PetscInt i = 0, a = 0, b = 0; i < f->n; i++) {
      if (f->kind[i] == SPH_KIND_FIXED) {
        fix[b]   = i;
        row[b++] = (PetscInt)(f->id[i] - io->wall_lo);
      } else keep[a++] = i;
    }
    PetscCall(PetscLayoutCreateFromSizes(io->comm, PETSC_DECIDE, (PetscInt)io->nwall, 1, &lay));
    PetscCall(PetscLayoutGetRange(lay, &r0, &r1));
    nroot  = r1 - r0;
    rstart = r0;
    PetscCall(PetscSFCreate(io->comm, &sf));
    PetscCall(PetscSFSetGraphLayout(sf, lay, nfix, fix, PETSC_USE_POINTER, row));
    PetscCall(PetscLayoutDestroy(&lay));
  }

  if (io->nout == io->maxout) { /* grow the step list geometrically */
    SphIOEntry *grown;

    io->maxout = io->maxout ? 2 * io->maxout : 64;
    PetscCall(PetscMalloc1(io->maxout, &grown));
    if (io->nout) PetscCall(PetscArraycpy(grown, io->out, io->nout));
    PetscCall(PetscFree(io->out));
    io->out = grown;
  }
  e        = &io->out[io->nout];
  e->time  = t;
  e->n     = nglob;
  e->nwall = apart ? io->nwall : 0;
  e->prec  = io->prec;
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
  /* the walls' constant part, once per run: the first output (a restart writes the same again) */
  if (apart && io->walls_written == PETSC_FALSE) {
    PetscCall(WriteWalls(io, sf, nroot, rstart, f, &fctx, e->fields, nfield, field));
    io->walls_written = PETSC_TRUE;
  }

  PetscCall(CreateFile(io, fname, &fid, &dxpl));
  {
    const int64_t step64 = step;
    const double  time64 = t;

    hid_t wg = -1; /* group /walls: the walls' changing fields, in walls.h5's order */

    PetscCall(WriteRows(io, fid, dxpl, "position", SPH_IO_REAL, 3, f->x, keep, nkeep, nglob, off, "m", fname));
    PetscCall(WriteConnectivity(io, fid, dxpl, nglob, off, nkeep, fname));
    if (apart) SphH5Call(wg = H5Gcreate2(fid, "walls", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), fname);
    for (PetscInt q = 0; q < nfield; q++) {
      const void *data = NULL;
      if (!(e->fields & ((PetscInt)1 << q))) continue;
      field[q]->Get(f, &fctx, io->buf, &data);
      PetscCall(WriteRows(io, fid, dxpl, field[q]->name, field[q]->type, field[q]->ncol, data, keep, nkeep, nglob, off, field[q]->units, fname));
      if (apart && !field[q]->fixed_constant) {
        const void *rows;
        PetscCall(GatherWalls(io, sf, nroot, field[q]->type, field[q]->ncol, data, &rows));
        PetscCall(WriteRows(io, wg, dxpl, field[q]->name, field[q]->type, field[q]->ncol, rows, NULL, nroot, io->nwall, rstart, field[q]->units, fname));
      }
    }
    if (apart) SphH5Call(H5Gclose(wg), fname);
    PetscCall(SphH5WriteAttribute(fid, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time64, fname));
    PetscCall(SphH5WriteAttribute(fid, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step64, fname));
    PetscCheck(SphIOWriteRunAttributes(io, fid) == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "Cannot write the run attributes of %s", fname);
    if (apart) PetscCall(SphH5WriteStringAttribute(fid, "walls_file", SPH_IO_WALLS, fname));
  }
  SphH5Call(H5Pclose(dxpl), fname);
  SphH5Call(H5Fclose(fid), fname);
  PetscCall(PetscSFDestroy(&sf));
  PetscCall(PetscFree3(keep, fix, row));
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
  PetscCall(PetscFree((*io)->pk));
  PetscCall(PetscFree((*io)->wb));
  PetscCall(PetscFree((*io)->run.options));
  PetscCall(PetscFree(*io));
  /* reported after freeing so that a full disk does not also leak */
  PetscCheck(!cerr, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot close %s/diagnostics.csv: %s", dir, strerror(err));
  PetscFunctionReturn(0);
}

/* Checkpoint part: what the particle output has written (times, counts, fields, precisions, walls
   apart) and its next time, so that a restart continues the series. */
PetscErrorCode SphIOCheckpointSave(SphIO io, SphCheckpointFile *cf)
{
  PetscInt       nout, *hb, *pr;
  PetscReal     *tt, next;
  PetscInt64    *np, *nw;
  int32_t       *hb32, *pr32;
  double         next64;
  const PetscInt mine = cf->rank == 0 ? 1 : 0;

  PetscFunctionBeginUser;
  PetscCall(SphIOGetHistory(io, &nout, &tt, &np, &hb, &pr, &nw, &next));
  PetscCall(PetscMalloc2(nout + 1, &hb32, nout + 1, &pr32));
  for (PetscInt k = 0; k < nout; k++) {
    hb32[k] = (int32_t)hb[k];
    pr32[k] = (int32_t)pr[k];
  }
  next64 = next;
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, (hsize_t)nout, 0, mine * nout, tt, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_n", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, (hsize_t)nout, 0, mine * nout, np, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_fields", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, (hsize_t)nout, 0, mine * nout, hb32, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_prec", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, (hsize_t)nout, 0, mine * nout, pr32, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "out_nwall", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, (hsize_t)nout, 0, mine * nout, nw, cf->fname));
  PetscCall(SphH5WriteAttribute(cf->fid, "out_next", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &next64, cf->fname));
  PetscCall(PetscFree2(hb32, pr32));
  PetscCall(PetscFree5(tt, np, hb, pr, nw));
  PetscFunctionReturn(0);
}

/* Load before SphIOSetUp: the files after the checkpoint's time are dropped from the series. A
   checkpoint without out_prec and out_nwall lists files of float64 with the walls among the other
   particles. */
PetscErrorCode SphIOCheckpointLoad(SphIO io, SphCheckpointFile *cf)
{
  hsize_t     nout;
  PetscReal  *tt;
  PetscInt64 *np, *nw;
  int32_t    *hb32, *pr32;
  PetscInt   *hb, *pr;
  double      next, t;
  htri_t      layout;

  PetscFunctionBeginUser;
  PetscCall(SphH5ReadAttribute(cf->comm, cf->fid, "time", H5T_NATIVE_DOUBLE, &t, cf->fname));
  PetscCall(SphH5DatasetRows(cf->comm, cf->fid, "out_time", 1, &nout, cf->fname));
  PetscCall(PetscMalloc7(nout + 1, &tt, nout + 1, &np, nout + 1, &hb32, nout + 1, &hb, nout + 1, &pr32, nout + 1, &pr, nout + 1, &nw));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "out_time", H5T_NATIVE_DOUBLE, 1, 0, nout, tt, cf->fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "out_n", H5T_NATIVE_INT64, 1, 0, nout, np, cf->fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "out_fields", H5T_NATIVE_INT32, 1, 0, nout, hb32, cf->fname));
  SphH5Call(layout = H5Lexists(cf->fid, "out_prec", H5P_DEFAULT), cf->fname);
  if (layout > 0) {
    PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "out_prec", H5T_NATIVE_INT32, 1, 0, nout, pr32, cf->fname));
    PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "out_nwall", H5T_NATIVE_INT64, 1, 0, nout, nw, cf->fname));
  } else
    for (hsize_t k = 0; k < nout; k++) {
      pr32[k] = 8;
      nw[k]   = 0;
    }
  PetscCall(SphH5ReadAttribute(cf->comm, cf->fid, "out_next", H5T_NATIVE_DOUBLE, &next, cf->fname));
  for (hsize_t k = 0; k < nout; k++) {
    hb[k] = hb32[k];
    pr[k] = pr32[k];
  }
  PetscCall(SphIOSetHistory(io, (PetscInt)nout, tt, np, hb, pr, nw, next, t));
  PetscCall(PetscFree7(tt, np, hb32, hb, pr32, pr, nw));
  PetscFunctionReturn(0);
}
