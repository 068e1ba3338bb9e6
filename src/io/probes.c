/* Probes (probes.h): gauges, pressure and velocity probes, wall probes and wall forces, sampled on
   the owning ranks, reduced once per sample and written by rank 0: CSV rows as they come, and the
   same rows appended to probes.h5 at each flush. */
#include <sphdem/probes.h>
#include <sphdem/options.h>
#include <sphdem/log.h>
#include <sphdem/vec3.h>
#include <hdf5.h>
#include <stdlib.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* A list of n-tuples of reals: the number read, an error naming the option for a wrong count. */
static PetscErrorCode ReadPoints(PetscOptionItems *PetscOptionsObject, MPI_Comm comm, const char *name, const char *help, int dim, PetscReal *v, PetscInt *npt)
{
  PetscInt  n = dim * SPH_PROBES_MAX + dim; /* room for one too many, to report it */
  PetscBool set;

  PetscFunctionBeginUser;
  *npt = 0;
  PetscCall(SphOptionsRealArray(name, help, "SphProbesSetFromOptions", v, &n, &set));
  if (!set) PetscFunctionReturn(0);
  PetscCheck(n > 0 && n % dim == 0, comm, PETSC_ERR_ARG_SIZ, "%s expects %d numbers per point (%s in m), got %" PetscInt_FMT " numbers", name, dim, dim == 2 ? "x,y" : "x,y,z", n);
  PetscCheck(n <= dim * SPH_PROBES_MAX, comm, PETSC_ERR_ARG_SIZ, "%s: at most %d points", name, SPH_PROBES_MAX);
  for (PetscInt k = 0; k < n; k++) PetscCheck(!PetscIsInfOrNanReal(v[k]), comm, PETSC_ERR_ARG_OUTOFRANGE, "%s: value %" PetscInt_FMT " is not a finite number", name, k);
  *npt = n / dim;
  PetscFunctionReturn(0);
}

PetscErrorCode SphProbesSetFromOptions(SphProbes *p, MPI_Comm comm)
{
  PetscInt  n = 3;
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(p, sizeof(*p)));
  p->comm = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &p->rank));
  PetscOptionsBegin(comm, NULL, "Probes: gauges, pressure and velocity probes, wall forces (written to -out_dir)", NULL);
  PetscCall(ReadPoints(PetscOptionsObject, comm, "-gauges", "Water-height gauges: vertical lines at x,y per gauge [m]; gauges.csv: the free-surface height z [m]", 2, p->gauge, &p->ngauge));
  PetscCall(ReadPoints(PetscOptionsObject, comm, "-probes", "Pressure and velocity probes in the water: x,y,z per probe [m]; probes.csv: p [Pa], u, v, w [m/s], kernel sum [-]", 3, p->probe, &p->nprobe));
  PetscCall(ReadPoints(PetscOptionsObject, comm, "-wall_probes", "Pressure probes on the tank walls and obstacles, from their boundary particles: x,y,z per probe [m]; wall_probes.csv: p [Pa], kernel sum [-]", 3, p->wprobe, &p->nwprobe));
  PetscCall(PetscOptionsBool("-wall_forces", "Write wall_forces.csv: force [N] and moment [N m] of the water on each tank wall and obstacle", "SphProbesSetFromOptions", p->wall_forces, &p->wall_forces, NULL));
  PetscCall(SphOptionsRealArray("-wall_forces_point", "Point the moments of -wall_forces are taken about, x,y,z [m] (default 0,0,0)", "SphProbesSetFromOptions", p->xo, &n, &set));
  PetscCall(SphOptionsReal("-probe_interval", "Simulated time between probe samples [s] (0: every step)", "SphProbesSetFromOptions", p->interval, &p->interval, NULL));
  PetscOptionsEnd();
  PetscCheck(!set || n == 3, comm, PETSC_ERR_ARG_SIZ, "-wall_forces_point expects 3 numbers (x,y,z in m), got %" PetscInt_FMT, n);
  PetscCheck(!set || p->wall_forces, comm, PETSC_ERR_ARG_INCOMP, "-wall_forces_point was given without -wall_forces");
  PetscCheck(p->interval >= 0 && PetscIsNormalReal(p->interval + 1), comm, PETSC_ERR_ARG_OUTOFRANGE, "-probe_interval must be >= 0 [s] (0: every step), got %g", (double)p->interval);
  p->active = (PetscBool)(p->ngauge || p->nprobe || p->nwprobe || p->wall_forces);
  PetscFunctionReturn(0);
}

/* Distance from x to the box b (lo[3], hi[3]); 0 inside. */
static PetscReal BoxDistance(const PetscReal *b, const PetscReal x[3])
{
  PetscReal s = 0;
  for (int d = 0; d < 3; d++) {
    const PetscReal e = PetscMax(PetscMax(b[d] - x[d], x[d] - b[3 + d]), 0.0);
    s += e * e;
  }
  return PetscSqrtReal(s);
}

static const char *const sph_probes_table[SPH_PROBES_NTABLE] = {"gauges", "probes", "wall_probes", "wall_forces"};

/* The comma-separated column names and units of table k (the CSV header pairs them, probes.h5 has
   them as attributes); 0, or -1 if they do not fit. */
static int Columns(const SphProbes *p, int k, char names[], char units[], size_t len)
{
  static const char *tank[] = {"floor", "wall_x0", "wall_x1", "wall_y0", "wall_y1"};
  size_t             ln, lu;
  int                bad = 0;

  ln = (size_t)snprintf(names, len, "t,step");
  lu = (size_t)snprintf(units, len, "s,1");
#define ADD(nf, nv, u)                                        \
  do {                                                        \
    bad |= ln >= len || lu >= len;                            \
    if (!bad) {                                               \
      ln += (size_t)snprintf(names + ln, len - ln, nf, nv);   \
      lu += (size_t)snprintf(units + lu, len - lu, ",%s", u); \
    }                                                         \
  } while (0)
  if (k == SPH_PROBES_GAUGES)
    for (PetscInt i = 0; i < p->ngauge; i++) ADD(",gauge%d_z", (int)i, "m");
  if (k == SPH_PROBES_POINTS)
    for (PetscInt i = 0; i < p->nprobe; i++) {
      ADD(",probe%d_p", (int)i, "Pa");
      ADD(",probe%d_u", (int)i, "m/s");
      ADD(",probe%d_v", (int)i, "m/s");
      ADD(",probe%d_w", (int)i, "m/s");
      ADD(",probe%d_sum", (int)i, "1");
    }
  if (k == SPH_PROBES_WALL_POINTS)
    for (PetscInt i = 0; i < p->nwprobe; i++) {
      ADD(",wprobe%d_p", (int)i, "Pa");
      ADD(",wprobe%d_sum", (int)i, "1");
    }
  if (k == SPH_PROBES_WALL_FORCES)
    for (PetscInt w = 0; w < p->nwall; w++) {
      char nm[32];
      if (w < p->ntank) (void)snprintf(nm, sizeof(nm), "%s", tank[w]);
      else (void)snprintf(nm, sizeof(nm), "obstacle%d", (int)(w - p->ntank));
      ADD(",%s_Fx", nm, "N");
      ADD(",%s_Fy", nm, "N");
      ADD(",%s_Fz", nm, "N");
      ADD(",%s_Mx", nm, "N m");
      ADD(",%s_My", nm, "N m");
      ADD(",%s_Mz", nm, "N m");
    }
#undef ADD
  return bad || ln >= len || lu >= len ? -1 : 0;
}

/* The CSV header: name [unit] per column, [-] for "1". */
static void CSVHeader(const char *names, const char *units, char out[], size_t len)
{
  const char *n = names, *u = units;
  size_t      l = 0;
  out[0]        = 0;
  while (*n && l < len) {
    const size_t nn = strcspn(n, ","), nu = strcspn(u, ",");
    const int    one = nu == 1 && u[0] == '1';
    l += (size_t)snprintf(out + l, len - l, "%s%.*s [%.*s]", l ? "," : "", (int)nn, n, one ? 1 : (int)nu, one ? "-" : u);
    n += nn + (n[nn] == ',');
    u += nu + (u[nu] == ',');
  }
}

/* Restarting at t_restart: keep the header and the rows up to t_restart of D/name.csv, if it is this
   run's table (the same header), else start it anew; rank 0. 0 or an errno. */
static int TruncateCSV(const char *path, const char *header, PetscReal t_restart)
{
  FILE  *f    = fopen(path, "r"), *o;
  char  *line = NULL, tmp[PETSC_MAX_PATH_LEN];
  size_t cap  = 0;
  int    err = 0, first = 1, keep = 0;

  if (!f) return 0; /* nothing to keep */
  if (snprintf(tmp, sizeof(tmp), "%s.tmp", path) >= (int)sizeof(tmp)) {
    fclose(f);
    return ENAMETOOLONG;
  }
  if (!(o = fopen(tmp, "w"))) {
    fclose(f);
    return errno ? errno : EIO;
  }
  while (getline(&line, &cap, f) > 0) {
    if (first) {
      keep  = strncmp(line, header, strlen(header)) == 0 && (line[strlen(header)] == '\n' || !line[strlen(header)]);
      first = 0;
      if (!keep) break;
      fputs(line, o);
      continue;
    }
    if (strtod(line, NULL) <= t_restart * (1 + 1e-12)) fputs(line, o);
  }
  free(line);
  fclose(f);
  if (fclose(o) != 0) err = EIO;
  if (!err && keep && rename(tmp, path) != 0) err = errno;
  if (!keep) remove(tmp), remove(path);
  return err;
}

/* Restarting at t_restart: probes.h5's tables keep their rows up to t_restart (rows[k] of them), a
   table of another shape or that this run does not write goes; rank 0. 0 or -1. */
static int TruncateH5(SphProbes *p, const char *path, PetscReal t_restart)
{
  hid_t fid;
  int   bad = 0;

  H5E_BEGIN_TRY
  {
    fid = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  }
  H5E_END_TRY;
  if (fid < 0) return 0; /* none yet: written anew */
  for (int k = 0; k < SPH_PROBES_NTABLE && !bad; k++) {
    SphProbesTable *tb = &p->tab[k];
    hid_t           d, sp;
    hsize_t         dims[2] = {0, 0};
    if (H5Lexists(fid, sph_probes_table[k], H5P_DEFAULT) <= 0) continue;
    d  = H5Dopen2(fid, sph_probes_table[k], H5P_DEFAULT);
    sp = d < 0 ? -1 : H5Dget_space(d);
    if (sp < 0 || H5Sget_simple_extent_ndims(sp) != 2 || H5Sget_simple_extent_dims(sp, dims, NULL) < 0) bad = 1;
    if (!bad && tb->ncol && dims[1] == (hsize_t)tb->ncol) {
      double *rows = dims[0] ? malloc(sizeof(double) * dims[0] * dims[1]) : NULL;
      hsize_t n    = 0;
      if (dims[0] && (!rows || H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows) < 0)) bad = 1;
      while (!bad && n < dims[0] && rows[n * dims[1]] <= t_restart * (1 + 1e-12)) n++;
      free(rows);
      dims[0] = n;
      if (!bad && H5Dset_extent(d, dims) < 0) bad = 1;
      tb->nh5 = (PetscInt64)n;
    } else if (!bad) tb->nh5 = -1; /* deleted below */
    if (sp >= 0) H5Sclose(sp);
    if (d >= 0) H5Dclose(d);
    if (!bad && tb->nh5 < 0) {
      bad     = H5Ldelete(fid, sph_probes_table[k], H5P_DEFAULT) < 0;
      tb->nh5 = 0;
    }
  }
  if (H5Fclose(fid) < 0) bad = 1;
  return bad ? -1 : 0;
}

/* Open D/<table>.csv (rank 0), anew with its header, or restarting, after TruncateCSV; the error,
   if any, reaches every rank. */
static PetscErrorCode OpenTable(SphProbes *p, int k, PetscInt ncol, PetscReal t_restart)
{
  SphProbesTable *tb  = &p->tab[k];
  int             err = 0;
  char            path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  tb->ncol = ncol;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s.csv", p->dir, sph_probes_table[k]));
  if (p->rank == 0) {
    static char names[65536], units[65536], header[3 * 65536];
    FILE       *f;
    if (Columns(p, k, names, units, sizeof(names))) err = ENAMETOOLONG;
    if (!err) CSVHeader(names, units, header, sizeof(header));
    if (!err && t_restart >= 0) err = TruncateCSV(path, header, t_restart);
    if (!err) {
      f = fopen(path, t_restart >= 0 ? "a" : "w");
      if (!f) err = errno ? errno : EIO;
      else if (ftell(f) == 0 && fprintf(f, "%s\n", header) < 0) err = EIO;
      tb->csv = f;
    }
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, p->comm));
  PetscCheck(!err, p->comm, PETSC_ERR_FILE_OPEN, "Cannot write %s: %s", path, strerror(err));
  PetscFunctionReturn(0);
}

PetscErrorCode SphProbesSetUp(SphProbes *p, const SphScene *sc, const SphFluid *fl, const SphBoundary *bd, SphIO io, PetscReal t_restart)
{
  const MPI_Comm   comm = p->comm;
  const PetscReal *lo = sc->domain_lo, *hi = sc->domain_hi;
  PetscReal        tlo[3], thi[3];
  const char      *dir;
  PetscBool        off;

  PetscFunctionBeginUser;
  if (!p->active) PetscFunctionReturn(0);
  /* where a point may be: inside the tank's inner box (any height above its floor: the tank is
     open), else inside the domain box */
  for (int d = 0; d < 3; d++) {
    tlo[d] = sc->has_tank ? sc->tank_origin[d] : lo[d];
    thi[d] = sc->has_tank && d < 2 ? sc->tank_origin[d] + sc->tank_size[d] : hi[d];
  }
  for (PetscInt k = 0; k < p->ngauge; k++) {
    const PetscReal *x = &p->gauge[2 * k];
    PetscCheck(x[0] > tlo[0] && x[0] < thi[0] && x[1] > tlo[1] && x[1] < thi[1], comm, PETSC_ERR_ARG_OUTOFRANGE, "-gauges: gauge %" PetscInt_FMT " at (%g, %g) m lies outside the %s [%g, %g] x [%g, %g] m", k, (double)x[0], (double)x[1],
               sc->has_tank ? "tank's inner box" : "domain", (double)tlo[0], (double)thi[0], (double)tlo[1], (double)thi[1]);
  }
  for (PetscInt k = 0; k < p->nprobe; k++) {
    const PetscReal *x  = &p->probe[3 * k];
    PetscBool        in = PETSC_TRUE;
    for (int d = 0; d < 3; d++) in = (PetscBool)(in && x[d] > tlo[d] && x[d] < thi[d]);
    PetscCheck(in, comm, PETSC_ERR_ARG_OUTOFRANGE, "-probes: probe %" PetscInt_FMT " at (%g, %g, %g) m lies outside the %s [%g, %g] x [%g, %g] x [%g, %g] m", k, (double)x[0], (double)x[1], (double)x[2], sc->has_tank ? "tank" : "domain",
               (double)tlo[0], (double)thi[0], (double)tlo[1], (double)thi[1], (double)tlo[2], (double)thi[2]);
  }
  p->nwall = bd->nwall;
  p->ntank = bd->ntank;
  p->wall  = bd->wall;
  PetscCheck(!(p->nwprobe || p->wall_forces) || p->nwall > 0, comm, PETSC_ERR_ARG_INCOMP, "%s needs a tank or obstacles (-tank_size, -obstacle_boxes)", p->nwprobe ? "-wall_probes" : "-wall_forces");
  for (PetscInt k = 0; k < p->nwprobe; k++) {
    const PetscReal *x    = &p->wprobe[3 * k];
    PetscReal        dmin = PETSC_MAX_REAL;
    PetscBool        in   = PETSC_TRUE;
    for (int d = 0; d < 3; d++) in = (PetscBool)(in && x[d] > lo[d] && x[d] < hi[d]);
    for (PetscInt w = 0; w < p->nwall; w++) dmin = PetscMin(dmin, BoxDistance(&p->wall[6 * w], x));
    PetscCheck(in && dmin < 0.5 * fl->kernel.support, comm, PETSC_ERR_ARG_OUTOFRANGE, "-wall_probes: probe %" PetscInt_FMT " at (%g, %g, %g) m is %g m from the nearest wall or obstacle, farther than h = %g m: put it on a wall's face", k,
               (double)x[0], (double)x[1], (double)x[2], (double)dmin, (double)(0.5 * fl->kernel.support));
  }
  /* the points are right: can the files be written? */
  PetscCall(SphIOIsOff(io, &off));
  PetscCheck(!off, comm, PETSC_ERR_ARG_INCOMP, "-gauges, -probes, -wall_probes and -wall_forces write their files to -out_dir: remove -out_none");
  /* the gauges' column: from the tank's floor (or the domain's bottom) to the domain's top */
  if (p->ngauge) {
    p->z0 = tlo[2];
    p->dz = 0.25 * sc->dp;
    p->nz = (PetscInt)PetscFloorReal((hi[2] - p->z0) / p->dz) + 1;
    PetscCheck(p->nz <= 1000000, comm, PETSC_ERR_ARG_OUTOFRANGE, "-gauges: the column of %g m holds %" PetscInt_FMT " points at dp/4, too many", (double)(hi[2] - p->z0), p->nz);
  }
  /* quanta: each scale bounds its totals by about 2^11 (p <= 5.3 B under the density guard), and a
     unit of the last place is 2^-52 of it, far below the round-off of the double sums it replaces */
  {
    const PetscReal B = fl->B > 0 ? fl->B : fl->rho0 * fl->c0 * fl->c0 / 7, two52 = 4503599627370496.0;
    p->qf = two52;
    p->qp = two52 / (8 * B);
    p->qv = two52 / (8 * fl->c0);
    PetscCall(PetscMalloc2(p->nwall, &p->qF, p->nwall, &p->qM));
    for (PetscInt w = 0; w < p->nwall; w++) {
      const PetscReal *b = &p->wall[6 * w], L[3] = {b[3] - b[0], b[4] - b[1], b[5] - b[2]};
      const PetscReal  area = 2 * (L[0] * L[1] + L[1] * L[2] + L[2] * L[0]);
      PetscReal        R    = 0;
      for (int c = 0; c < 8; c++) {
        PetscReal r2 = 0;
        for (int d = 0; d < 3; d++) r2 += PetscSqr(((c >> d) & 1 ? b[3 + d] : b[d]) - p->xo[d]);
        R = PetscMax(R, PetscSqrtReal(r2));
      }
      p->qF[w] = two52 / (8 * B * area);
      p->qM[w] = p->qF[w] / PetscMax(R, sc->dp);
    }
  }
  /* and one more: rank 0's write failure of the last sample, which rides along */
  p->len = p->ngauge * p->nz + 5 * p->nprobe + SPH_PROBES_WALL_NQ * p->nwprobe + (p->wall_forces ? 6 * p->nwall : 0) + 1;
  PetscCall(PetscMalloc2(p->len, &p->buf, p->len, &p->rbuf));
  PetscCall(SphIOGetDirectory(io, &dir));
  PetscCall(PetscStrncpy(p->dir, dir, sizeof(p->dir)));
  p->io = io;
  if (p->ngauge) PetscCall(OpenTable(p, SPH_PROBES_GAUGES, 2 + p->ngauge, t_restart));
  if (p->nprobe) PetscCall(OpenTable(p, SPH_PROBES_POINTS, 2 + 5 * p->nprobe, t_restart));
  if (p->nwprobe) PetscCall(OpenTable(p, SPH_PROBES_WALL_POINTS, 2 + 2 * p->nwprobe, t_restart));
  if (p->wall_forces) PetscCall(OpenTable(p, SPH_PROBES_WALL_FORCES, 2 + 6 * p->nwall, t_restart));
  {
    int  err = 0;
    char path[PETSC_MAX_PATH_LEN];
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/probes.h5", p->dir));
    /* a new run's tables start empty, whatever an earlier run left */
    if (p->rank == 0) err = t_restart >= 0 ? TruncateH5(p, path, t_restart) : (remove(path) != 0 && errno != ENOENT);
    PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, p->comm));
    PetscCheck(!err, p->comm, PETSC_ERR_FILE_WRITE, "Cannot keep the rows up to the restart in %s", path);
  }
  /* the first sample after the restart's time (a new run: after its first step) */
  p->next = t_restart >= 0 && p->interval > 0 ? (PetscFloorReal(t_restart / p->interval + 1e-9) + 1) * p->interval : 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphProbesView(const SphProbes *p, PetscViewer v)
{
  PetscFunctionBeginUser;
  if (!p->active) PetscFunctionReturn(0);
  PetscCall(PetscViewerASCIIPrintf(v, "Probes: %" PetscInt_FMT " gauge(s), %" PetscInt_FMT " probe(s), %" PetscInt_FMT " wall probe(s)", p->ngauge, p->nprobe, p->nwprobe));
  if (p->wall_forces) PetscCall(PetscViewerASCIIPrintf(v, ", forces on %" PetscInt_FMT " wall(s) with moments about (%g, %g, %g) m", p->nwall, (double)p->xo[0], (double)p->xo[1], (double)p->xo[2]));
  if (p->interval > 0) PetscCall(PetscViewerASCIIPrintf(v, "; every %g s\n", (double)p->interval));
  else PetscCall(PetscViewerASCIIPrintf(v, "; every step\n"));
  if (p->ngauge) PetscCall(PetscViewerASCIIPrintf(v, "  gauges: kernel sum at z = %g m + k %g m, k < %" PetscInt_FMT "\n", (double)p->z0, (double)p->dz, p->nz));
  PetscFunctionReturn(0);
}

/* x in integer quanta, rounded to the nearest, ties to even (llrint(-x) = -llrint(x)) */
static inline int64_t Q(PetscReal x)
{
  return (int64_t)llrint(x);
}

/* The gauges' kernel sums: every owned water particle of the 3 x 3 cell columns around each gauge
   adds V_b W to the column points within its support. */
static void SumGauges(const SphProbes *p, const SphGrid *g, const SphFields *f, const SphKernel *K, int64_t *out)
{
  const PetscReal s2 = K->support * K->support, qf = p->qf;
  for (PetscInt k = 0; k < p->ngauge; k++) {
    const PetscReal gx = p->gauge[2 * k], gy = p->gauge[2 * k + 1];
    const PetscInt  cx = (PetscInt)((gx - g->lo[0]) * g->ics[0]) + 1, cy = (PetscInt)((gy - g->lo[1]) * g->ics[1]) + 1;
    int64_t        *col = out + k * p->nz;
    for (PetscInt cz = 1; cz <= g->n[2]; cz++)
      for (PetscInt dy = -1; dy <= 1; dy++)
        for (PetscInt dx = -1; dx <= 1; dx++) {
          const PetscInt c = (cz * g->N[1] + cy + dy) * g->N[0] + cx + dx;
          if (SphGridCellSet(g, c)) continue; /* another rank's cell (or padding) */
          for (PetscInt b = g->start[c]; b < g->start[c] + g->count[c]; b++) {
            if (f->kind[b] != SPH_KIND_FLUID) continue;
            const PetscReal *xb  = &f->x[3 * b];
            const PetscReal  rh2 = PetscSqr(gx - xb[0]) + PetscSqr(gy - xb[1]);
            if (rh2 >= s2) continue;
            const PetscReal half = PetscSqrtReal(s2 - rh2), V = f->m[b] / f->rho[b];
            const PetscInt  k0 = PetscMax(0, (PetscInt)PetscCeilReal((xb[2] - half - p->z0) / p->dz)), k1 = PetscMin(p->nz - 1, (PetscInt)PetscFloorReal((xb[2] + half - p->z0) / p->dz));
            for (PetscInt iz = k0; iz <= k1; iz++) {
              const PetscReal dzb = p->z0 + iz * p->dz - xb[2];
              col[iz] += Q(qf * V * SphKernelW(K, K->type, PetscSqrtReal(rh2 + dzb * dzb)));
            }
          }
        }
  }
}

/* Kernel sums at each point of x[3 n] over the owned water particles in the 27 cells around it:
   V W, V W p and V W v; 5 quanta per point into out. */
static void SumPoints(const SphProbes *p, PetscInt n, const PetscReal *x, const SphGrid *g, const SphFields *f, const SphFluid *fl, int64_t *out)
{
  const SphKernel *K  = &fl->kernel;
  const PetscReal  s2 = K->support * K->support;
  for (PetscInt k = 0; k < n; k++) {
    const PetscReal *xp = &x[3 * k];
    const PetscInt   c  = SphGridCellOf(g, xp);
    int64_t         *o  = out + 5 * k;
    if (c < 0) continue;
    for (int nb = 0; nb < 27; nb++) {
      PetscInt j0, j1;
      if (SphGridNeighbour(g, c, nb, &j0, &j1)) continue; /* ghosts: their owner adds them */
      for (PetscInt b = j0; b < j1; b++) {
        if (f->kind[b] != SPH_KIND_FLUID) continue;
        const PetscReal *xb = &f->x[3 * b];
        const PetscReal  r2 = PetscSqr(xp[0] - xb[0]) + PetscSqr(xp[1] - xb[1]) + PetscSqr(xp[2] - xb[2]);
        if (r2 >= s2) continue;
        const PetscReal VW = f->m[b] / f->rho[b] * SphKernelW(K, K->type, PetscSqrtReal(r2));
        o[0] += Q(p->qf * VW);
        o[1] += Q(p->qp * VW * SphFluidPressure(fl, f->rho[b]));
        for (int d = 0; d < 3; d++) o[2 + d] += Q(p->qv * VW * f->v[3 * b + d]);
      }
    }
  }
}

/* The wall probes' moments: over the owned fixed particles around each point x, with
   e = (1, (x_b - x) / 2h), the 10 entries of sum V W e e^T (upper triangle, row by row) and the 4 of
   sum V W p e; 14 quanta per point into out. */
static void SumWallPoints(const SphProbes *p, const SphGrid *g, const SphFields *f, const SphFluid *fl, int64_t *out)
{
  const SphKernel *K  = &fl->kernel;
  const PetscReal  s2 = K->support * K->support, is = 1 / K->support;
  for (PetscInt k = 0; k < p->nwprobe; k++) {
    const PetscReal *xp = &p->wprobe[3 * k];
    const PetscInt   c  = SphGridCellOf(g, xp);
    int64_t         *o  = out + SPH_PROBES_WALL_NQ * k;
    if (c < 0) continue;
    for (int nb = 0; nb < 27; nb++) {
      PetscInt j0, j1;
      if (SphGridNeighbour(g, c, nb, &j0, &j1)) continue; /* ghosts: their owner adds them */
      for (PetscInt b = j0; b < j1; b++) {
        if (f->kind[b] != SPH_KIND_FIXED) continue;
        const PetscReal *xb = &f->x[3 * b];
        const PetscReal  r2 = PetscSqr(xp[0] - xb[0]) + PetscSqr(xp[1] - xb[1]) + PetscSqr(xp[2] - xb[2]);
        if (r2 >= s2) continue;
        const PetscReal VW = f->m[b] / f->rho[b] * SphKernelW(K, K->type, PetscSqrtReal(r2)), pb = SphFluidPressure(fl, f->rho[b]);
        const PetscReal e[4] = {1, (xb[0] - xp[0]) * is, (xb[1] - xp[1]) * is, (xb[2] - xp[2]) * is};
        int             q    = 0;
        for (int i = 0; i < 4; i++)
          for (int j = i; j < 4; j++) o[q++] += Q(p->qf * VW * e[i] * e[j]);
        for (int i = 0; i < 4; i++) o[10 + i] += Q(p->qp * VW * pb * e[i]);
      }
    }
  }
}

/* The first-order (linear) fit's value at the point from the summed moments (probes.h): A c = r by
   elimination with partial pivoting; Shepard's r_0 / A_00 where A is singular. */
static PetscReal WallProbePressure(const SphProbes *p, const int64_t *o)
{
  PetscReal A[4][5];
  int       q = 0;
  for (int i = 0; i < 4; i++)
    for (int j = i; j < 4; j++) A[i][j] = A[j][i] = (PetscReal)o[q++] / p->qf;
  for (int i = 0; i < 4; i++) A[i][4] = (PetscReal)o[10 + i] / p->qp;
  if (!(A[0][0] > 0)) return 0;
  {
    const PetscReal shepard = A[0][4] / A[0][0];
    for (int c = 0; c < 4; c++) {
      int piv = c;
      for (int r = c + 1; r < 4; r++)
        if (PetscAbsReal(A[r][c]) > PetscAbsReal(A[piv][c])) piv = r;
      if (PetscAbsReal(A[piv][c]) < 1e-8 * A[0][0]) return shepard; /* the particles lie in a plane or a line */
      for (int j = 0; j < 5; j++) {
        const PetscReal t = A[c][j];
        A[c][j]           = A[piv][j];
        A[piv][j]         = t;
      }
      for (int r = 0; r < 4; r++)
        if (r != c) {
          const PetscReal l = A[r][c] / A[c][c];
          for (int j = c; j < 5; j++) A[r][j] -= l * A[c][j];
        }
    }
    return A[0][4] / A[0][0];
  }
}

/* Force and moment of the water on each wall: every owned fixed particle, in the first wall box that
   holds it (the tank's boxes come first and do not overlap). */
static void SumWallForces(const SphProbes *p, const SphFields *f, const SphFluid *fl, const SphBoundary *bd, int64_t *out)
{
  const PetscReal *acc = fl->acc[0], *m = bd->wetting ? bd->meff : f->m;
  for (PetscInt i = 0; i < f->n; i++) {
    if (f->kind[i] != SPH_KIND_FIXED) continue;
    const PetscReal *x = &f->x[3 * i];
    for (PetscInt w = 0; w < p->nwall; w++) {
      const PetscReal *b = &p->wall[6 * w];
      if (!(x[0] > b[0] && x[0] < b[3] && x[1] > b[1] && x[1] < b[4] && x[2] > b[2] && x[2] < b[5])) continue;
      const PetscReal F[3] = {m[i] * acc[3 * i], m[i] * acc[3 * i + 1], m[i] * acc[3 * i + 2]}, r[3] = {x[0] - p->xo[0], x[1] - p->xo[1], x[2] - p->xo[2]};
      PetscReal       M[3];
      SphCross3(r, F, M);
      for (int d = 0; d < 3; d++) {
        out[6 * w + d] += Q(p->qF[w] * F[d]);
        out[6 * w + 3 + d] += Q(p->qM[w] * M[d]);
      }
      break;
    }
  }
}

/* The height of one gauge from its column of kernel sums S (probes.h); the column's bottom where
   no point reaches 1/2 (a dry gauge). */
static PetscReal GaugeHeight(const SphProbes *p, const int64_t *col)
{
  const PetscReal iq = 1 / p->qf;
  for (PetscInt k = p->nz - 1; k >= 0; k--) {
    const PetscReal s = (PetscReal)col[k] * iq;
    if (s < 0.5) continue;
    if (k == p->nz - 1) return p->z0 + k * p->dz;
    {
      const PetscReal s1 = (PetscReal)col[k + 1] * iq;
      return p->z0 + (k + (s - 0.5) / (s - s1)) * p->dz;
    }
  }
  return p->z0;
}

/* Rank 0: one row of table k, [t, step, v...], to its CSV (flushed: a killed run keeps its rows) and
   to the rows that the next SphProbesFlush appends to probes.h5; nonzero if the write failed. */
static int AppendRow(SphProbes *p, int k, PetscReal t, PetscInt step, const PetscReal *v)
{
  SphProbesTable *tb  = &p->tab[k];
  int             bad = 0;
  double         *r;

  if (tb->nrows == tb->cap) {
    const PetscInt cap   = 2 * tb->cap + 64;
    double        *grown = realloc(tb->rows, sizeof(double) * (size_t)cap * (size_t)tb->ncol);
    if (!grown) return 1;
    tb->rows = grown;
    tb->cap  = cap;
  }
  r    = tb->rows + (size_t)tb->nrows++ * (size_t)tb->ncol;
  r[0] = t;
  r[1] = (double)step;
  for (PetscInt c = 2; c < tb->ncol; c++) r[c] = v[c - 2];
  bad |= fprintf(tb->csv, "%.12g,%" PetscInt_FMT, (double)t, step) < 0;
  for (PetscInt c = 2; c < tb->ncol; c++) bad |= fprintf(tb->csv, ",%.12g", r[c]) < 0;
  bad |= fprintf(tb->csv, "\n") < 0;
  bad |= fflush(tb->csv) != 0;
  return bad;
}

PetscErrorCode SphProbesSample(SphProbes *p, PetscReal t, PetscInt step, SphParticles *ps, const SphGrid *g, const SphFluid *fl, const SphBoundary *bd)
{
  SphFields f;
  int64_t  *gq, *pq, *wq, *fq;
  PetscFunctionBeginUser;
  if (!p->active || t < p->next * (1 - 1e-12)) PetscFunctionReturn(0);
  if (p->interval > 0) p->next = (PetscFloorReal(t / p->interval + 1e-9) + 1) * p->interval;
  PetscCall(PetscLogEventBegin(SPH_Probes, 0, 0, 0, 0));
  gq = p->buf;
  pq = gq + p->ngauge * p->nz;
  wq = pq + 5 * p->nprobe;
  fq = wq + SPH_PROBES_WALL_NQ * p->nwprobe;
  PetscCall(PetscArrayzero(p->buf, p->len));
  p->buf[p->len - 1] = p->failed;
  PetscCall(SphParticlesGetFields(ps, &f));
  SumGauges(p, g, &f, &fl->kernel, gq);
  SumPoints(p, p->nprobe, p->probe, g, &f, fl, pq);
  SumWallPoints(p, g, &f, fl, wq);
  if (p->wall_forces) SumWallForces(p, &f, fl, bd, fq);
  PetscCall(SphParticlesRestoreFields(ps, &f));
  /* integer sums: exact, so the same whatever the ranks and their order */
  PetscCallMPI(MPI_Allreduce(p->buf, p->rbuf, (PetscMPIInt)p->len, MPI_INT64_T, MPI_SUM, p->comm));
  PetscCheck(!p->rbuf[p->len - 1], p->comm, PETSC_ERR_FILE_WRITE, "Writing the probe files in -out_dir failed at a sample before t = %g s (disk full?)", (double)t);
  if (p->rank == 0) {
    int       bad = 0;
    PetscReal row[6 * SPH_BOUNDARY_MAX_WALLS > 5 * SPH_PROBES_MAX ? 6 * SPH_BOUNDARY_MAX_WALLS : 5 * SPH_PROBES_MAX];
    gq = p->rbuf;
    pq = gq + p->ngauge * p->nz;
    wq = pq + 5 * p->nprobe;
    fq = wq + SPH_PROBES_WALL_NQ * p->nwprobe;
    if (p->tab[SPH_PROBES_GAUGES].csv) {
      for (PetscInt k = 0; k < p->ngauge; k++) row[k] = GaugeHeight(p, gq + k * p->nz);
      bad |= AppendRow(p, SPH_PROBES_GAUGES, t, step, row);
    }
    if (p->tab[SPH_PROBES_POINTS].csv) {
      for (PetscInt k = 0; k < p->nprobe; k++) {
        const PetscReal S = (PetscReal)pq[5 * k] / p->qf;
        /* Shepard: the sums over S; no water within the support: zeros */
        row[5 * k] = S > 0 ? (PetscReal)pq[5 * k + 1] / p->qp / S : 0;
        for (int d = 0; d < 3; d++) row[5 * k + 1 + d] = S > 0 ? (PetscReal)pq[5 * k + 2 + d] / p->qv / S : 0;
        row[5 * k + 4] = S;
      }
      bad |= AppendRow(p, SPH_PROBES_POINTS, t, step, row);
    }
    if (p->tab[SPH_PROBES_WALL_POINTS].csv) {
      for (PetscInt k = 0; k < p->nwprobe; k++) {
        row[2 * k]     = WallProbePressure(p, wq + SPH_PROBES_WALL_NQ * k);
        row[2 * k + 1] = (PetscReal)wq[SPH_PROBES_WALL_NQ * k] / p->qf;
      }
      bad |= AppendRow(p, SPH_PROBES_WALL_POINTS, t, step, row);
    }
    if (p->tab[SPH_PROBES_WALL_FORCES].csv) {
      for (PetscInt w = 0; w < p->nwall; w++)
        for (int d = 0; d < 3; d++) {
          row[6 * w + d]     = (PetscReal)fq[6 * w + d] / p->qF[w];
          row[6 * w + 3 + d] = (PetscReal)fq[6 * w + 3 + d] / p->qM[w];
        }
      bad |= AppendRow(p, SPH_PROBES_WALL_FORCES, t, step, row);
    }
    p->failed = bad ? 1 : 0; /* every rank learns it from the next sample's reduction */
  }
  PetscCall(PetscLogEventEnd(SPH_Probes, 0, 0, 0, 0));
  /* bounded memory between particle outputs: every rank counts the samples alike */
  if (++p->pending >= SPH_PROBES_FLUSH_ROWS) PetscCall(SphProbesFlush(p));
  PetscFunctionReturn(0);
}

/* Rank 0: append the rows since the last flush to probes.h5's tables (created with their column
   names and units, and the run's attributes); 0 or -1. */
static int WriteH5(SphProbes *p)
{
  char  path[PETSC_MAX_PATH_LEN];
  hid_t fid;
  int   bad = 0;

  if (snprintf(path, sizeof(path), "%s/probes.h5", p->dir) >= (int)sizeof(path)) return -1;
  H5E_BEGIN_TRY
  {
    fid = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  }
  H5E_END_TRY;
  if (fid < 0) {
    if ((fid = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) < 0) return -1;
    if (SphIOWriteRunAttributes(p->io, fid) != 0) bad = 1;
  }
  for (int k = 0; k < SPH_PROBES_NTABLE && !bad; k++) {
    SphProbesTable *tb = &p->tab[k];
    hsize_t         dims[2], start[2], count[2];
    hid_t           d, fs, ms;
    if (!tb->ncol || !tb->nrows) continue;
    if (H5Lexists(fid, sph_probes_table[k], H5P_DEFAULT) > 0) d = H5Dopen2(fid, sph_probes_table[k], H5P_DEFAULT);
    else {
      static char   names[65536], units[65536];
      const hsize_t zero[2] = {0, (hsize_t)tb->ncol}, maxd[2] = {H5S_UNLIMITED, (hsize_t)tb->ncol}, chunk[2] = {256, (hsize_t)tb->ncol};
      hid_t         sp = H5Screate_simple(2, zero, maxd), pl = H5Pcreate(H5P_DATASET_CREATE), as = H5Screate(H5S_SCALAR), at = H5Tcopy(H5T_C_S1);
      H5Pset_chunk(pl, 2, chunk);
      d = H5Dcreate2(fid, sph_probes_table[k], H5T_IEEE_F64LE, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
      if (d < 0 || Columns(p, k, names, units, sizeof(names))) bad = 1;
      for (int a = 0; a < 2 && !bad; a++) {
        const char *val = a ? units : names;
        hid_t       attr;
        H5Tset_size(at, strlen(val) + 1);
        attr = H5Acreate2(d, a ? "units" : "columns", at, as, H5P_DEFAULT, H5P_DEFAULT);
        if (attr < 0 || H5Awrite(attr, at, val) < 0) bad = 1;
        if (attr >= 0) H5Aclose(attr);
      }
      H5Tclose(at);
      H5Sclose(as);
      H5Pclose(pl);
      H5Sclose(sp);
      tb->nh5 = 0;
    }
    if (d < 0 || bad) {
      bad = 1;
      break;
    }
    dims[0]  = (hsize_t)tb->nh5 + (hsize_t)tb->nrows;
    dims[1]  = (hsize_t)tb->ncol;
    start[0] = (hsize_t)tb->nh5;
    start[1] = 0;
    count[0] = (hsize_t)tb->nrows;
    count[1] = dims[1];
    if (H5Dset_extent(d, dims) < 0) bad = 1;
    fs = H5Dget_space(d);
    ms = H5Screate_simple(2, count, NULL);
    if (bad || fs < 0 || ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, tb->rows) < 0) bad = 1;
    if (ms >= 0) H5Sclose(ms);
    if (fs >= 0) H5Sclose(fs);
    H5Dclose(d);
    if (!bad) {
      tb->nh5 += tb->nrows;
      tb->nrows = 0;
    }
  }
  if (H5Fclose(fid) < 0) bad = 1;
  return bad ? -1 : 0;
}

PetscErrorCode SphProbesFlush(SphProbes *p)
{
  int err = 0;

  PetscFunctionBeginUser;
  if (!p->active) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_Output, 0, 0, 0, 0));
  if (p->rank == 0) err = WriteH5(p);
  p->pending = 0;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, p->comm));
  PetscCall(PetscLogEventEnd(SPH_Output, 0, 0, 0, 0));
  PetscCheck(!err, p->comm, PETSC_ERR_FILE_WRITE, "Cannot write %s/probes.h5", p->dir);
  PetscFunctionReturn(0);
}

PetscErrorCode SphProbesDestroy(SphProbes *p)
{
  PetscFunctionBeginUser;
  for (int k = 0; k < SPH_PROBES_NTABLE; k++) {
    if (p->tab[k].csv) (void)fclose(p->tab[k].csv);
    free(p->tab[k].rows);
    p->tab[k].csv  = NULL;
    p->tab[k].rows = NULL;
  }
  PetscCall(PetscFree2(p->buf, p->rbuf));
  PetscCall(PetscFree2(p->qF, p->qM));
  PetscFunctionReturn(0);
}
