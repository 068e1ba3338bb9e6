#ifndef SPHDEM_SHIFTING_H
#define SPHDEM_SHIFTING_H
/* Particle shifting (Lind, Xu, Stansby and Rogers 2012, J. Comput. Phys. 231: 1499-1523, with the
   diffusion coefficient of Skillen, Lind, Stansby and Rogers 2013, Comput. Methods Appl. Mech. Eng.
   265: 163-173): once per step each water particle moves down the gradient of the particle
   concentration C, away from crowded neighbours toward empty room,
     dr_a = -A h |v_a| dt grad C_a,   grad C_a = sum_b V_b grad_a W_ab,
   over every neighbour, water and boundary (a wall fills the kernel as water would, so nothing is
   drawn into it). At the free surface the concentration falls for want of neighbours, not for
   disorder; there the component along the surface normal n = grad C / |grad C| is removed, so that
   the surface is not pushed outward. A particle is at the surface where the divergence of position
     div r_a = -sum_b V_b (x_a - x_b) . grad_a W_ab
   (3 inside the water in 3D) is below a threshold (Lind et al. 2012). Masses are untouched, so mass
   is conserved exactly; velocities and densities are not corrected for the small displacement.
   The neighbours' volumes V_b = m_b / rho_b are those the water sees in the sweep (a boundary
   particle with the wetted mass of its rule, boundary.h). */
#include <sphdem/fluid.h>
#include <sphdem/grid.h>
#include <sphdem/particles.h>

typedef struct {
  MPI_Comm comm;
  /* options */
  PetscBool on;      /* -sph_shifting */
  PetscReal coef;    /* -sph_shifting_coef: A [-] */
  PetscReal surface; /* -sph_shifting_surface: div r below which a particle is at the free surface [-] */
  /* set up */
  PetscBool     active; /* on, in a scene with water */
  SphKernel     kernel;
  SphKernelType ktype;
  PetscReal     h;
  /* the last step's displacements of the owned particles (0 for all but water) */
  PetscInt   cap;
  PetscReal *dr;    /* [cap][3] */
  PetscReal *div;   /* [cap] div r of the water (3 for the others) */
  PetscInt   nsurf; /* owned water particles at the free surface in the last evaluation */
} SphShifting;

PETSC_EXTERN PetscErrorCode SphShiftingSetFromOptions(SphShifting *, const SphScheme *, MPI_Comm);
PETSC_EXTERN PetscErrorCode SphShiftingSetUp(SphShifting *, const SphFluid *);
PETSC_EXTERN PetscErrorCode SphShiftingView(SphShifting *, PetscViewer);
PETSC_EXTERN PetscErrorCode SphShiftingDestroy(SphShifting *);
/* The displacements sh->dr of the owned particles f for a step dt, from their velocities and the
   sums of their neighbours, sums[4 i] = (grad C_i, div r_i), which the pair sweep adds up with the
   other pair terms (SphFluid shift_sums, fluid.h): one neighbour loop for both. */
PETSC_EXTERN PetscErrorCode SphShiftingCompute(SphShifting *, const SphFields *f, const PetscReal *sums, PetscReal dt);
#endif
