/* Shared helpers of the particle unit tests (neighbours, halo, migration): deterministic random
   numbers keyed by particle id, and every particle gathered to every rank for brute-force checks. */
#ifndef SPHDEM_TESTUTIL_H
#define SPHDEM_TESTUTIL_H
#include <sphdem/particles.h>

/* Deterministic uniform number in [0, 1) from (id, k), the same on any rank count. */
PetscReal TestUniform(PetscInt64 id, int k);
/* Kind of particle id: 15 % fixed, 3 % moving, the rest fluid. */
SphKind TestKindOf(PetscInt64 id);

/* All particles on every rank, indexed by id, and their owner rank. */
typedef struct {
  PetscInt   N;
  PetscReal *x, *v, *rho, *p, *m;
  PetscInt  *kind, *owner;
} TestGlobal;

/* Gather the owned particles of every rank; checks that ids 0..N-1 are each owned exactly once. */
PetscErrorCode TestGatherAll(MPI_Comm, const SphFields *, PetscInt N, TestGlobal *);
PetscErrorCode TestGlobalFree(TestGlobal *);
#endif
