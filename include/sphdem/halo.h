#ifndef SPHDEM_HALO_H
#define SPHDEM_HALO_H
/* Ghost particles: owned particles in cells next to another rank's cells are sent there (a particle
   may go to several ranks). Ghosts live here, outside the DMSwarm, sorted by cell; a PetscSF whose
   roots are the owned particles and whose leaves are the ghost slots refreshes them each substep. */
#include <petscsf.h>
#include <sphdem/grid.h>
#include <sphdem/particles.h>

typedef struct {
  MPI_Comm    comm;
  PetscMPIInt rank, size;
  /* topology, built once per cell-to-rank map */
  PetscInt     nbcell; /* owned cells with a neighbour cell on another rank */
  PetscInt    *bcell;  /* [nbcell] ascending */
  PetscInt    *boff;   /* [nbcell+1] into bnbr */
  PetscInt    *bnbr;   /* neighbour-rank slots each boundary cell is sent to */
  PetscInt     nnbr;   /* neighbour ranks */
  PetscMPIInt *nbr;    /* [nnbr] ascending */
  /* ghosts, rebuilt each step */
  PetscInt       ng, cap;
  PetscReal     *x, *v; /* [ng][3] */
  PetscReal     *rho, *m;
  PetscInt      *kind, *cell;
  PetscInt64    *id;
  PetscInt      *body; /* body index (scenes with bodies only, else NULL) */
  PetscSF        sf;
  MPI_Datatype   vec3, int3;        /* 3 reals, 3 int32_t */
  PetscInt      *sendbuf, *recvbuf; /* (index, cell) pairs */
  PetscInt       sendcap, recvcap;
  PetscInt      *scount, *rcount; /* [nnbr] particles to and from each neighbour */
  PetscLogDouble nsent;           /* ghosts sent at the last build */
} SphHalo;

PETSC_EXTERN PetscErrorCode SphHaloCreate(MPI_Comm, SphHalo *);
PETSC_EXTERN PetscErrorCode SphHaloDestroy(SphHalo *);
/* After the cell-to-rank map changed: which owned cells border which ranks. */
PETSC_EXTERN PetscErrorCode SphHaloSetUpTopology(SphHalo *, const SphGrid *);
/* After migration and the cell sort: choose the ghosts, build the SF, fetch every ghost field, and
   add the ghost cells to the grid's cell lists. f: owned fields, checked out. */
PETSC_EXTERN PetscErrorCode SphHaloBuild(SphHalo *, SphGrid *, const SphFields *f);
/* Refresh ghost position, velocity and density from their owners. */
PETSC_EXTERN PetscErrorCode SphHaloUpdate(SphHalo *, const SphFields *f);
/* Refresh ghost density only (after the boundary particles' were extrapolated). */
PETSC_EXTERN PetscErrorCode SphHaloUpdateDensity(SphHalo *, const SphFields *f);
/* Copy one real per owned particle (indexed as f) to the ghosts (indexed as h->x). */
PETSC_EXTERN PetscErrorCode SphHaloBcastReal(SphHalo *, const PetscReal *owned, PetscReal *ghosts);
/* Copy 3 reals per owned particle (indexed as f, [n][3]) to the ghosts ([ng][3]). */
PETSC_EXTERN PetscErrorCode SphHaloBcastReal3(SphHalo *, const PetscReal *owned, PetscReal *ghosts);
/* Copy 3 integers per owned particle (indexed as f, [n][3]) to the ghosts (indexed as h->x,
   [ng][3]) of the last build: the fixed-point XSPH corrections (fluid.h). */
PETSC_EXTERN PetscErrorCode SphHaloBcastInt3(SphHalo *, const int32_t *owned, int32_t *ghosts);
#endif
