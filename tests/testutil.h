/* Shared helpers of the particle unit tests (neighbours, halo, migration): deterministic random
   numbers keyed by particle id, and every particle gathered to every rank for brute-force checks. */
#ifndef SPHDEM_TESTUTIL_H
#define SPHDEM_TESTUTIL_H
#include <sphdem/particles.h>
#include <sphdem/domain.h>
#include <sphdem/fluid.h>

/* Deterministic uniform number in [0, 1) from (id, k), the same on any rank count. */
PetscReal TestUniform(PetscInt64 id, int k);
/* Kind of particle id: 15 % fixed, 3 % moving, the rest fluid. */
SphKind TestKindOf(PetscInt64 id);

/* All particles on every rank, indexed by id, and their owner rank. */
typedef struct {
  PetscInt   N;
  PetscReal *x, *v, *rho, *m;
  PetscInt  *kind, *owner;
} TestGlobal;

/* Gather the owned particles of every rank; checks that ids 0..N-1 are each owned exactly once. */
PetscErrorCode TestGatherAll(MPI_Comm, const SphFields *, PetscInt N, TestGlobal *);
PetscErrorCode TestGlobalFree(TestGlobal *);

/* The fluid of the sweep tests: the default scheme's, without viscosity or density diffusion, XSPH
   eps, set up for dp, a 0.3 m depth and gravity g. */
PetscErrorCode TestFluidSetUp(MPI_Comm, PetscReal dp, const PetscReal g[3], PetscReal eps, SphFluid *fl);
/* Grid (box lo-hi, cells for fl's support), partition options, halo, domain and an empty store. */
PetscErrorCode TestSetUpModules(MPI_Comm, const SphFluid *fl, const PetscReal lo[3], const PetscReal hi[3], SphGrid *, SphPartition *, SphHalo *, SphDomain *, SphParticles *);
/* N particles at TestUniform positions in the box, this rank holding id mod size; sets position,
   id, rank, kind (TestKindOf), and zero velocities; the caller sets the other fields by id. */
PetscErrorCode TestCreateRandomParticles(SphParticles *, PetscInt N, const PetscReal lo[3], const PetscReal hi[3]);
/* One evaluation exactly as a step of SphTSSolve does it: the domain update (migration, halo
   build), the ghosts' refresh and the sweep over {owned, ghosts}. f is checked out before and after. */
PetscErrorCode TestEvaluate(SphDomain *, SphParticles *, SphGrid *, SphPartition *, SphHalo *, SphFluid *, SphFields *f, PetscBool track_mu);
#endif
