/* Probes (probes.h): gauges, pressure and velocity probes, wall probes and wall forces, sampled on
   the owning ranks, reduced once per sample and written by rank 0 as CSV rows. */
#include <sphdem/probes.h>
#include <sphdem/log.h>
#include <sphdem/vec3.h>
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
  PetscCall(PetscOptionsRealArray(name, help, "SphProbesSetFromOptions", v, &n, &set));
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
  PetscCall(PetscOptionsRealArray("-wall_forces_point", "Point the moments of -wall_forces are taken about, x,y,z [m] (default 0,0,0)", "SphProbesSetFromOptions", p->xo, &n, &set));
  PetscCall(PetscOptionsReal("-probe_interval", "Simulated time between probe samples [s] (0: every step)", "SphProbesSetFromOptions", p->interval, &p->interval, NULL));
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

static const char *WallName(PetscInt w, PetscInt ntank, char buf[], size_t len)
{
  static const char *tank[] = {"floor", "wall_x0", "wall_x1", "wall_y0", "wall_y1"};
  if (w < ntank) return tank[w];
  (void)snprintf(buf, len, "obstacle%d", (int)(w - ntank));
  return buf;
}

/* Open D/name (rank 0) and write its header unless appending to a file that has one; the error, if
   any, reaches every rank. */
static PetscErrorCode OpenCSV(SphProbes *p, const char *dir, const char *name, PetscBool append, FILE **fp, PetscErrorCode (*header)(SphProbes *, FILE *))
{
  int  err = 0;
  char path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", dir, name));
  if (p->rank == 0) {
    FILE *f = fopen(path, append ? "a" : "w");
    if (!f) err = errno ? errno : EIO;
    else if (!append || ftell(f) == 0) {
      PetscCall(header(p, f));
      if (ferror(f)) err = EIO;
    }
    *fp = f;
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, p->comm));
  PetscCheck(!err, p->comm, PETSC_ERR_FILE_OPEN, "Cannot write %s: %s", path, strerror(err));
  PetscFunctionReturn(0);
}

static PetscErrorCode HeaderGauges(SphProbes *p, FILE *f)
{
  PetscFunctionBeginUser;
  fprintf(f, "t [s],step [-]");
  for (PetscInt k = 0; k < p->ngauge; k++) fprintf(f, ",gauge%d_z [m]", (int)k);
  fprintf(f, "\n");
  PetscFunctionReturn(0);
}
static PetscErrorCode HeaderProbes(SphProbes *p, FILE *f)
{
  PetscFunctionBeginUser;
  fprintf(f, "t [s],step [-]");
  for (PetscInt k = 0; k < p->nprobe; k++) fprintf(f, ",probe%d_p [Pa],probe%d_u [m/s],probe%d_v [m/s],probe%d_w [m/s],probe%d_sum [-]", (int)k, (int)k, (int)k, (int)k, (int)k);
  fprintf(f, "\n");
  PetscFunctionReturn(0);
}
static PetscErrorCode HeaderWallProbes(SphProbes *p, FILE *f)
{
  PetscFunctionBeginUser;
  fprintf(f, "t [s],step [-]");
  for (PetscInt k = 0; k < p->nwprobe; k++) fprintf(f, ",wprobe%d_p [Pa],wprobe%d_sum [-]", (int)k, (int)k);
  fprintf(f, "\n");
  PetscFunctionReturn(0);
}
static PetscErrorCode HeaderWallForces(SphProbes *p, FILE *f)
{
  char buf[32];

  PetscFunctionBeginUser;
  fprintf(f, "t [s],step [-]");
  for (PetscInt w = 0; w < p->nwall; w++) {
    const char *nm = WallName(w, p->ntank, buf, sizeof(buf));
    fprintf(f, ",%s_Fx [N],%s_Fy [N],%s_Fz [N],%s_Mx [N m],%s_My [N m],%s_Mz [N m]", nm, nm, nm, nm, nm, nm);
  }
  fprintf(f, "\n");
  PetscFunctionReturn(0);
}

PetscErrorCode SphProbesSetUp(SphProbes *p, const SphScene *sc, const SphFluid *fl, const SphBoundary *bd, SphIO io, PetscBool restarting)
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
  if (p->ngauge) PetscCall(OpenCSV(p, dir, "gauges.csv", restarting, &p->fg, HeaderGauges));
  if (p->nprobe) PetscCall(OpenCSV(p, dir, "probes.csv", restarting, &p->fp, HeaderProbes));
  if (p->nwprobe) PetscCall(OpenCSV(p, dir, "wall_probes.csv", restarting, &p->fwp, HeaderWallProbes));
  if (p->wall_forces) PetscCall(OpenCSV(p, dir, "wall_forces.csv", restarting, &p->fwf, HeaderWallForces));
  p->next = 0;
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

static void WriteRow(FILE *fp, PetscReal t, PetscInt step, PetscInt n, const PetscReal *v)
{
  fprintf(fp, "%.12g,%" PetscInt_FMT, (double)t, step);
  for (PetscInt k = 0; k < n; k++) fprintf(fp, ",%.12g", (double)v[k]);
  fprintf(fp, "\n");
  fflush(fp); /* a row per sample is cheap beside a step; a killed run keeps its rows */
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
    if (p->fg) {
      for (PetscInt k = 0; k < p->ngauge; k++) row[k] = GaugeHeight(p, gq + k * p->nz);
      WriteRow(p->fg, t, step, p->ngauge, row);
      bad |= ferror(p->fg);
    }
    if (p->fp) {
      for (PetscInt k = 0; k < p->nprobe; k++) {
        const PetscReal S = (PetscReal)pq[5 * k] / p->qf;
        /* Shepard: the sums over S; no water within the support: zeros */
        row[5 * k] = S > 0 ? (PetscReal)pq[5 * k + 1] / p->qp / S : 0;
        for (int d = 0; d < 3; d++) row[5 * k + 1 + d] = S > 0 ? (PetscReal)pq[5 * k + 2 + d] / p->qv / S : 0;
        row[5 * k + 4] = S;
      }
      WriteRow(p->fp, t, step, 5 * p->nprobe, row);
      bad |= ferror(p->fp);
    }
    if (p->fwp) {
      for (PetscInt k = 0; k < p->nwprobe; k++) {
        row[2 * k]     = WallProbePressure(p, wq + SPH_PROBES_WALL_NQ * k);
        row[2 * k + 1] = (PetscReal)wq[SPH_PROBES_WALL_NQ * k] / p->qf;
      }
      WriteRow(p->fwp, t, step, 2 * p->nwprobe, row);
      bad |= ferror(p->fwp);
    }
    if (p->fwf) {
      for (PetscInt w = 0; w < p->nwall; w++)
        for (int d = 0; d < 3; d++) {
          row[6 * w + d]     = (PetscReal)fq[6 * w + d] / p->qF[w];
          row[6 * w + 3 + d] = (PetscReal)fq[6 * w + 3 + d] / p->qM[w];
        }
      WriteRow(p->fwf, t, step, 6 * p->nwall, row);
      bad |= ferror(p->fwf);
    }
    p->failed = bad ? 1 : 0; /* every rank learns it from the next sample's reduction */
  }
  PetscCall(PetscLogEventEnd(SPH_Probes, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SphProbesDestroy(SphProbes *p)
{
  FILE *fs[4] = {p->fg, p->fp, p->fwp, p->fwf};

  PetscFunctionBeginUser;
  for (int k = 0; k < 4; k++)
    if (fs[k]) (void)fclose(fs[k]);
  p->fg = p->fp = p->fwp = p->fwf = NULL;
  PetscCall(PetscFree2(p->buf, p->rbuf));
  PetscCall(PetscFree2(p->qF, p->qM));
  PetscFunctionReturn(0);
}
