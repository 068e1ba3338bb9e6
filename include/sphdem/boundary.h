#ifndef SPHDEM_BOUNDARY_H
#define SPHDEM_BOUNDARY_H
/* The pressure of boundary particles: how walls and bodies push on the water.
   dynamic (the paper's, section 2.1, Crespo et al. 2007): a boundary particle integrates continuity
     (eq. 4) with its fluid neighbours and takes the Tait pressure (eq. 6), never below rho0.
   extrapolated (Adami, Hu and Adams 2012, J. Comput. Phys. 231): its pressure is read from the water
     around it each force evaluation, p_b = (sum_a p_a W_ab + (g - a_b) . sum_a rho_a (x_b - x_a) W_ab)
     / sum_a W_ab, a_b the acceleration of the wall point (a body's, rigid), never below 0, and its
     density follows from eq. 6 inverted. No memory: a body that moves through the water, enters or
     leaves it carries no density built up on the way.
   Why bodies default to extrapolated: their boundary particles meet fresh water all the time (the
   falling cube's front face, the rising block's surface crossing), and the continuity of a dynamic
   particle, clamped at rho0, only ever ratchets up: at dp = 4 mm the cube's top layer reached 7.6 kPa
   under 0.2 kPa of water and pushed the cube up (doc/validation.md). Fixed walls keep the paper's
   rule by default; both are options. */
#include <sphdem/fluid.h>
#include <sphdem/grid.h>
#include <sphdem/particles.h>
#include <sphdem/bodies.h>

typedef enum { SPH_BOUNDARY_DYNAMIC = 0, SPH_BOUNDARY_EXTRAPOLATED = 1 } SphBoundaryRule;
PETSC_EXTERN const char *const SphBoundaryRules[];

typedef struct {
  SphBoundaryRule walls;     /* -sph_boundary_walls: fixed boundary particles (tank, obstacles) */
  SphBoundaryRule bodies;    /* -sph_boundary_bodies: the boundary layers of bodies */
  PetscBool       extrap[4]; /* per SphKind: pressure extrapolated from the water (else continuity) */
  PetscBool       active;    /* some boundary particle of this scene is extrapolated */
  PetscReal      *acc;       /* [nb][12]: each body's a_b = A + alpha x r + w x (w x r) as A, alpha, w, x */
  PetscInt        nb;
  PetscReal       g[3];
} SphBoundary;

PETSC_EXTERN PetscErrorCode SphBoundarySetFromOptions(SphBoundary *, MPI_Comm);
/* has_fluid: the scene holds water (nothing to extrapolate otherwise); nb: bodies. */
PETSC_EXTERN PetscErrorCode SphBoundarySetUp(SphBoundary *, PetscBool has_fluid, PetscInt nb, const PetscReal g[3]);
PETSC_EXTERN PetscErrorCode SphBoundaryView(const SphBoundary *, PetscViewer);
PETSC_EXTERN PetscErrorCode SphBoundaryDestroy(SphBoundary *);
/* Density and pressure of the owned extrapolated boundary particles of f from the fluid of both sets
   (owned and ghosts, cell-sorted, fluid first in each cell; set[0] is f). Body accelerations from the
   last totals bs->F, bs->T (the previous force evaluation). The ghosts' copies are stale afterwards:
   refresh them (SphHaloUpdateDensity) before the sweep. */
PETSC_EXTERN PetscErrorCode SphBoundaryExtrapolate(SphBoundary *, const SphFluid *, const SphGrid *, const SphPairSet set[2], const SphFields *f, const SphBodies *bs);
/* Does a particle of this kind integrate continuity (fluid, dynamic boundary)? */
static inline PetscBool SphBoundaryIntegratesDensity(const SphBoundary *b, PetscInt kind)
{
  return (PetscBool)!b->extrap[kind];
}
#endif
