#ifndef SPHDEM_BOUNDARY_H
#define SPHDEM_BOUNDARY_H
/* The pressure of boundary particles: how walls and bodies push on the water.
   A boundary rule is a registered variant (SphBoundaryRuleRegister): the tank's walls and obstacles
   take one (-sph_boundary_walls), the bodies' boundary layers one (-sph_boundary_bodies). Built in
   (src/sph/boundary/): mdbc (the modified dynamic boundary of English et al. 2022, mdbc.c), and
   dynamic (the paper's, section 2.1, Crespo et al. 2007): a boundary particle integrates continuity
     (eq. 4) with its fluid neighbours and takes the Tait pressure (eq. 6), never below rho0.
   extrapolated (Adami, Hu and Adams 2012, J. Comput. Phys. 231): its pressure is read from the water
     around it each force evaluation, p_b = (sum_a p_a W_ab + (g - a_b) . sum_a rho_a (x_b - x_a) W_ab)
     / sum_a W_ab, a_b the acceleration of the wall point, never below 0, and its density follows
     from eq. 6 inverted. For a body point a_b is its centripetal acceleration; its linear and
     angular acceleration (A + alpha x r, known only from the evaluation before) are added with
     -sph_boundary_body_acceleration (off by default: the lagged term feeds the body's acceleration
     back into its force, with a gain of about rho A_face d / M, unstable for light bodies).
   Alongside the rules: the short-range repulsions that keep water out of bodies and walls
   (SphBoundaryRepel, SphBoundaryRepelWalls). */
#include <sphdem/fluid.h>
#include <sphdem/grid.h>
#include <sphdem/particles.h>
#include <sphdem/bodies.h>
#include <sphdem/halo.h>
#include <sphdem/scene.h>

#define SPH_BOUNDARY_MAX_WALLS (5 + SPH_MAX_BOXES) /* the tank's five walls and every obstacle */

typedef struct _SphBoundary SphBoundary;

typedef enum { SPH_BOUNDARY_VELOCITY_OWN, SPH_BOUNDARY_VELOCITY_NOSLIP, SPH_BOUNDARY_VELOCITY_FREESLIP } SphBoundaryVelocity;
PETSC_EXTERN const char *const SphBoundaryVelocityTypes[];

/* A boundary rule: what sets the density (and so the Tait pressure, eq. 6) of a boundary particle. */
typedef struct {
  const char *name;               /* the registered name (SphBoundaryRuleRegister sets it) */
  const char *summary;            /* one line for the run log: what it does, with its source */
  PetscBool   integrates_density; /* its particles integrate continuity (eq. 4) with the water */
  PetscReal   wall_repulsion;     /* the water-wall repulsion's default strength with it on the walls */
  PetscBool   wetting;            /* its Compute also sets each particle's wetness (SphBoundary meff) */
  PetscBool   per_step;           /* its Compute runs once per step, at the step's first evaluation */
  PetscBool   mirrors_velocity;   /* its Compute also sets the mirrored velocity of -sph_boundary_velocity (SphBoundary vw) */
  /* Density of the owned boundary particles whose kind is set in kinds[] (SphKind), once per force
     evaluation before the sweep, from the fluid of both sets (owned and ghosts, cell-sorted, fluid
     first in each cell; set[0] is f); bs: the bodies, with their last totals F, T. The ghosts'
     copies are stale afterwards (the caller refreshes them). NULL: nothing to compute (a rule that
     integrates density). */
  PetscErrorCode (*Compute)(SphBoundary *, const SphFluid *, const SphGrid *, const SphPairSet set[2], const SphFields *f, const SphBodies *bs, const PetscBool kinds[4]);
} SphBoundaryRuleOps;

/* Register (or replace) the rule `name` (registry.h); registers the built-in ones first. */
PETSC_EXTERN PetscErrorCode SphBoundaryRuleRegister(const char name[], const SphBoundaryRuleOps *);
/* The built-in rules: dynamic, extrapolated. Once; later calls do nothing. */
PETSC_EXTERN PetscErrorCode SphBoundaryRuleRegisterAll(void);

struct _SphBoundary {
  MPI_Comm comm;
  void    *ctx; /* a rule's own scratch (NULL if none), freed by ctx_destroy */
  PetscErrorCode (*ctx_destroy)(void **ctx);
  const SphBoundaryRuleOps *walls;       /* -sph_boundary_walls: fixed boundary particles (tank, obstacles) */
  const SphBoundaryRuleOps *bodies;      /* -sph_boundary_bodies: the boundary layers of bodies */
  PetscBool                 computed[4]; /* per SphKind: density set by its rule's Compute (else continuity) */
  /* A rule with wetting: the mass with which each owned particle acts on the water (its own, times
     the wetness 0..1 of a boundary particle: 0 where it mirrors no water), set by
     SphBoundaryComputeDensity and its rule, and the ghosts' copies, which the caller fetches
     (SphHaloBcastReal). The stepper then gives the sweeps and the coupling these masses. */
  PetscBool  wetting;
  PetscReal *meff, *gmeff;
  PetscInt   meff_cap, gmeff_cap;
  PetscBool  active; /* some boundary particle of this scene has its density computed */
  /* -sph_boundary_velocity: the velocity a boundary particle shows the water's viscous terms. Its
     own (the wall's, a body's rigid motion), or mirrored through it from the water's at its ghost
     node v_g: noslip 2 v_b - v_g (the water's velocity is the wall's at its surface), freeslip
     v_g + 2 ((v_b - v_g) . n) n (no shear along it). With a mirror, vw holds every owned particle's
     (the water's own) and gvw the ghosts'; a rule with mirrors_velocity sets its particles'. */
  SphBoundaryVelocity velocity;
  PetscBool           mirror[4]; /* per SphKind: its particles show a mirrored velocity */
  PetscReal          *vw, *gvw;
  PetscInt            vw_cap, gvw_cap;
  PetscReal          *acc; /* [nb][12]: each body's a_b = A + alpha x r + w x (w x r) as A, alpha, w, x */
  PetscInt            nb;
  PetscReal           g[3];
  PetscBool           body_accel;                          /* -sph_boundary_body_acceleration: a_b with the body's lagged A, alpha */
  PetscReal           repulsion;                           /* -sph_body_repulsion: strength beta of the water-body repulsion (0: off) */
  PetscBool           repel;                               /* the repulsion runs: water, bodies and beta > 0 */
  PetscReal           rep_r0, rep_K;                       /* its range dp/2 [m] and scale beta c0^2 / dp [m/s^2] */
  PetscReal          *rep_ft;                              /* [6 nb] this rank's share of each body's repulsion force and torque */
  PetscReal           wall_repulsion;                      /* -sph_wall_repulsion: strength beta of the water-wall repulsion */
  PetscBool           wall_repulsion_set;                  /* ... given; else 0.1 for extrapolated walls, 0 for dynamic ones */
  PetscBool           wall_repel;                          /* ... and it runs: water, a tank or obstacles, beta > 0 */
  PetscReal           wall_K;                              /* its scale beta c0^2 / dp [m/s^2] (range rep_r0) */
  PetscInt            nwall;                               /* solid boxes of the fixed walls: the tank's floor and four sides, the obstacles */
  PetscReal           wall[6 * SPH_BOUNDARY_MAX_WALLS];    /* their lattice boxes lo[3], hi[3] [m] */
  PetscInt            ntank;                               /* 5 if the first boxes are the tank's, else 0 */
  PetscReal           wet[6];                              /* with a tank: the water's box inside it, lo[3], hi[3] [m] */
  PetscBool           wetface[6 * SPH_BOUNDARY_MAX_WALLS]; /* per box, faces lo x, y, z, hi x, y, z: water can touch it */
};

PETSC_EXTERN PetscErrorCode SphBoundarySetFromOptions(SphBoundary *, const SphScheme *, MPI_Comm);
/* has_fluid: the scene holds water (nothing to extrapolate otherwise); has_walls: a tank or
   obstacles; nb: bodies; fl: the fluid (set up: dp and c0 scale the repulsion, eps > 0 is XSPH). */
PETSC_EXTERN PetscErrorCode SphBoundarySetUp(SphBoundary *, PetscBool has_fluid, PetscBool has_walls, PetscInt nb, const PetscReal g[3], const SphFluid *fl);
/* The solid boxes of the fixed walls (box[6 n]: lo, hi each; at most SPH_BOUNDARY_MAX_WALLS), on the
   particle lattice (SphSceneWallBoxes): with a tank (ntank = 5) its floor and four side walls first,
   then the obstacles. The water-wall repulsion pushes from them; the mdbc rule mirrors across their
   wet faces. */
PETSC_EXTERN PetscErrorCode SphBoundarySetWalls(SphBoundary *, PetscInt ntank, PetscInt n, const PetscReal box[]);
PETSC_EXTERN PetscErrorCode SphBoundaryView(const SphBoundary *, PetscViewer);
PETSC_EXTERN PetscErrorCode SphBoundaryDestroy(SphBoundary *);
/* The nearest point p of the surface that water can touch, seen from a boundary particle at x: for a
   fixed one (kind SPH_KIND_FIXED) from the walls' boxes (SphBoundarySetWalls: through the nearest
   point of the tank's water box, or across the nearest wet face of an obstacle that holds x); for a
   body's (SPH_KIND_MOVING, body k, body-frame offset xb) from its shape's signed distance and
   outward normal (bodydistance.h). PETSC_FALSE where none is known. The boundary's normal into the
   water is (p - x) / |p - x|, the mdbc rule's ghost node 2 p - x. */
PETSC_EXTERN PetscBool SphBoundarySurfacePoint(const SphBoundary *, const SphBodies *, PetscInt kind, PetscInt k, const PetscReal xb[3], const PetscReal x[3], PetscReal p[3]);

/* The density of every owned boundary particle whose rule computes it (SphBoundaryRuleOps.Compute),
   before the sweep of each force evaluation (first: the step's first), or of the first only for a
   rule with per_step; nothing if no rule of this scene does. */
PETSC_EXTERN PetscErrorCode SphBoundaryComputeDensity(SphBoundary *, const SphFluid *, const SphGrid *, const SphPairSet set[2], const SphFields *f, const SphBodies *bs, PetscBool first);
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
/* With a mirrored velocity (-sph_boundary_velocity noslip or freeslip), before each sweep: the
   velocity the viscous terms see, vw[3 n] for the owned particles of f (the water's own, a boundary
   particle's as its rule mirrored it at the step's first evaluation) and gvw for the ghosts of h;
   NULL, NULL without. */
PETSC_EXTERN PetscErrorCode SphBoundaryViscousVelocity(SphBoundary *, const SphFields *f, SphHalo *h, const PetscReal **vw, const PetscReal **gvw);
/* Does a particle of this kind integrate continuity (the fluid; a boundary whose rule does)? */
static inline PetscBool SphBoundaryIntegratesDensity(const SphBoundary *b, PetscInt kind)
{
  return (PetscBool)!b->computed[kind];
}
#endif
