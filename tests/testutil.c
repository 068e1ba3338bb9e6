#include "testutil.h"
#include <stdint.h>

PetscReal TestUniform(PetscInt64 id, int k)
{
  uint64_t z = (uint64_t)id * 0x9E3779B97F4A7C15ULL + (uint64_t)(k + 1) * 0xD1B54A32D192ED03ULL;
  z          = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z          = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return (PetscReal)(z >> 11) * (1.0 / 9007199254740992.0);
}

SphKind TestKindOf(PetscInt64 id)
{
  const PetscReal u = TestUniform(id, 3);
  return u < 0.15 ? SPH_KIND_FIXED : (u < 0.18 ? SPH_KIND_MOVING : SPH_KIND_FLUID);
}

PetscErrorCode TestGatherAll(MPI_Comm comm, const SphFields *f, PetscInt N, TestGlobal *G)
{
  PetscMPIInt rank, size, n = (PetscMPIInt)f->n, *cnt, *dsp, *cnt3, *dsp3, tot = 0;
  PetscInt64 *id;
  PetscReal  *x, *v, *rho, *m;
  PetscInt   *kind, *seen;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscMalloc4(size, &cnt, size, &dsp, size, &cnt3, size, &dsp3));
  PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, cnt, 1, MPI_INT, comm));
  for (PetscMPIInt r = 0; r < size; r++) {
    dsp[r]  = tot;
    cnt3[r] = 3 * cnt[r];
    dsp3[r] = 3 * tot;
    tot += cnt[r];
  }
  PetscCheck(tot == N, comm, PETSC_ERR_PLIB, "%d particles after the domain update, expected %" PetscInt_FMT, tot, N);
  PetscCall(PetscMalloc6(tot, &id, 3 * tot, &x, 3 * tot, &v, tot, &rho, tot, &m, tot, &kind));
  PetscCallMPI(MPI_Allgatherv(f->id, n, MPIU_INT64, id, cnt, dsp, MPIU_INT64, comm));
  PetscCallMPI(MPI_Allgatherv(f->x, 3 * n, MPIU_REAL, x, cnt3, dsp3, MPIU_REAL, comm));
  PetscCallMPI(MPI_Allgatherv(f->v, 3 * n, MPIU_REAL, v, cnt3, dsp3, MPIU_REAL, comm));
  PetscCallMPI(MPI_Allgatherv(f->rho, n, MPIU_REAL, rho, cnt, dsp, MPIU_REAL, comm));
  PetscCallMPI(MPI_Allgatherv(f->m, n, MPIU_REAL, m, cnt, dsp, MPIU_REAL, comm));
  PetscCallMPI(MPI_Allgatherv(f->kind, n, MPIU_INT, kind, cnt, dsp, MPIU_INT, comm));
  G->N = N;
  PetscCall(PetscMalloc6(3 * N, &G->x, 3 * N, &G->v, N, &G->rho, N, &G->m, N, &G->kind, N, &G->owner));
  PetscCall(PetscCalloc1(N, &seen));
  for (PetscMPIInt r = 0; r < size; r++)
    for (PetscInt k = dsp[r]; k < dsp[r] + cnt[r]; k++) {
      const PetscInt64 i = id[k];
      PetscCheck(i >= 0 && i < N, comm, PETSC_ERR_PLIB, "Rank %d holds a particle with id %" PetscInt64_FMT " outside [0, %" PetscInt_FMT ")", r, i, N);
      PetscCheck(!seen[i], comm, PETSC_ERR_PLIB, "Particle %" PetscInt64_FMT " is owned twice (ranks %" PetscInt_FMT " and %d)", i, G->owner[i], r);
      seen[i] = 1;
      for (int d = 0; d < 3; d++) {
        G->x[3 * i + d] = x[3 * k + d];
        G->v[3 * i + d] = v[3 * k + d];
      }
      G->rho[i]   = rho[k];
      G->m[i]     = m[k];
      G->kind[i]  = kind[k];
      G->owner[i] = r;
    }
  PetscCall(PetscFree(seen));
  PetscCall(PetscFree6(id, x, v, rho, m, kind));
  PetscCall(PetscFree4(cnt, dsp, cnt3, dsp3));
  PetscFunctionReturn(0);
}

PetscErrorCode TestGlobalFree(TestGlobal *G)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree6(G->x, G->v, G->rho, G->m, G->kind, G->owner));
  PetscFunctionReturn(0);
}

PetscErrorCode TestSetUpModules(MPI_Comm comm, const SphFluid *fl, const PetscReal lo[3], const PetscReal hi[3], SphGrid *grid, SphPartition *part, SphHalo *halo, SphDomain *dom, SphParticles *ps)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(grid, sizeof(*grid)));
  PetscCall(SphGridSetFromOptions(grid, PETSC_COMM_WORLD));
  PetscCall(SphGridSetUp(grid, comm, lo, hi, fl->kernel.support));
  PetscCall(SphPartitionSetFromOptions(part, PETSC_COMM_WORLD));
  PetscCall(SphHaloCreate(comm, halo));
  PetscCall(SphDomainCreate(PETSC_COMM_WORLD, dom));
  PetscCall(SphParticlesCreate(comm, PETSC_FALSE, ps));
  PetscFunctionReturn(0);
}

PetscErrorCode TestCreateRandomParticles(SphParticles *ps, PetscInt N, const PetscReal lo[3], const PetscReal hi[3])
{
  SphFields f;
  PetscInt  nloc = 0, k = 0;

  PetscFunctionBeginUser;
  for (PetscInt64 i = 0; i < N; i++)
    if (i % ps->size == ps->rank) nloc++;
  PetscCall(SphParticlesSetLocalSize(ps, nloc));
  PetscCall(SphParticlesGetFields(ps, &f));
  for (PetscInt64 i = 0; i < N; i++) {
    if (i % ps->size != ps->rank) continue;
    for (int d = 0; d < 3; d++) {
      f.x[3 * k + d] = lo[d] + (hi[d] - lo[d]) * TestUniform(i, d);
      f.v[3 * k + d] = 0;
    }
    f.kind[k] = TestKindOf(i);
    f.id[k]   = i;
    f.rank[k] = ps->rank;
    k++;
  }
  PetscCall(SphParticlesRestoreFields(ps, &f));
  PetscFunctionReturn(0);
}

PetscErrorCode TestEvaluate(SphDomain *dom, SphParticles *ps, SphGrid *grid, SphPartition *part, SphHalo *halo, SphFluid *fl, SphFields *f, PetscBool track_mu)
{
  SphPairSet set[2];

  PetscFunctionBeginUser;
  PetscCall(SphParticlesRestoreFields(ps, f));
  PetscCall(SphDomainUpdate(dom, ps, grid, part, halo, 0));
  PetscCall(SphParticlesGetFields(ps, f));
  PetscCall(SphHaloUpdate(halo, f));
  set[0] = (SphPairSet){f->n, f->x, f->v, f->rho, f->m, f->kind, NULL};
  set[1] = (SphPairSet){halo->ng, halo->x, halo->v, halo->rho, halo->m, halo->kind, NULL};
  PetscCall(SphFluidComputeRates(fl, grid, set, track_mu));
  PetscFunctionReturn(0);
}

PetscErrorCode TestFluidSetUp(MPI_Comm comm, PetscReal dp, const PetscReal g[3], PetscReal eps, SphFluid *fl)
{
  SphScheme sc;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(fl, sizeof(*fl)));
  PetscCall(SphSchemeSetFromOptions(&sc, comm));
  PetscCall(SphFluidSetFromOptions(fl, &sc, comm));
  fl->nu    = 0;
  fl->alpha = 0;
  fl->eps   = eps;
  fl->dd    = SPH_DIFFUSION_NONE;
  PetscCall(SphFluidSetUp(fl, dp, 0.3, g, PETSC_TRUE));
  PetscFunctionReturn(0);
}
