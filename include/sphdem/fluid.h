#ifndef SPHDEM_FLUID_H
#define SPHDEM_FLUID_H
/* Weakly compressible SPH (paper section 2.1): continuity (eq. 4), momentum with pressure and the
   laminar viscosity of Lo and Shao (eq. 5), Tait equation of state (eq. 6), XSPH (eq. 7), and the
   optional Monaghan artificial viscosity and density diffusion. Also the hydrostatic start (eq. 16)
   and the time-step limits. */
#include <stdint.h>
#include <sphdem/kernel.h>
#include <sphdem/grid.h>
#include <sphdem/scheme.h>

/* One set of particles seen by the pair sweep (set 0: owned, set 1: ghosts). */
typedef struct {
  PetscInt         n;
  const PetscReal *x, *v, *rho, *m; /* the pressure is SphFluidPressure(rho) */
  const PetscInt  *kind;
  const PetscReal *vw; /* the velocity the viscous terms see ([n][3]; NULL: v): a boundary particle's mirrored one with -sph_boundary_velocity */
} SphPairSet;

typedef struct {
  MPI_Comm comm;
  /* options */
  SphKernelType    ktype;       /* -sph_kernel */
  PetscReal        hfac;        /* -sph_hfac: h = hfac sqrt(3) dp */
  PetscReal        rho0;        /* -sph_rho0 */
  PetscReal        gamma;       /* -sph_gamma */
  PetscReal        c0;          /* -sph_c0, or c0_factor * vref */
  PetscReal        vref;        /* -sph_vref: reference speed (default 2 sqrt(g H)) */
  PetscReal        c0_factor;   /* -sph_c0_factor */
  SphSchemeType    scheme;      /* -sph_scheme: the scheme its numerics defaults came from */
  PetscReal        nu;          /* -sph_nu: kinematic viscosity (laminar term) */
  PetscReal        alpha;       /* -sph_visc_alpha: Monaghan artificial viscosity */
  PetscReal        eps;         /* -sph_xsph_eps */
  SphDiffusionType dd;          /* -sph_density_diffusion */
  PetscReal        delta;       /* -sph_delta */
  PetscReal        g[3];        /* gravity, from the scene */
  PetscReal        speed_bound; /* the water's speeds stay below speed_bound c0 (the time loop's guard; default 1) */
  /* derived */
  PetscBool active; /* the scene holds water */
  PetscReal dp, h, B, eta2, gmag;
  SphKernel kernel;
  /* rates of the owned particles (set 0): acceleration (without gravity), density rate, XSPH
     velocity correction. Set 1 (ghosts) has none: its owner computes them, and the ghosts' share of
     a pair goes to a small scratch of one run of cells (gscr, gxscr) that nobody reads.
     The XSPH correction is a fixed-point integer, in units of xsph_unit m/s: each pair's term is
     rounded to an integer and the sums are integer sums, so they do not depend on the order of the
     pairs, which depends on the decomposition (12 B per particle instead of 24, with the same
     agreement between rank counts as the double sums; a float sum would not have it). */
  PetscReal *acc[2], *drho[2];
  int32_t   *xsph[2];
  PetscReal *gscr;
  int32_t   *gxscr;
  /* the particle shifting sums of the owned particles, [4 n]: grad C (3) and div r (shifting.h),
     from the sweep of a step's midpoint evaluation where the caller sets shift_sums. Summed as
     integers in units of shift_unit (grad C [1/m], div r [-]), exact and so independent of the
     pairs' order (as XSPH), then given in double in shift. */
  PetscBool  shift_sums;
  PetscReal *shift, shift_unit[2];
  int64_t   *shiftq, *gshscr;
  PetscInt   shcap;
  PetscReal  xsph_q, xsph_unit; /* quanta per m/s (a power of 2) and its inverse */
  /* p / rho^2 and 1 / rho, per sweep, in single precision: inputs of the pair terms (evaluated in
     double), rounded alike on a particle's owner and on every rank that holds it as a ghost */
  float    *P[2], *ir[2];
  float    *xf[2], *yf[2], *zf[2]; /* single-precision coordinates for the distance filter */
  PetscInt  cap[2];
  PetscInt *jl, jlcap; /* neighbour-list scratch of the sweep */
  int      *mk;        /* filter mask scratch */
  PetscInt *nfl;       /* [ncells] fluid particles of each cell, the first of its range (0 off the active cells) */
  PetscInt *cellpairs; /* [ncells] pairs of the last step's first evaluation, by the owned cell that
                                  swept them (0 elsewhere): the measured load the partition balances */
  PetscInt  wetcap;
  /* statistics of the last sweep (this rank) */
  PetscReal      mumax;  /* max |h v_ab . r_ab / (r^2 + eta^2)| for the acoustic limit */
  PetscLogDouble npairs; /* pairs within the support */
  PetscLogDouble npairs_total;
} SphFluid;

PETSC_EXTERN PetscErrorCode SphFluidSetFromOptions(SphFluid *, const SphScheme *, MPI_Comm);
/* dp: particle spacing, depth: the deepest water column (for the default sound speed), g: gravity;
   active: the scene holds water (else only the kernel, which sizes the cells, is set up). */
PETSC_EXTERN PetscErrorCode SphFluidSetUp(SphFluid *, PetscReal dp, PetscReal depth, const PetscReal g[3], PetscBool active);
PETSC_EXTERN PetscErrorCode SphFluidView(SphFluid *, PetscViewer);
PETSC_EXTERN PetscErrorCode SphFluidDestroy(SphFluid *);
/* Make room for the rates of set s with n particles. */
PETSC_EXTERN PetscErrorCode SphFluidReserve(SphFluid *, PetscInt s, PetscInt n);
/* The pair sweep: rates of every particle of set 0 from all its neighbours in sets 0 and 1.
   track_mu: also find max |mu| for the acoustic time-step limit (needed once per step). */
PETSC_EXTERN PetscErrorCode SphFluidComputeRates(SphFluid *, const SphGrid *, const SphPairSet set[2], PetscBool track_mu);
/* Tait equation of state (eq. 6) with gamma = 7 evaluated by multiplication. */
static inline PetscReal SphFluidPressure(const SphFluid *fl, PetscReal rho)
{
  const PetscReal r = rho / fl->rho0;
  PetscReal       p;
  if (fl->gamma == 7.0) {
    const PetscReal r2 = r * r, r4 = r2 * r2;
    p = fl->B * (r4 * r2 * r - 1.0);
  } else p = fl->B * (PetscPowReal(r, fl->gamma) - 1.0);
  return p;
}
/* Hydrostatic density at a given depth below the free surface (eq. 16: the inverse of eq. 6). */
PETSC_EXTERN PetscReal SphFluidHydrostaticDensity(const SphFluid *, PetscReal depth);
/* Largest stable step for the current rates: CFL * min(sqrt(h/|a|), h/(c0 + mumax), h^2/(8 nu)). */
PETSC_EXTERN PetscReal SphFluidStableDt(const SphFluid *, PetscReal amax, PetscReal mumax, PetscReal cfl);
#endif
