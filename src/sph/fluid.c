#include <string.h>
#include <math.h>
#include <sphdem/fluid.h>
#include <sphdem/options.h>
#include <sphdem/log.h>
#include <sphdem/particles.h>

PetscErrorCode SphFluidSetFromOptions(SphFluid *fl, const SphScheme *sc, MPI_Comm comm)
{
  PetscBool set;

  PetscFunctionBeginUser;
  fl->comm        = comm;
  fl->ktype       = SPH_KERNEL_WENDLAND;
  fl->hfac        = 1.2;
  fl->rho0        = 1000.0;
  fl->gamma       = 7.0;
  fl->c0          = -1;
  fl->vref        = -1;
  fl->c0_factor   = 10.0;
  fl->nu          = 1.0e-6;
  fl->scheme      = sc->type;
  fl->alpha       = sc->alpha;
  fl->eps         = sc->eps;
  fl->dd          = sc->dd;
  fl->delta       = sc->delta;
  fl->speed_bound = 1.0;
  PetscOptionsBegin(comm, NULL, "Fluid (WCSPH) options", NULL);
  PetscCall(PetscOptionsEnum("-sph_kernel", "Smoothing kernel: wendland (paper eq. 3) or cubic spline", "SphFluidSetFromOptions", SphKernelTypes, (PetscEnum)fl->ktype, (PetscEnum *)&fl->ktype, NULL));
  PetscCall(SphOptionsReal("-sph_hfac", "Smoothing length factor: h = hfac sqrt(3) dp [-]", "SphFluidSetFromOptions", fl->hfac, &fl->hfac, NULL));
  PetscCall(SphOptionsReal("-sph_rho0", "Reference density rho0 [kg/m^3]", "SphFluidSetFromOptions", fl->rho0, &fl->rho0, NULL));
  PetscCall(SphOptionsReal("-sph_gamma", "Tait exponent gamma (eq. 6) [-]", "SphFluidSetFromOptions", fl->gamma, &fl->gamma, NULL));
  PetscCall(SphOptionsReal("-sph_c0", "Sound speed c0 [m/s] (default: c0_factor * vref)", "SphFluidSetFromOptions", fl->c0, &fl->c0, &set));
  PetscCheck(!set || fl->c0 > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_c0 must be positive [m/s], got %g", (double)fl->c0);
  PetscCall(SphOptionsReal("-sph_vref", "Reference flow speed for the sound speed [m/s] (default 2 sqrt(g H), H the deepest water)", "SphFluidSetFromOptions", fl->vref, &fl->vref, &set));
  PetscCheck(!set || fl->vref > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_vref must be positive [m/s], got %g", (double)fl->vref);
  PetscCall(SphOptionsReal("-sph_c0_factor", "Sound speed over the reference speed [-]", "SphFluidSetFromOptions", fl->c0_factor, &fl->c0_factor, NULL));
  PetscCall(SphOptionsReal("-sph_nu", "Kinematic viscosity of the laminar term (eq. 5) [m^2/s]; 0 turns it off", "SphFluidSetFromOptions", fl->nu, &fl->nu, NULL));
  PetscCall(SphOptionsReal("-sph_visc_alpha", "Monaghan artificial viscosity alpha [-]; 0 turns it off", "SphFluidSetFromOptions", fl->alpha, &fl->alpha, NULL));
  PetscCall(SphOptionsReal("-sph_xsph_eps", "XSPH coefficient epsilon (eq. 7) [-]; 0 turns it off", "SphFluidSetFromOptions", fl->eps, &fl->eps, NULL));
  PetscCall(PetscOptionsEnum("-sph_density_diffusion", "Density diffusion: none, molteni (Molteni-Colagrossi), fourtakas (without the hydrostatic part)", "SphFluidSetFromOptions", SphDiffusionTypes, (PetscEnum)fl->dd, (PetscEnum *)&fl->dd, NULL));
  PetscCall(SphOptionsReal("-sph_delta", "Density diffusion coefficient delta [-]", "SphFluidSetFromOptions", fl->delta, &fl->delta, NULL));
  PetscOptionsEnd();
  PetscCheck(fl->hfac >= 0.5 && fl->hfac <= 3.0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_hfac must be in [0.5, 3], got %g", (double)fl->hfac);
  PetscCheck(fl->rho0 > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_rho0 must be positive [kg/m^3], got %g", (double)fl->rho0);
  PetscCheck(fl->gamma >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_gamma must be >= 1, got %g", (double)fl->gamma);
  PetscCheck(fl->c0_factor > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_c0_factor must be positive, got %g", (double)fl->c0_factor);
  PetscCheck(fl->nu >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_nu must be >= 0 [m^2/s], got %g", (double)fl->nu);
  PetscCheck(fl->alpha >= 0 && fl->alpha <= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_visc_alpha must be in [0, 2], got %g", (double)fl->alpha);
  PetscCheck(fl->eps >= 0 && fl->eps <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_xsph_eps must be in [0, 1], got %g", (double)fl->eps);
  PetscCheck(fl->delta >= 0 && fl->delta <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_delta must be in [0, 1], got %g", (double)fl->delta);
  PetscFunctionReturn(0);
}

PetscErrorCode SphFluidSetUp(SphFluid *fl, PetscReal dp, PetscReal depth, const PetscReal g[3], PetscBool active)
{
  PetscFunctionBeginUser;
  fl->active = active;
  fl->dp     = dp;
  fl->h      = fl->hfac * PetscSqrtReal(3.0) * dp;
  for (int d = 0; d < 3; d++) fl->g[d] = g[d];
  fl->gmag = PetscSqrtReal(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (!active && fl->c0 <= 0) fl->c0 = 1.0; /* no water: only the kernel support is used (cell size) */
  if (fl->c0 <= 0) {
    if (fl->vref <= 0) fl->vref = 2.0 * PetscSqrtReal(PetscMax(fl->gmag * depth, 0.0));
    PetscCheck(fl->vref > 0, fl->comm, PETSC_ERR_ARG_WRONGSTATE, "Cannot derive the sound speed: no water depth or no gravity; give -sph_c0 or -sph_vref");
    fl->c0 = fl->c0_factor * fl->vref;
  }
  fl->B    = fl->c0 * fl->c0 * fl->rho0 / fl->gamma;
  fl->eta2 = 0.01 * fl->h * fl->h;
  {
    /* The XSPH quantum. A particle's correction is bounded by eps sum_j m_j W 2/(rho_i + rho_j) |v_j - v_i|:
       the sum of weights is about 1 (below 4 within the guard's densities), and the speeds stay below
       speed_bound c0 (twice that in a predictor's state), so |xsph| < 16 eps speed_bound c0 =: X.
       With X q <= 2^30 the integer sums have a factor of 2 to spare. The quantum is 2.4e-7 m/s in
       the paper's tank (c0 = 22.7 m/s), 4.8e-7 m/s in T1 (33.7 m/s). */
    const PetscReal X = 16.0 * fl->eps * PetscMax(fl->speed_bound, 1.0) * fl->c0;
    int             e = 0;
    fl->xsph_q        = 1.0;
    if (X > 0) {
      (void)frexp(1073741824.0 / X, &e); /* 2^30 / X = f 2^e, f in [0.5, 1) */
      fl->xsph_q = ldexp(1.0, e - 1);
    }
    fl->xsph_unit = 1.0 / fl->xsph_q;
  }
  {
    /* The shifting sums' quanta (shifting.h): a pair's term of grad C is below |V F r| <= 2 dp^3
       4.2 / h^4 (V <= 2 dp^3 within the guard's densities, |F| r <= 4.2 / h^4 for both kernels),
       its term of div r below 2 dp^3 17 / h^3; each term gets 2^40 quanta, so a sum of a few hundred
       stays far inside an int64_t and each term is kept to 1e-12 of that bound. */
    const PetscReal bound[2] = {2.0 * dp * dp * dp * 4.2 / PetscPowReal(fl->h, 4), 2.0 * dp * dp * dp * 17.0 / PetscPowReal(fl->h, 3)};
    for (int k = 0; k < 2; k++) {
      int e;
      (void)frexp(bound[k], &e); /* bound = f 2^e, f in [0.5, 1) */
      fl->shift_unit[k] = ldexp(1.0, e - 40);
    }
  }
  PetscCall(SphKernelSetUp(&fl->kernel, fl->ktype, fl->h));
  PetscFunctionReturn(0);
}

PetscErrorCode SphFluidView(SphFluid *fl, PetscViewer v)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(v, "Fluid: WCSPH, %s kernel, h = %.4g m (hfac %.3g), rho0 = %g kg/m^3, c0 = %.4g m/s, gamma = %g, B = %.4g Pa\n", SphKernelTypes[fl->ktype], (double)fl->h, (double)fl->hfac, (double)fl->rho0, (double)fl->c0,
                                   (double)fl->gamma, (double)fl->B));
  PetscCall(PetscViewerASCIIPrintf(v, "  laminar nu = %g m^2/s, artificial viscosity alpha = %g, XSPH eps = %g, density diffusion %s (delta %g)\n", (double)fl->nu, (double)fl->alpha, (double)fl->eps, SphDiffusionTypes[fl->dd], (double)fl->delta));
  PetscFunctionReturn(0);
}

PetscErrorCode SphFluidDestroy(SphFluid *fl)
{
  PetscFunctionBeginUser;
  for (int s = 0; s < 2; s++) {
    PetscCall(PetscFree5(fl->acc[s], fl->drho[s], fl->xsph[s], fl->P[s], fl->ir[s]));
    PetscCall(PetscFree3(fl->xf[s], fl->yf[s], fl->zf[s]));
    fl->cap[s] = 0;
  }
  PetscCall(PetscFree5(fl->jl, fl->mk, fl->gscr, fl->gxscr, fl->gshscr));
  PetscCall(PetscFree2(fl->nfl, fl->cellpairs));
  PetscCall(PetscFree2(fl->shift, fl->shiftq));
  fl->shcap = 0;
  fl->jlcap = fl->wetcap = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphFluidReserve(SphFluid *fl, PetscInt s, PetscInt n)
{
  PetscFunctionBeginUser;
  if (n <= fl->cap[s] && fl->P[s]) PetscFunctionReturn(0);
  PetscCall(PetscFree5(fl->acc[s], fl->drho[s], fl->xsph[s], fl->P[s], fl->ir[s]));
  PetscCall(PetscFree3(fl->xf[s], fl->yf[s], fl->zf[s]));
  fl->cap[s] = n + n / 50 + 64;
  {
    const PetscInt nr = s == 0 ? fl->cap[s] : 0; /* ghosts carry no rates (fluid.h) */
    PetscCall(PetscMalloc5(3 * nr, &fl->acc[s], nr, &fl->drho[s], 3 * nr, &fl->xsph[s], fl->cap[s], &fl->P[s], fl->cap[s], &fl->ir[s]));
  }
  PetscCall(PetscMalloc3(fl->cap[s], &fl->xf[s], fl->cap[s], &fl->yf[s], fl->cap[s], &fl->zf[s]));
  PetscFunctionReturn(0);
}

PetscReal SphFluidHydrostaticDensity(const SphFluid *fl, PetscReal depth)
{
  if (depth <= 0) return fl->rho0;
  return fl->rho0 * PetscPowReal(1.0 + fl->rho0 * fl->gmag * depth / fl->B, 1.0 / fl->gamma);
}

PetscReal SphFluidStableDt(const SphFluid *fl, PetscReal amax, PetscReal mumax, PetscReal cfl)
{
  PetscReal dt = fl->h / (fl->c0 + mumax);
  if (amax > 0) dt = PetscMin(dt, PetscSqrtReal(fl->h / amax));
  if (fl->nu > 0) dt = PetscMin(dt, 0.125 * fl->h * fl->h / fl->nu);
  return cfl * dt;
}

/* ---------------------------------------------------------------------------------------------
   The pair sweep. Each pair within 2h is visited once (half stencil, i < j inside a cell) and
   updates both particles. Which terms exist is decided before the sweep: the kernel and the term
   flags are compile-time constants of each instantiation below, so the hot loop has no branch on
   options. */
#define SWEEP_AV   1
#define SWEEP_LAM  2
#define SWEEP_XSPH 4
/* bits 3-4: density diffusion 0 none, 1 Molteni-Colagrossi, 2 Fourtakas */
#define SWEEP_DDBITS(fl) (((fl) >> 3) & 3)
#define SWEEP_MU         32 /* track max mu for the acoustic time-step limit (first evaluation of a step) */
#define SWEEP_SHIFT      64 /* the particle shifting sums (shifting.h), at a step's midpoint evaluation only */

/* A pair's XSPH term in quanta, rounded to the nearest integer, ties to even (so round(-x) =
   -round(x)): adding 1.5 2^52 leaves round(x) in the low 32 bits of the double, for |x| < 2^31,
   without a conversion instruction. */
static inline uint32_t XSPHQuanta(PetscReal x)
{
  const double y = x + 6755399441055744.0;
  uint64_t     u;
  memcpy(&u, &y, sizeof(u));
  return (uint32_t)u;
}

typedef struct {
  SphKernel k;
  PetscReal support2, h, eta2, alphac0, nu4, xq, dd2, rho0, gB[3], hc1, sgq, sdq;
  float     support2f;
} SweepConst;

typedef struct {
  PetscReal   *acc, *drho;
  uint32_t    *xsph;         /* fixed point (fluid.h), summed modulo 2^32: exact and free of overflow's undefined
                      behaviour where the true sum fits in an int32_t (owned particles), finite garbage in
                      the ghosts' scratch, which sums the pairs of a whole sweep */
  int64_t     *shift;        /* [4 n] grad C and div r (shifting.h) in quanta, with SWEEP_SHIFT */
  const float *P, *ir;       /* p / rho^2 and 1 / rho of each particle, so pairs need no division for them */
  const float *xf, *yf, *zf; /* coordinates in single precision, one array each, for the filter */
} SweepOut;

/* Pairs of particle i of set A with particles [b0, b1) of set B (j > i when both are the same cell).
   Rates of i go to oA at i - awo, of j to oB at j - bwo: 0 for owned particles, the range start for
   ghosts, whose outputs are the scratch of one run (fluid.h).
   Two passes per i: a branch-free distance filter that lists the neighbours, then the pair terms over
   that dense list; most candidates of a 27-cell stencil are out of range, and a mispredicted branch
   per candidate would cost more than the filter itself. */
static inline __attribute__((always_inline)) void CellPair(const SweepConst *C, const int KT, const int FL, const SphPairSet *A, const SweepOut *oA, PetscInt a0, PetscInt a1, PetscInt awo, const SphPairSet *B, const SweepOut *oB, PetscInt b0,
                                                           PetscInt b1, PetscInt bwo, const int self, PetscInt *restrict jl, int *restrict mk, PetscReal *mumax, PetscInt *npairs)
{
  const int AV = FL & SWEEP_AV, LAM = FL & SWEEP_LAM, XS = FL & SWEEP_XSPH, DD = SWEEP_DDBITS(FL), MU = FL & SWEEP_MU, SH = FL & SWEEP_SHIFT;
  const PetscReal *restrict xb = B->x, *restrict vb = B->v, *restrict mb = B->m, *restrict wb = B->vw ? B->vw : B->v, *restrict wa = A->vw ? A->vw : A->v;
  int64_t *restrict shb    = oB->shift;
  const float *restrict Pb = oB->P, *restrict irb = oB->ir;
  const PetscInt *restrict kb = B->kind;
  PetscReal *restrict accb = oB->acc, *restrict drb = oB->drho;
  uint32_t *restrict xsb = oB->xsph;
  PetscReal mu_max       = *mumax;
  PetscInt  np           = 0;

  for (PetscInt i = a0; i < a1; i++) {
    const PetscReal xi = A->x[3 * i], yi = A->x[3 * i + 1], zi = A->x[3 * i + 2];
    const int       fi = A->kind[i] == 0;
    if (A->kind[i] == SPH_KIND_SURFACE) continue; /* a surface sphere: nothing to exchange with the water */
    const float    xf = oA->xf[i], yf = oA->yf[i], zf = oA->zf[i];
    const PetscInt jb = self ? i + 1 : b0, len = b1 - jb;
    const float *restrict Xb = oB->xf + jb, *restrict Yb = oB->yf + jb, *restrict Zb = oB->zf + jb;
    PetscInt nh = 0;
    /* single-precision filter over contiguous coordinates (vectorised), slightly generous; the
       exact test in double follows, so the pairs are exactly those within 2h */
    for (PetscInt k = 0; k < len; k++) {
      const float dx = xf - Xb[k], dy = yf - Yb[k], dz = zf - Zb[k];
      mk[k] = (dx * dx + dy * dy + dz * dz) < C->support2f;
    }
    if (fi)
      for (PetscInt k = 0; k < len; k++) {
        jl[nh] = jb + k;
        nh += mk[k];
      }
    else
      for (PetscInt k = 0; k < len; k++) {
        jl[nh] = jb + k;
        nh += mk[k] & (kb[jb + k] == 0);
      } /* two boundary particles exchange nothing */
    if (!nh) continue;
    const PetscReal ui = A->v[3 * i], vi = A->v[3 * i + 1], wi = A->v[3 * i + 2], uiw = wa[3 * i], viw = wa[3 * i + 1], wiw = wa[3 * i + 2];
    const PetscReal rhoi = A->rho[i], mi = A->m[i], Pi = oA->P[i], iri = oA->ir[i];
    PetscReal       ax = 0, ay = 0, az = 0, dr = 0;
    int64_t         gcx = 0, gcy = 0, gcz = 0, divr = 0;
    uint32_t        sx = 0, sy = 0, sz = 0;
    for (PetscInt h = 0; h < nh; h++) {
      const PetscInt  j  = jl[h];
      const PetscReal dx = xi - xb[3 * j], dy = yi - xb[3 * j + 1], dz = zi - xb[3 * j + 2];
      const PetscReal r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= C->support2) continue;
      np++;
      const PetscReal r = PetscSqrtReal(r2), F = SphKernelF(&C->k, (SphKernelType)KT, r);
      const PetscReal du = ui - vb[3 * j], dv = vi - vb[3 * j + 1], dw = wi - vb[3 * j + 2];
      const PetscReal vdr = du * dx + dv * dy + dw * dz;
      /* the viscous terms' velocity difference: a boundary particle's mirrored velocity where it has
         one (SphPairSet.vw), else the same as the continuity's */
      const PetscReal duw = uiw - wb[3 * j], dvw = viw - wb[3 * j + 1], dww = wiw - wb[3 * j + 2];
      const PetscReal vdrw = duw * dx + dvw * dy + dww * dz;
      const PetscReal mj = mb[j], irs = 1.0 / (rhoi + B->rho[j]);
      PetscReal       mu = 0;
      if (MU || AV) mu = C->h * vdrw / (r2 + C->eta2);
      if (MU) mu_max = PetscMax(mu_max, PetscAbsReal(mu));
      /* continuity, eq. 4 */
      PetscReal dri = mj * vdr * F, drj = mi * vdr * F;
      /* pressure, eq. 5, and Monaghan's artificial viscosity */
      PetscReal pij = Pi + Pb[j];
      if (AV && vdrw < 0) pij -= C->alphac0 * mu * 2.0 * irs;
      const PetscReal fx = pij * F * dx, fy = pij * F * dy, fz = pij * F * dz;
      ax -= mj * fx;
      ay -= mj * fy;
      az -= mj * fz;
      PetscReal bx = mi * fx, by = mi * fy, bz = mi * fz;
      /* laminar viscosity, eq. 5 (Lo and Shao) */
      if (LAM) {
        const PetscReal l = C->nu4 * F * irs;
        ax += mj * l * duw;
        ay += mj * l * dvw;
        az += mj * l * dww;
        bx -= mi * l * duw;
        by -= mi * l * dvw;
        bz -= mi * l * dww;
      }
      const PetscInt jw = j - bwo;
      if (SH) {
        /* the shifting sums: grad C_i = sum_j V_j F r_ij, div r_i = -sum_j V_j F r_ij^2 (shifting.h),
           V = m / rho with the masses the water sees; in integer quanta, as XSPH, so that they do not
           depend on the order of the pairs (lrint rounds ties to even: lrint(-x) = -lrint(x)) */
        const PetscReal vfj = mj * irb[j] * F * C->sgq, vfi = mi * iri * F * C->sgq, r2d = r2 * C->sdq / C->sgq;
        gcx += lrint(vfj * dx);
        gcy += lrint(vfj * dy);
        gcz += lrint(vfj * dz);
        divr -= lrint(vfj * r2d);
        shb[4 * jw] -= lrint(vfi * dx);
        shb[4 * jw + 1] -= lrint(vfi * dy);
        shb[4 * jw + 2] -= lrint(vfi * dz);
        shb[4 * jw + 3] -= lrint(vfi * r2d);
      }
      accb[3 * jw] += bx;
      accb[3 * jw + 1] += by;
      accb[3 * jw + 2] += bz;
      /* XSPH, eq. 7: the mean velocity of the fluid neighbours, weighted by W. Walls are left out:
         averaging with their zero velocity would act as a wall friction far stronger than the
         viscosity and hold the surge back near the floor. */
      /* In quanta (fluid.h), each term rounded to the nearest (XSPHQuanta): a pair of equal masses
         gives its two particles opposite integers. */
      if (XS && (fi & (kb[j] == 0))) {
        const PetscReal wgt = C->xq * SphKernelW(&C->k, (SphKernelType)KT, r) * 2.0 * irs;
        const PetscReal ci  = mj * wgt;
        const uint32_t  qx = XSPHQuanta(ci * du), qy = XSPHQuanta(ci * dv), qz = XSPHQuanta(ci * dw);
        sx -= qx;
        sy -= qy;
        sz -= qz;
        if (mi == mj) {
          xsb[3 * jw] += qx;
          xsb[3 * jw + 1] += qy;
          xsb[3 * jw + 2] += qz;
        } /* every water particle weighs rho0 dp^3 */
        else {
          const PetscReal cj = mi * wgt;
          xsb[3 * jw] += XSPHQuanta(cj * du);
          xsb[3 * jw + 1] += XSPHQuanta(cj * dv);
          xsb[3 * jw + 2] += XSPHQuanta(cj * dw);
        }
      }
      /* density diffusion between fluid particles */
      if (DD && (fi & (kb[j] == 0))) {
        PetscReal dab = rhoi - B->rho[j];
        if (DD == 2) {
          /* minus the hydrostatic difference rho^H_j - rho^H_i from eq. 6 inverted, to first order:
             it must be odd in r_ab so that the pair gives both particles the same term with opposite
             signs whichever comes first (the next order is 0.5 % of it at 2h) */
          const PetscReal y = -(C->gB[0] * dx + C->gB[1] * dy + C->gB[2] * dz);
          dab += C->rho0 * C->hc1 * y;
        }
        dri += C->dd2 * dab * F * mj * irb[j];
        drj -= C->dd2 * dab * F * mi * iri;
      }
      dr += dri;
      drb[jw] += drj;
    }
    const PetscInt iw = i - awo;
    oA->acc[3 * iw] += ax;
    oA->acc[3 * iw + 1] += ay;
    oA->acc[3 * iw + 2] += az;
    oA->drho[iw] += dr;
    if (SH) {
      oA->shift[4 * iw] += gcx;
      oA->shift[4 * iw + 1] += gcy;
      oA->shift[4 * iw + 2] += gcz;
      oA->shift[4 * iw + 3] += divr;
    }
    if (XS) {
      oA->xsph[3 * iw] += sx;
      oA->xsph[3 * iw + 1] += sy;
      oA->xsph[3 * iw + 2] += sz;
    }
  }
  *mumax = mu_max;
  *npairs += np;
}

/* Every cell A visits itself and the forward half of its neighbours, as 5 runs of cells along x:
   (+1,0,0), (-1..1,+1,0) and (-1..1,dy,+1) for dy = -1, 0, 1. A cell holds its fluid first
   (domain.c), so its fluid part is [start, start + nfl): A's fluid pairs with everything in the run,
   A's boundary particles with the fluid parts only (two boundary particles exchange nothing).
   Cells of a run whose ranges of one set follow each other are swept as one range. Ghost cells
   pair only with owned cells. */
static inline __attribute__((always_inline)) void SweepT(const SweepConst *C, const SphGrid *g, const SphPairSet set[2], const SweepOut out[2], const int KT, const int FL, PetscInt *jl, int *mk, const PetscInt *nfl, PetscInt *cellpairs,
                                                         PetscReal *mumax, PetscLogDouble *npairs)
{
  const PetscInt Nx = g->N[0], Nxy = g->N[0] * g->N[1];
  PetscInt       np = 0;
  for (PetscInt a = 0; a < g->nactive; a++) {
    const PetscInt np0 = np;
    const PetscInt cA  = g->active[a];
    const int      sA  = a < g->nactive_owned ? 0 : 1;
    const PetscInt a0 = g->start[cA], a1 = a0 + g->count[cA], af = a0 + nfl[cA];
    const PetscInt run0[5]   = {cA + 1, cA + Nx - 1, cA + Nxy - Nx - 1, cA + Nxy - 1, cA + Nxy + Nx - 1};
    const PetscInt runlen[5] = {1, 3, 3, 3, 3};
    if (!sA && af > a0) CellPair(C, KT, FL, &set[0], &out[0], a0, af, 0, &set[0], &out[0], a0, a1, 0, 1, jl, mk, mumax, &np);
    for (int r = 0; r < 5; r++) {
      for (int part = 0; part < 2; part++) {
        /* part 0: A's fluid against whole cells; part 1: A's boundary particles against fluid parts */
        const PetscInt i0 = part ? af : a0, i1 = part ? a1 : af;
        PetscInt       seg_set = -1, b0 = 0, b1 = 0;
        if (i0 == i1) continue;
        for (PetscInt c = run0[r]; c < run0[r] + runlen[r]; c++) {
          const PetscInt n = part ? nfl[c] : g->count[c];
          if (!n) continue;
          const int sB = SphGridCellSet(g, c);
          if (sA & sB) continue; /* ghost-ghost pairs belong to other ranks */
          const PetscInt s0 = g->start[c];
          if (sB == seg_set && s0 == b1) {
            b1 += n;
            continue;
          }
          if (seg_set >= 0) CellPair(C, KT, FL, &set[sA], &out[sA], i0, i1, sA ? i0 : 0, &set[seg_set], &out[seg_set], b0, b1, seg_set ? b0 : 0, 0, jl, mk, mumax, &np);
          seg_set = sB;
          b0      = s0;
          b1      = s0 + n;
        }
        if (seg_set >= 0) CellPair(C, KT, FL, &set[sA], &out[sA], i0, i1, sA ? i0 : 0, &set[seg_set], &out[seg_set], b0, b1, seg_set ? b0 : 0, 0, jl, mk, mumax, &np);
      }
    }
    if ((FL & SWEEP_MU) && !sA) cellpairs[cA] = np - np0; /* once per step, at its first evaluation */
  }
  *npairs += (PetscLogDouble)np;
}

typedef void (*SweepFn)(const SweepConst *, const SphGrid *, const SphPairSet[2], const SweepOut[2], PetscInt *, int *, const PetscInt *, PetscInt *, PetscReal *, PetscLogDouble *);
/* one instantiation per kernel and flag set: Sweep_KT_FL */
#define SPH_SWEEP_FN(NAME, KT, FL)                                                                                                                                                                 \
  static void NAME(const SweepConst *C, const SphGrid *g, const SphPairSet s[2], const SweepOut o[2], PetscInt *jl, int *mk, const PetscInt *nfl, PetscInt *cp, PetscReal *mu, PetscLogDouble *np) \
  {                                                                                                                                                                                                \
    SweepT(C, g, s, o, KT, FL, jl, mk, nfl, cp, mu, np);                                                                                                                                           \
  }
#define SPH_SWEEP(KT, FL) SPH_SWEEP_FN(Sweep_##KT##_##FL, KT, FL)
#define SPH_SWEEP_KT(KT)                                                                                                                                                                                                                                \
  SPH_SWEEP(KT, 0)                                                                                                                                                                                                                                      \
  SPH_SWEEP(KT, 1)                                                                                                                                                                                                                                      \
  SPH_SWEEP(KT, 2)                                                                                                                                                                                                                                      \
  SPH_SWEEP(KT, 3)                                                                                                                                                                                                                                      \
  SPH_SWEEP(KT, 4) SPH_SWEEP(KT, 5) SPH_SWEEP(KT, 6) SPH_SWEEP(KT, 7) SPH_SWEEP(KT, 8) SPH_SWEEP(KT, 9) SPH_SWEEP(KT, 10) SPH_SWEEP(KT, 11) SPH_SWEEP(KT, 12) SPH_SWEEP(KT, 13) SPH_SWEEP(KT, 14) SPH_SWEEP(KT, 15) SPH_SWEEP(KT, 16) SPH_SWEEP(KT, 17) \
      SPH_SWEEP(KT, 18) SPH_SWEEP(KT, 19) SPH_SWEEP(KT, 20) SPH_SWEEP(KT, 21) SPH_SWEEP(KT, 22) SPH_SWEEP(KT, 23) SPH_SWEEP(KT, 32) SPH_SWEEP(KT, 33) SPH_SWEEP(KT, 34) SPH_SWEEP(KT, 35) SPH_SWEEP(KT, 36) SPH_SWEEP(KT, 37) SPH_SWEEP(KT, 38)         \
          SPH_SWEEP(KT, 39) SPH_SWEEP(KT, 40) SPH_SWEEP(KT, 41) SPH_SWEEP(KT, 42) SPH_SWEEP(KT, 43) SPH_SWEEP(KT, 44) SPH_SWEEP(KT, 45) SPH_SWEEP(KT, 46) SPH_SWEEP(KT, 47) SPH_SWEEP(KT, 48) SPH_SWEEP(KT, 49) SPH_SWEEP(KT, 50) SPH_SWEEP(KT, 51)     \
              SPH_SWEEP(KT, 52) SPH_SWEEP(KT, 53) SPH_SWEEP(KT, 54) SPH_SWEEP(KT, 55) SPH_SWEEP(KT, 64) SPH_SWEEP(KT, 65) SPH_SWEEP(KT, 66) SPH_SWEEP(KT, 67) SPH_SWEEP(KT, 68) SPH_SWEEP(KT, 69) SPH_SWEEP(KT, 70) SPH_SWEEP(KT, 71) SPH_SWEEP(KT, 72) \
                  SPH_SWEEP(KT, 73) SPH_SWEEP(KT, 74) SPH_SWEEP(KT, 75) SPH_SWEEP(KT, 76) SPH_SWEEP(KT, 77) SPH_SWEEP(KT, 78) SPH_SWEEP(KT, 79) SPH_SWEEP(KT, 80) SPH_SWEEP(KT, 81) SPH_SWEEP(KT, 82) SPH_SWEEP(KT, 83) SPH_SWEEP(KT, 84)               \
                      SPH_SWEEP(KT, 85) SPH_SWEEP(KT, 86) SPH_SWEEP(KT, 87)
SPH_SWEEP_KT(0)
SPH_SWEEP_KT(1)
#define SPH_SWEEP_ROW(KT)                                                                                                                                                                                                                                \
  {                                                                                                                                                                                                                                                      \
    Sweep_##KT##_0, Sweep_##KT##_1, Sweep_##KT##_2, Sweep_##KT##_3, Sweep_##KT##_4, Sweep_##KT##_5, Sweep_##KT##_6, Sweep_##KT##_7, Sweep_##KT##_8, Sweep_##KT##_9, Sweep_##KT##_10, Sweep_##KT##_11, Sweep_##KT##_12, Sweep_##KT##_13, Sweep_##KT##_14, \
        Sweep_##KT##_15, Sweep_##KT##_16, Sweep_##KT##_17, Sweep_##KT##_18, Sweep_##KT##_19, Sweep_##KT##_20, Sweep_##KT##_21, Sweep_##KT##_22, Sweep_##KT##_23, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, Sweep_##KT##_32, Sweep_##KT##_33,       \
        Sweep_##KT##_34, Sweep_##KT##_35, Sweep_##KT##_36, Sweep_##KT##_37, Sweep_##KT##_38, Sweep_##KT##_39, Sweep_##KT##_40, Sweep_##KT##_41, Sweep_##KT##_42, Sweep_##KT##_43, Sweep_##KT##_44, Sweep_##KT##_45, Sweep_##KT##_46, Sweep_##KT##_47,    \
        Sweep_##KT##_48, Sweep_##KT##_49, Sweep_##KT##_50, Sweep_##KT##_51, Sweep_##KT##_52, Sweep_##KT##_53, Sweep_##KT##_54, Sweep_##KT##_55, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, Sweep_##KT##_64, Sweep_##KT##_65, Sweep_##KT##_66,       \
        Sweep_##KT##_67, Sweep_##KT##_68, Sweep_##KT##_69, Sweep_##KT##_70, Sweep_##KT##_71, Sweep_##KT##_72, Sweep_##KT##_73, Sweep_##KT##_74, Sweep_##KT##_75, Sweep_##KT##_76, Sweep_##KT##_77, Sweep_##KT##_78, Sweep_##KT##_79, Sweep_##KT##_80,    \
        Sweep_##KT##_81, Sweep_##KT##_82, Sweep_##KT##_83, Sweep_##KT##_84, Sweep_##KT##_85, Sweep_##KT##_86, Sweep_##KT##_87, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL,   \
        NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL                                                                                                                           \
  }
static const SweepFn sweeps[2][128] = {SPH_SWEEP_ROW(0), SPH_SWEEP_ROW(1)};

PetscErrorCode SphFluidComputeRates(SphFluid *fl, const SphGrid *g, const SphPairSet set[2], PetscBool track_mu)
{
  SweepConst C;
  SweepOut   out[2];
  int        flags = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_FluidPairs, 0, 0, 0, 0));
  {
    /* neighbour-list scratch and the ghosts' discarded rates: the longest run of 3 cells */
    const PetscInt maxc = SphGridMaxCellCount(g);
    if (3 * maxc > fl->jlcap) {
      PetscCall(PetscFree5(fl->jl, fl->mk, fl->gscr, fl->gxscr, fl->gshscr));
      fl->jlcap = 3 * maxc + 64;
      PetscCall(PetscMalloc5(fl->jlcap, &fl->jl, fl->jlcap, &fl->mk, 4 * fl->jlcap, &fl->gscr, 3 * fl->jlcap, &fl->gxscr, 4 * fl->jlcap, &fl->gshscr));
    }
    PetscCall(PetscArrayzero(fl->gscr, 4 * fl->jlcap)); /* finite, whatever is added to it */
    PetscCall(PetscArrayzero(fl->gxscr, 3 * fl->jlcap));
  }
  for (int s = 0; s < 2; s++) {
    PetscCall(SphFluidReserve(fl, s, set[s].n));
    if (s == 0) {
      out[s].acc  = fl->acc[s];
      out[s].drho = fl->drho[s];
      out[s].xsph = (uint32_t *)fl->xsph[s];
      PetscCall(PetscArrayzero(out[s].acc, 3 * set[s].n));
      PetscCall(PetscArrayzero(out[s].drho, set[s].n));
      PetscCall(PetscArrayzero(out[s].xsph, 3 * set[s].n));
      out[s].shift = NULL;
      if (fl->shift_sums) {
        if (set[s].n > fl->shcap) {
          PetscCall(PetscFree2(fl->shift, fl->shiftq));
          fl->shcap = set[s].n + set[s].n / 50 + 64;
          PetscCall(PetscMalloc2(4 * fl->shcap, &fl->shift, 4 * fl->shcap, &fl->shiftq));
        }
        PetscCall(PetscArrayzero(fl->shiftq, 4 * set[s].n));
        out[s].shift = fl->shiftq;
      }
    } else {
      out[s].acc   = fl->gscr;
      out[s].drho  = fl->gscr + 3 * fl->jlcap;
      out[s].shift = fl->gshscr;
      out[s].xsph  = (uint32_t *)fl->gxscr;
    }
    for (PetscInt i = 0; i < set[s].n; i++) {
      const PetscReal ir = 1.0 / set[s].rho[i];
      fl->ir[s][i]       = (float)ir;
      fl->P[s][i]        = (float)(SphFluidPressure(fl, set[s].rho[i]) * ir * ir);
    }
    for (PetscInt i = 0; i < set[s].n; i++) {
      fl->xf[s][i] = (float)set[s].x[3 * i];
      fl->yf[s][i] = (float)set[s].x[3 * i + 1];
      fl->zf[s][i] = (float)set[s].x[3 * i + 2];
    }
    /* the surface spheres of bodies do not act on the water (bodies.h: the water sees their
       boundary layers): placed far away for the filter, they cost the sweep nothing */
    for (PetscInt i = 0; i < set[s].n; i++)
      if (set[s].kind[i] == SPH_KIND_SURFACE) fl->xf[s][i] = fl->yf[s][i] = fl->zf[s][i] = 1e30f;
    out[s].P  = fl->P[s];
    out[s].ir = fl->ir[s];
    out[s].xf = fl->xf[s];
    out[s].yf = fl->yf[s];
    out[s].zf = fl->zf[s];
  }
  C.k         = fl->kernel;
  C.support2  = fl->kernel.support * fl->kernel.support;
  C.support2f = (float)(C.support2 * (1.0 + 1e-4));
  C.h         = fl->h;
  C.eta2      = fl->eta2;
  C.alphac0   = fl->alpha * fl->c0;
  C.nu4       = 4.0 * fl->nu;
  C.xq        = fl->eps * fl->xsph_q;
  C.dd2       = 2.0 * fl->delta * fl->h * fl->c0;
  C.rho0      = fl->rho0;
  for (int d = 0; d < 3; d++) C.gB[d] = fl->rho0 * fl->g[d] / fl->B;
  C.hc1 = 1.0 / fl->gamma;
  if (fl->alpha > 0) flags |= SWEEP_AV;
  if (fl->nu > 0) flags |= SWEEP_LAM;
  if (fl->eps > 0) flags |= SWEEP_XSPH;
  if (fl->delta > 0) flags |= ((int)fl->dd) << 3;
  if (track_mu) flags |= SWEEP_MU;
  else if (fl->shift_sums) flags |= SWEEP_SHIFT;
  C.sgq      = 1.0 / fl->shift_unit[0];
  C.sdq      = 1.0 / fl->shift_unit[1];
  fl->mumax  = 0;
  fl->npairs = 0;
  /* the fluid part of each cell (its first particles): boundary particles pair with it alone.
     Cells that are not active keep 0 (padding and empty cells are never active). */
  if (fl->wetcap < g->ncells) {
    PetscCall(PetscFree2(fl->nfl, fl->cellpairs));
    fl->wetcap = g->ncells;
    PetscCall(PetscCalloc2(fl->wetcap, &fl->nfl, fl->wetcap, &fl->cellpairs));
  }
  for (PetscInt a = 0; a < g->nactive; a++) {
    const PetscInt  c = g->active[a], s = a < g->nactive_owned ? 0 : 1;
    const PetscInt *k = set[s].kind + g->start[c];
    PetscInt        m = 0;
    while (m < g->count[c] && k[m] == SPH_KIND_FLUID) m++;
    fl->nfl[c] = m;
  }
  /* the measured load: cells emptied or handed over since the last step must read 0 */
  if (track_mu) PetscCall(PetscArrayzero(fl->cellpairs, g->ncells));
  sweeps[fl->ktype][flags](&C, g, set, out, fl->jl, fl->mk, fl->nfl, fl->cellpairs, &fl->mumax, &fl->npairs);
  for (PetscInt a = 0; a < g->nactive; a++) fl->nfl[g->active[a]] = 0; /* next step's empty cells read 0 */
  if (flags & SWEEP_SHIFT)
    for (PetscInt i = 0; i < set[0].n; i++) {
      for (int d = 0; d < 3; d++) fl->shift[4 * i + d] = (PetscReal)fl->shiftq[4 * i + d] * fl->shift_unit[0];
      fl->shift[4 * i + 3] = (PetscReal)fl->shiftq[4 * i + 3] * fl->shift_unit[1];
    }
  fl->npairs_total += fl->npairs;
  PetscCall(PetscLogFlops(60.0 * fl->npairs));
  PetscCall(PetscLogEventEnd(SPH_FluidPairs, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
