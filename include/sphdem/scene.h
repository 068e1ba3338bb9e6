#ifndef SPHDEM_SCENE_H
#define SPHDEM_SCENE_H
/* The scene, read from PETSc options: particle spacing, an open-top box tank, fluid blocks, fixed box
   obstacles, gravity and the domain box. Walls and obstacles stand where the options put them,
   whatever dp: the tank's wall layers lie dp/2, 3dp/2, ... behind its inner faces, and an obstacle's
   particles on its own lattice, the outer ones half a spacing inside its faces. The water sits on
   the lattice anchor + (i + 1/2) dp; with a tank, the whole columns of dp that fit inside it,
   centred across it in x and y, from its floor up. */
#include <sphdem/particles.h>
#include <sphdem/fluid.h>
#include <sphdem/grid.h>
#include <sphdem/bodies.h>

#define SPH_MAX_BOXES 64

typedef struct {
  PetscReal        dp; /* -dp [m] */
  PetscBool        has_tank;
  PetscReal        tank_origin[3]; /* -tank_origin: inner corner [m] */
  PetscReal        tank_size[3];   /* -tank_size: inner size [m] */
  PetscInt         layers;         /* -boundary_layers */
  PetscInt         nfluid, nobstacle;
  PetscReal        fluid[6 * SPH_MAX_BOXES];    /* -fluid_boxes x0,y0,z0,x1,y1,z1,... */
  PetscReal        obstacle[6 * SPH_MAX_BOXES]; /* -obstacle_boxes */
  PetscReal        g[3];                        /* -gravity */
  PetscReal        domain_lo[3], domain_hi[3];
  PetscReal        anchor[3];                                                               /* the water's lattice */
  PetscInt         ncol[3];                                                                 /* with a tank: whole columns of dp inside it (z: layers up to its top) */
  PetscReal        depth;                                                                   /* deepest fluid block [m] */
  PetscInt         nfluid_particles, nwall_particles, nobstacle_particles, nbody_particles; /* global */
  const SphBodies *bodies;                                                                  /* the rigid bodies (set by the application; NULL or n = 0: none) */
} SphScene;

PETSC_EXTERN PetscErrorCode SphSceneSetFromOptions(SphScene *, MPI_Comm);
/* The domain box and the automatic number of wall layers need the kernel support 2h. */
PETSC_EXTERN PetscErrorCode SphSceneSetDomain(SphScene *, PetscReal support, MPI_Comm);
/* Work per cell of the scene's particles, for the first partition: each rank adds its share
   (id modulo size) into work[ncells]; the partitioner sums over ranks. */
PETSC_EXTERN PetscErrorCode SphSceneCountWork(SphScene *, const SphFluid *, const SphGrid *, SphParticles *, PetscInt work[]);
/* Create the particles in the cells this rank owns (grid->owner), with the hydrostatic density of
   eq. 16 and the pressure of eq. 6: no particle needs to move after generation. */
PETSC_EXTERN PetscErrorCode SphSceneGenerate(SphScene *, const SphFluid *, const SphGrid *, SphParticles *);
PETSC_EXTERN PetscErrorCode SphSceneView(SphScene *, PetscViewer);
/* The fixed walls as solid boxes: the tank's floor and four side walls (as thick as its layers, the
   sides as high as their whole layers reach), their inner faces the tank's, then each obstacle's box
   as given; *n boxes into box[6 (5 + nobstacle)]. */
PETSC_EXTERN PetscErrorCode SphSceneWallBoxes(const SphScene *, PetscInt *n, PetscReal box[]);
/* The hydrostatic start density (eq. 16) of a particle of this kind at x: its depth below the top of
   the fluid blocks over it (widened for wall particles beside the water); rho0 without water. */
PETSC_EXTERN PetscReal SphSceneStartDensity(const SphScene *, const SphFluid *, const PetscReal x[3], SphKind);
/* Checkpoint part: dp (attribute), checked on load against the options'. */
PETSC_EXTERN PetscErrorCode SphSceneCheckpointSave(SphScene *, SphCheckpointFile *);
PETSC_EXTERN PetscErrorCode SphSceneCheckpointLoad(SphScene *, SphCheckpointFile *);
#endif
