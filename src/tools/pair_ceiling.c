/* The arithmetic ceiling of the WCSPH pair terms on one core: what a plain loop over precomputed
   neighbour lists, on a lattice of particles that fits the caches, evaluates per second, in double
   and in single precision. It is the yardstick of the solver's own pair sweep (fluid.c), which reads
   cell lists instead, filters by distance and also carries the boundary, diffusion and shifting
   terms: job_scripts/bench_pairs.sh prints the ratio.

   Two loops, each over the same terms (continuity, eq. 4; pressure and Monaghan's artificial
   viscosity, eq. 5; Lo and Shao's laminar viscosity; the XSPH sum, eq. 7), Wendland C2 kernel:
   - gather: every particle sums over its full neighbour list, each pair evaluated twice (once per
     particle); no write but to the particle itself;
   - symmetric: every pair once (j > i), its terms added to both particles, as sphdem's sweep does.
   Rates are given in pair interactions per second (an unordered pair counted once), so the two
   loops and the solver's "pair interactions/s" compare directly.

   Usage: sphdem_pair_ceiling [-n 24] [-hfac 1.0] [-repeat 0] [-seconds 2]
   (-n: particles per lattice side, -hfac: h = hfac sqrt(3) dp as T1's setting (b); -repeat 0: as
   many sweeps as fill -seconds). */
#include <petscsys.h>
#include <petsctime.h>

typedef struct {
  PetscInt  n, nnz;
  PetscInt *off, *nbr;       /* full lists: neighbours of i in nbr[off[i], off[i+1]) */
  PetscInt *hoff, *hnbr;     /* half lists: the neighbours j > i */
  double   *x, *v, *rho, *P; /* [3n], [3n], [n], [n] (P = p / rho^2) */
  double    h, support, m, alphac0, nu4, eta2;
} Lattice;

/* A cubic lattice of n^3 particles, spacing 1, displaced by up to 0.1 by a fixed sequence (so that
   no two distances are equal), with a velocity and a density field that vary in space. */
static PetscErrorCode LatticeCreate(PetscInt n, double hfac, Lattice *L)
{
  const double sq3 = 1.7320508075688772;
  uint64_t     s   = 88172645463325252ull;
  PetscInt     N   = n * n * n;

  PetscFunctionBeginUser;
  L->n       = N;
  L->h       = hfac * sq3;
  L->support = 2 * L->h;
  L->m       = 1000.0;
  L->alphac0 = 0.1 * 30.0;
  L->nu4     = 4e-6;
  L->eta2    = 0.01 * L->h * L->h;
  PetscCall(PetscMalloc4(3 * N, &L->x, 3 * N, &L->v, N, &L->rho, N, &L->P));
  for (PetscInt k = 0, i = 0; k < n; k++)
    for (PetscInt j = 0; j < n; j++)
      for (PetscInt l = 0; l < n; l++, i++) {
        const PetscInt c[3] = {l, j, k};
        for (int d = 0; d < 3; d++) {
          s ^= s << 13;
          s ^= s >> 7;
          s ^= s << 17;
          L->x[3 * i + d] = c[d] + 0.1 * ((double)(s >> 11) / 9007199254740992.0 - 0.5);
          L->v[3 * i + d] = 0.01 * PetscSinReal(0.3 * c[(d + 1) % 3]);
        }
        L->rho[i] = 1000.0 * (1 + 1e-3 * PetscCosReal(0.2 * k));
        L->P[i]   = 9.81 * (n - k) / L->rho[i];
      }
  /* neighbour lists by brute force over a cell grid of the support */
  {
    const PetscInt nc = (PetscInt)(n / L->support) + 2;
    /* room for the neighbours of a unit lattice within the support, with a margin for the jitter */
    const PetscInt per = (PetscInt)(4.0 / 3.0 * PETSC_PI * PetscPowReal(L->support + 0.2, 3)) + 8;
    PetscInt      *head, *next, cnt = 0, hcnt = 0, cap = per * N, hcap = per * N / 2 + N;
    PetscCall(PetscMalloc2(nc * nc * nc, &head, N, &next));
    for (PetscInt c = 0; c < nc * nc * nc; c++) head[c] = -1;
    for (PetscInt i = 0; i < N; i++) {
      PetscInt c[3];
      for (int d = 0; d < 3; d++) c[d] = (PetscInt)((L->x[3 * i + d] + 0.5) / L->support);
      const PetscInt cell = (c[2] * nc + c[1]) * nc + c[0];
      next[i]             = head[cell];
      head[cell]          = i;
    }
    PetscCall(PetscMalloc4(N + 1, &L->off, cap, &L->nbr, N + 1, &L->hoff, hcap, &L->hnbr));
    for (PetscInt i = 0; i < N; i++) {
      PetscInt c[3];
      L->off[i]  = cnt;
      L->hoff[i] = hcnt;
      for (int d = 0; d < 3; d++) c[d] = (PetscInt)((L->x[3 * i + d] + 0.5) / L->support);
      for (PetscInt dz = -1; dz <= 1; dz++)
        for (PetscInt dy = -1; dy <= 1; dy++)
          for (PetscInt dx = -1; dx <= 1; dx++) {
            const PetscInt cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
            if (cx < 0 || cy < 0 || cz < 0 || cx >= nc || cy >= nc || cz >= nc) continue;
            for (PetscInt j = head[(cz * nc + cy) * nc + cx]; j >= 0; j = next[j]) {
              double r2 = 0;
              if (j == i) continue;
              for (int d = 0; d < 3; d++) r2 += PetscSqr(L->x[3 * i + d] - L->x[3 * j + d]);
              if (r2 >= L->support * L->support) continue;
              PetscCheck(cnt < cap && hcnt < hcap, PETSC_COMM_SELF, PETSC_ERR_PLIB, "neighbour list overflow: lower -hfac");
              L->nbr[cnt++] = j;
              if (j > i) L->hnbr[hcnt++] = j;
            }
          }
    }
    L->off[N]  = cnt;
    L->hoff[N] = hcnt;
    L->nnz     = hcnt;
    PetscCall(PetscFree2(head, next));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode LatticeDestroy(Lattice *L)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree4(L->x, L->v, L->rho, L->P));
  PetscCall(PetscFree4(L->off, L->nbr, L->hoff, L->hnbr));
  PetscFunctionReturn(0);
}

/* The loops, once per real type T: gather (full lists, SYM 0) and symmetric (half lists, SYM 1:
   each pair's terms also go to j). The kernel: Wendland C2, W = a (1 - q/2)^4 (2q + 1),
   F = (1/r) dW/dr = -5 a (1 - q/2)^3 / h^2, q = r/h. */
#define PAIR_LOOP(T, NAME, SQRT, OFF, NBR, SYM)                                                                                                 \
  static void NAME(const Lattice *L, const T *x, const T *v, const T *rho, const T *P, T *acc, T *drho, T *xs)                                  \
  {                                                                                                                                             \
    const T ih = (T)(1.0 / L->h), aW = (T)(21.0 / (16.0 * PETSC_PI * L->h * L->h * L->h)), s2 = (T)(L->support * L->support);                   \
    const T m = (T)L->m, ac = (T)L->alphac0, nu4 = (T)L->nu4, eta2 = (T)L->eta2, h = (T)L->h;                                                   \
    if (SYM) {                                                                                                                                  \
      for (PetscInt i = 0; i < 3 * L->n; i++) acc[i] = xs[i] = 0;                                                                               \
      for (PetscInt i = 0; i < L->n; i++) drho[i] = 0;                                                                                          \
    }                                                                                                                                           \
    for (PetscInt i = 0; i < L->n; i++) {                                                                                                       \
      const T xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2], ui = v[3 * i], vi = v[3 * i + 1], wi = v[3 * i + 2], ri = rho[i], Pi = P[i]; \
      T       ax = 0, ay = 0, az = 0, dr = 0, sx = 0, sy = 0, sz = 0;                                                                           \
      for (PetscInt k = L->OFF[i]; k < L->OFF[i + 1]; k++) {                                                                                    \
        const PetscInt j  = L->NBR[k];                                                                                                          \
        const T        dx = xi - x[3 * j], dy = yi - x[3 * j + 1], dz = zi - x[3 * j + 2], r2 = dx * dx + dy * dy + dz * dz;                    \
        if (r2 >= s2) continue;                                                                                                                 \
        const T r = SQRT(r2), q = r * ih, t = 1 - (T)0.5 * q, t3 = t * t * t;                                                                   \
        const T W = aW * t3 * t * (2 * q + 1), F = -5 * aW * t3 * ih * ih;                                                                      \
        const T du = ui - v[3 * j], dv = vi - v[3 * j + 1], dw = wi - v[3 * j + 2], vdr = du * dx + dv * dy + dw * dz;                          \
        const T irs = 1 / (ri + rho[j]), mu = h * vdr / (r2 + eta2);                                                                            \
        T       pij = Pi + P[j];                                                                                                                \
        if (vdr < 0) pij -= ac * mu * 2 * irs;                                                                                                  \
        const T l = nu4 * F * irs, c = m * W * 2 * irs, d = m * vdr * F;                                                                        \
        const T fx = m * (l * du - pij * F * dx), fy = m * (l * dv - pij * F * dy), fz = m * (l * dw - pij * F * dz);                           \
        dr += d;                                                                                                                                \
        ax += fx;                                                                                                                               \
        ay += fy;                                                                                                                               \
        az += fz;                                                                                                                               \
        sx -= c * du;                                                                                                                           \
        sy -= c * dv;                                                                                                                           \
        sz -= c * dw;                                                                                                                           \
        if (SYM) {                                                                                                                              \
          drho[j] += d;                                                                                                                         \
          acc[3 * j] -= fx;                                                                                                                     \
          acc[3 * j + 1] -= fy;                                                                                                                 \
          acc[3 * j + 2] -= fz;                                                                                                                 \
          xs[3 * j] += c * du;                                                                                                                  \
          xs[3 * j + 1] += c * dv;                                                                                                              \
          xs[3 * j + 2] += c * dw;                                                                                                              \
        }                                                                                                                                       \
      }                                                                                                                                         \
      acc[3 * i]     = (SYM ? acc[3 * i] : 0) + ax;                                                                                             \
      acc[3 * i + 1] = (SYM ? acc[3 * i + 1] : 0) + ay;                                                                                         \
      acc[3 * i + 2] = (SYM ? acc[3 * i + 2] : 0) + az;                                                                                         \
      drho[i]        = (SYM ? drho[i] : 0) + dr;                                                                                                \
      xs[3 * i]      = (SYM ? xs[3 * i] : 0) + sx;                                                                                              \
      xs[3 * i + 1]  = (SYM ? xs[3 * i + 1] : 0) + sy;                                                                                          \
      xs[3 * i + 2]  = (SYM ? xs[3 * i + 2] : 0) + sz;                                                                                          \
    }                                                                                                                                           \
  }
#define PAIR_LOOPS(T, SUFFIX, SQRT)                \
  PAIR_LOOP(T, Gather_##SUFFIX, SQRT, off, nbr, 0) \
  PAIR_LOOP(T, Symmetric_##SUFFIX, SQRT, hoff, hnbr, 1)
PAIR_LOOPS(double, d, sqrt)
PAIR_LOOPS(float, f, sqrtf)

typedef void (*PairLoopD)(const Lattice *, const double *, const double *, const double *, const double *, double *, double *, double *);
typedef void (*PairLoopF)(const Lattice *, const float *, const float *, const float *, const float *, float *, float *, float *);

/* Time a loop: as many sweeps as fill `seconds` (or `repeat`); returns pair interactions per second
   and a checksum of the results (so that the work cannot be optimised away). */
#define TIME_LOOP(T, LOOP, L, x, v, rho, P, acc, drho, xs, repeat, seconds, rate, sum)                         \
  do {                                                                                                         \
    PetscLogDouble t0, t1;                                                                                     \
    PetscInt       k = 0;                                                                                      \
    LOOP(L, x, v, rho, P, acc, drho, xs); /* warm the caches */                                                \
    PetscCall(PetscTime(&t0));                                                                                 \
    do {                                                                                                       \
      LOOP(L, x, v, rho, P, acc, drho, xs);                                                                    \
      k++;                                                                                                     \
      PetscCall(PetscTime(&t1));                                                                               \
    } while (repeat ? k < repeat : t1 - t0 < seconds);                                                         \
    rate = (double)k * (double)(L)->nnz / (t1 - t0);                                                           \
    sum  = 0;                                                                                                  \
    for (PetscInt i = 0; i < (L)->n; i++) sum += (double)acc[3 * i + 2] + (double)drho[i] + (double)xs[3 * i]; \
  } while (0)

int main(int argc, char **argv)
{
  Lattice   L;
  PetscInt  n = 24, repeat = 0;
  PetscReal hfac = 1.0, seconds = 2.0;
  double   *acc, *drho, *xs, rate[4], sum[4];
  float    *xf, *vf, *rf, *Pf, *af, *df, *sf;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Arithmetic ceiling of the WCSPH pair terms on one core\n"));
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Pair ceiling options", NULL);
  PetscCall(PetscOptionsInt("-n", "Particles per side of the lattice [-]", NULL, n, &n, NULL));
  PetscCall(PetscOptionsReal("-hfac", "h = hfac sqrt(3) dp [-]", NULL, hfac, &hfac, NULL));
  PetscCall(PetscOptionsInt("-repeat", "Sweeps per loop (0: as many as fill -seconds) [-]", NULL, repeat, &repeat, NULL));
  PetscCall(PetscOptionsReal("-seconds", "Time per loop [s]", NULL, seconds, &seconds, NULL));
  PetscOptionsEnd();
  PetscCheck(n >= 4 && n <= 200, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-n must be in [4, 200], got %" PetscInt_FMT, n);
  PetscCheck(hfac >= 0.5 && hfac <= 2.0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-hfac must be in [0.5, 2], got %g", (double)hfac);
  PetscCheck(repeat >= 0 && seconds > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-repeat must be >= 0 and -seconds positive");
  PetscCall(LatticeCreate(n, hfac, &L));
  PetscCall(PetscMalloc3(3 * L.n, &acc, L.n, &drho, 3 * L.n, &xs));
  PetscCall(PetscMalloc7(3 * L.n, &xf, 3 * L.n, &vf, L.n, &rf, L.n, &Pf, 3 * L.n, &af, L.n, &df, 3 * L.n, &sf));
  for (PetscInt i = 0; i < 3 * L.n; i++) {
    xf[i] = (float)L.x[i];
    vf[i] = (float)L.v[i];
  }
  for (PetscInt i = 0; i < L.n; i++) {
    rf[i] = (float)L.rho[i];
    Pf[i] = (float)L.P[i];
  }
  TIME_LOOP(double, Gather_d, &L, L.x, L.v, L.rho, L.P, acc, drho, xs, repeat, seconds, rate[0], sum[0]);
  TIME_LOOP(float, Gather_f, &L, xf, vf, rf, Pf, af, df, sf, repeat, seconds, rate[1], sum[1]);
  TIME_LOOP(double, Symmetric_d, &L, L.x, L.v, L.rho, L.P, acc, drho, xs, repeat, seconds, rate[2], sum[2]);
  TIME_LOOP(float, Symmetric_f, &L, xf, vf, rf, Pf, af, df, sf, repeat, seconds, rate[3], sum[3]);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Pair ceiling: %" PetscInt_FMT " particles, h = %g sqrt(3) dp, %.1f neighbours per particle, one core\n", L.n, (double)hfac, 2.0 * (double)L.nnz / (double)L.n));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  gather (each pair twice)    double %.3e  single %.3e pair interactions/s\n", rate[0], rate[1]));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  symmetric (each pair once)  double %.3e  single %.3e pair interactions/s\n", rate[2], rate[3]));
  /* both loops sum the same terms: their results agree to round-off, or a loop is wrong */
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  checksums %.9e %.9e (double), %.6e %.6e (single)\n", sum[0], sum[2], sum[1], sum[3]));
  PetscCheck(PetscAbsReal(sum[0] - sum[2]) <= 1e-9 * (PetscAbsReal(sum[0]) + 1) && PetscAbsReal(sum[1] - sum[0]) <= 1e-3 * (PetscAbsReal(sum[0]) + 1), PETSC_COMM_WORLD, PETSC_ERR_PLIB, "the loops disagree: checksums %g %g %g %g", sum[0], sum[1],
             sum[2], sum[3]);
  PetscCall(PetscFree3(acc, drho, xs));
  PetscCall(PetscFree7(xf, vf, rf, Pf, af, df, sf));
  PetscCall(LatticeDestroy(&L));
  PetscCall(PetscFinalize());
  return 0;
}
