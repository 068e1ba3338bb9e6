#ifndef SPHDEM_BOUNDARY_H
#define SPHDEM_BOUNDARY_H
/* The pressure of boundary particles: how walls and bodies push on the water.
   dynamic (the paper's, section 2.1, Crespo et al. 2007): a boundary particle integrates continuity
     (eq. 4) with its fluid neighbours and takes the Tait pressure (eq. 6), never below rho0.
   extrapolated (Adami, Hu and Adams 2012, J. Comput. Phys. 231): its pressure is read from the water
     around it each force evaluation, p_b = (sum_a p_a W_ab + (g - a_b) . sum_a rho_a (x_b - x_a) W_ab)
     / sum_a W_ab, a_b the acceleration of the wall point, never below 0, and its density follows
     from eq. 6 inverted. For a body point a_b is its centripetal acceleration; its linear and
     angular acceleration (A + alpha x r, known only from the evaluation before) are added with
     -sph_boundary_body_acceleration: off by default, because that lag feeds the body's acceleration
     back into its force with a gain of about rho A_face d / M, which above 1 grows from step to step
     (a 100 kg/m^3 box was thrown out of its tank; doc/equations.md). No memory: a body that moves through the water, enters or
     leaves it carries no density built up on the way.
   The water's XSPH velocity in their continuity (-sph_boundary_xsph): the water moves with
     v + its XSPH correction (eq. 7), while eq. 4 sees only v; a dynamic boundary particle's density
     then drifts from its water neighbours' kernel sum wherever the correction is large, and the
     drift stays when the water leaves (a dam break's walls keep up to 1.7 kPa with no water near
     them; 0.02 Pa without XSPH, doc/validation.md). With the option, a pass after the sweep adds
     -sum_j m_j dv_j . grad_b W_bj over the water neighbours j of each dynamic boundary particle b,
     dv_j the XSPH correction of j in this evaluation (the one that moves it), so its continuity
     uses the water's transport velocity. It costs a halo broadcast of dv and one more pass over the
     boundary's water pairs.
   Dynamic walls without the ratchet (-sph_boundary_relax_time T > 0, fixed walls only): the paper's
     floor at rho0 acts on the density, so it rectifies the water's jitter wherever a wall's rest
     density is rho0 itself, at the waterline: each dip is cut, each rise kept, and a sloshing
     waterline pumps its walls to 1-2 kPa (the light box of tests/scenes/stability_light_solid.opts
     at dp = 5 mm floats 0.72 dp high on them). With the option a wall's density integrates
     continuity whole, its pressure in the sweep is bounded below at 0 instead (a wall still never
     pulls), and after each step its density relaxes to its hydrostatic start value (eq. 16),
     rho <- rho_s + (rho - rho_s) exp(-dt / T), so a wall the water left is a fresh wall again after a
     few T rather than one left soft below rho0 (the floor on the pressure alone leaks in a dam break).
   Why bodies default to extrapolated: their boundary particles meet fresh water all the time (the
   falling cube's front face, the rising block's surface crossing), and the continuity of a dynamic
   particle, clamped at rho0, only ever ratchets up: at dp = 4 mm the cube's top layer reached 7.6 kPa
   under 0.2 kPa of water and pushed the cube up (doc/validation.md). Fixed walls keep the paper's
   rule by default; both are options. Extrapolated walls bring the water-wall repulsion
   (SphBoundaryRepelWalls, -sph_wall_repulsion 0.1 by default with them), as extrapolated bodies
   bring the water-body repulsion: without it the stress dam break's surge goes 4 dp through the
   far wall at dp = 10 mm and the light box's water sinks through the floor at 4 mm. */
#include <sphdem/fluid.h>
#include <sphdem/grid.h>
#include <sphdem/particles.h>
#include <sphdem/bodies.h>
#include <sphdem/halo.h>
#include <sphdem/scene.h>

#define SPH_BOUNDARY_MAX_WALLS (5 + SPH_MAX_BOXES) /* the tank's five walls and every obstacle */

typedef enum { SPH_BOUNDARY_DYNAMIC = 0, SPH_BOUNDARY_EXTRAPOLATED = 1 } SphBoundaryRule;
PETSC_EXTERN const char *const SphBoundaryRules[];

typedef struct {
  SphBoundaryRule walls;     /* -sph_boundary_walls: fixed boundary particles (tank, obstacles) */
  SphBoundaryRule bodies;    /* -sph_boundary_bodies: the boundary layers of bodies */
  PetscBool       xsph;      /* -sph_boundary_xsph: the water's XSPH velocity in the dynamic boundary's continuity */
  PetscBool       xsph_on;   /* ... and it runs: water with XSPH and some dynamic boundary */
  /* the XSPH pass's scratch: the water of one cell's 27 neighbours, single-precision coordinates
     for the filter and (set, index) of each, and the filter's mask and list */
  float          *cx, *cy, *cz;
  PetscInt       *cj, *cl;
  int            *cset, *cmk;
  PetscInt        ccap;
  PetscBool       extrap[4]; /* per SphKind: pressure extrapolated from the water (else continuity) */
  PetscBool       active;    /* some boundary particle of this scene is extrapolated */
  PetscReal      *acc;       /* [nb][12]: each body's a_b = A + alpha x r + w x (w x r) as A, alpha, w, x */
  PetscInt        nb;
  PetscReal       g[3];
  PetscBool       body_accel; /* -sph_boundary_body_acceleration: a_b with the body's lagged A, alpha */
  PetscReal       repulsion; /* -sph_body_repulsion: strength beta of the water-body repulsion (0: off) */
  PetscBool       repel;     /* the repulsion runs: water, bodies and beta > 0 */
  PetscReal       rep_r0, rep_K; /* its range dp/2 [m] and scale beta c0^2 / dp [m/s^2] */
  PetscReal      *rep_ft;    /* [6 nb] this rank's share of each body's repulsion force and torque */
  PetscReal       wall_repulsion; /* -sph_wall_repulsion: strength beta of the water-wall repulsion */
  PetscBool       wall_repulsion_set; /* ... given; else 0.1 for extrapolated walls, 0 for dynamic ones */
  PetscBool       wall_repel; /* ... and it runs: water, a tank or obstacles, beta > 0 */
  PetscReal       wall_K;    /* its scale beta c0^2 / dp [m/s^2] (range rep_r0) */
  PetscInt        nwall;     /* solid boxes of the fixed walls: the tank's floor and four sides, the obstacles */
  PetscReal       wall[6 * SPH_BOUNDARY_MAX_WALLS]; /* their lattice boxes lo[3], hi[3] [m] */
  PetscReal       relax_time; /* -sph_boundary_relax_time: dynamic walls without the ratchet, relaxing over this time [s] (0: the paper's) */
  PetscBool       relax;     /* ... and it runs: water, fixed walls, the dynamic rule */
} SphBoundary;

PETSC_EXTERN PetscErrorCode SphBoundarySetFromOptions(SphBoundary *, MPI_Comm);
/* has_fluid: the scene holds water (nothing to extrapolate otherwise); has_walls: a tank or
   obstacles; nb: bodies; fl: the fluid (set up: dp and c0 scale the repulsion, eps > 0 is XSPH). */
PETSC_EXTERN PetscErrorCode SphBoundarySetUp(SphBoundary *, PetscBool has_fluid, PetscBool has_walls, PetscInt nb, const PetscReal g[3], const SphFluid *fl);
/* The solid boxes the water-wall repulsion pushes from (box[6 n]: lo, hi each; at most SPH_BOUNDARY_MAX_WALLS): the
   tank's floor and four side walls and the obstacles, on the particle lattice (SphSceneWallBoxes). */
PETSC_EXTERN PetscErrorCode SphBoundarySetWalls(SphBoundary *, PetscInt n, const PetscReal box[]);
PETSC_EXTERN PetscErrorCode SphBoundaryView(const SphBoundary *, PetscViewer);
PETSC_EXTERN PetscErrorCode SphBoundaryDestroy(SphBoundary *);
/* Density and pressure of the owned extrapolated boundary particles of f from the fluid of both sets
   (owned and ghosts, cell-sorted, fluid first in each cell; set[0] is f). Body accelerations from the
   last totals bs->F, bs->T (the previous force evaluation). The ghosts' copies are stale afterwards:
   refresh them (SphHaloUpdateDensity) before the sweep. */
PETSC_EXTERN PetscErrorCode SphBoundaryExtrapolate(SphBoundary *, const SphFluid *, const SphGrid *, const SphPairSet set[2], const SphFields *f, const SphBodies *bs);
/* Water kept out of bodies: a short-range repulsion between each water particle a and each body
   whose true surface is closer than r0 = dp/2, from the signed distance phi of x_a to that surface
   and the outward normal n there (bodydistance.h),
     F_a = m_a beta (c0^2 / dp) (1 - max(phi, -r0)/r0)^2 n   on a, and -F_a on the body (Newton's
   third law, summed per body into rep_ft, force and torque about the centre: it is part of the
   fluid force of eq. 10, SphCouplingForces adds it). Water at rest sits at about dp/2 from a body's
   surface and feels nothing; the force grows smoothly (zero with zero slope at r0) as a particle
   comes closer, like the pressure of a compressed particle (Tait, linearised: rho c0^2 times the
   strain), and is normal to the surface: a face is flat to the water, which slides along it freely
   (a first version summed the push of every surface sphere; its ripple at the sphere spacing held a
   film of water on the rising block's top face, doc/validation.md). Why a repulsion at all: the
   extrapolated pressure (above) is the water's own, and where the water runs along a face its
   pressure falls to about 0 and nothing stops a particle drifting through the surface
   (doc/equations.md). Adds to the rates acc of the owned water of own (per unit mass); needs no
   ghost, since every rank holds every body. */
PETSC_EXTERN PetscErrorCode SphBoundaryRepel(SphBoundary *, const SphGrid *, const SphPairSet *own, const SphBodies *bs, PetscReal *acc);
/* Water kept out of the fixed walls, the same repulsion as SphBoundaryRepel's from the walls' solid
   boxes (SphBoundarySetWalls): each box within r0 of a water particle pushes it along the normal of
   the box's nearest point (from inside a box: out through its nearest face), so a particle in a
   corner feels both walls and water falling on the top of a wall is held there as on the floor.
   Water at rest sits dp/2 from a face and feels nothing. Why: an
   extrapolated wall (Adami) takes the water's own pressure, about 0 in a thin jet or splash, and
   nothing else stops a particle that runs at the wall (the dam break leaked through such walls,
   doc/validation.md); the dynamic walls' continuity builds their pressure up as water approaches
   instead. Nothing on the walls (they are fixed); needs no ghost. */
PETSC_EXTERN PetscErrorCode SphBoundaryRepelWalls(SphBoundary *, const SphGrid *, const SphPairSet *own, PetscReal *acc);
/* Adds to drho (the owned particles' density rates, indexed as set[0]) the water's XSPH velocity
   term of each owned dynamic boundary particle's continuity, -sum_j m_j dv_j . grad_b W_bj, from
   the corrections of the owned water (the sweep's, fl->xsph[0]) and of the ghosts (fl->gxs, which
   the caller broadcasts: SphFluidReserveGhostXSPH). */
PETSC_EXTERN PetscErrorCode SphBoundaryXSPHContinuity(SphBoundary *, const SphFluid *, const SphGrid *, const SphPairSet set[2], PetscReal *drho);
/* Does a particle of this kind integrate continuity (fluid, dynamic boundary)? */
static inline PetscBool SphBoundaryIntegratesDensity(const SphBoundary *b, PetscInt kind)
{
  return (PetscBool)!b->extrap[kind];
}
#endif
