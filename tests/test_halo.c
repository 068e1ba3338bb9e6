/* Unit test of the ghost layer (src/halo.c, as built by SphDomainUpdate in src/domain.c), run on 2
   and 3 ranks. A few thousand particles at deterministic pseudo-random positions (every rank
   generates all and keeps id % size == rank), some of them boundary particles. After
   SphDomainUpdate and SphHaloUpdate, with every particle gathered to every rank (MPI_Allgatherv):
   - every particle within 2h of an owned particle is on this rank, owned or as a ghost (by id);
   - more precisely, the ghosts are exactly the particles of the other ranks' cells that touch
     (26-neighbourhood) a cell owned by this rank: none missing, none extra, none twice;
   - no ghost is also owned;
   - each ghost's position, velocity, density, mass and kind equal its owner's exactly (the pressure
     is not stored: SphFluidPressure of the density),
     its cell is the cell of its position and that cell's owner is the ghost's owner rank;
   - the grid's cell lists hold every ghost cell as one contiguous run of the ghost set;
   - after the owners change position, velocity and density, SphHaloUpdate alone brings
     every ghost to the new values exactly;
   - all of the above again after every particle moved by 0.3 of the box (most change cell, many
     change rank) and a second SphDomainUpdate rebuilt the halo;
   - on 3 ranks, when the cell map lets some rank touch cells of both others, some rank has ghosts
     from more than one rank (the counts are printed).
   Options: -n (particles, default 3000). */
#include <sphdem/domain.h>
#include <sphdem/fluid.h>
#include <sphdem/log.h>
#include "testutil.h"
#include <stdint.h>

/* Deterministic uniform numbers in [0, 1) from (id, k): splitmix64 of a combined key. */

/* Every check of the ghosts of this rank against the gathered owners G. Returns ghost sources. */
static PetscErrorCode CheckGhosts(MPI_Comm comm, const SphGrid *grid, const SphHalo *halo, const SphFields *f, const TestGlobal *G, PetscReal support, const char *stage, PetscInt *nsrc, PetscInt *nclose)
{
  PetscMPIInt rank, size;
  PetscInt    N = G->N, *where, *srcs, nmissing = 0, nextra = 0;
  char       *touch;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscMalloc1(N, &where)); /* -1 absent, 0 owned, 1 ghost */
  PetscCall(PetscCalloc1(size, &srcs));
  for (PetscInt i = 0; i < N; i++) where[i] = -1;
  for (PetscInt i = 0; i < f->n; i++) where[f->id[i]] = 0;
  for (PetscInt k = 0; k < halo->ng; k++) {
    const PetscInt64 id = halo->id[k];
    PetscCheck(id >= 0 && id < N, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt_FMT " has id %" PetscInt64_FMT " outside [0, %" PetscInt_FMT ")", stage, rank, k, id, N);
    PetscCheck(where[id] != 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt64_FMT " is both owned and a ghost", stage, rank, id);
    PetscCheck(where[id] != 1, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt64_FMT " is a ghost twice", stage, rank, id);
    where[id] = 1;
    PetscCheck(G->owner[id] != rank, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt64_FMT " is owned by this rank", stage, rank, id);
    srcs[G->owner[id]]++;
    for (int d = 0; d < 3; d++) {
      PetscCheck(halo->x[3 * k + d] == G->x[3 * id + d], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt64_FMT ": x[%d] = %.17g, owner (rank %" PetscInt_FMT ") has %.17g", stage, rank, id, d, (double)halo->x[3 * k + d], G->owner[id],
                 (double)G->x[3 * id + d]);
      PetscCheck(halo->v[3 * k + d] == G->v[3 * id + d], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt64_FMT ": v[%d] = %.17g, owner (rank %" PetscInt_FMT ") has %.17g", stage, rank, id, d, (double)halo->v[3 * k + d], G->owner[id],
                 (double)G->v[3 * id + d]);
    }
    PetscCheck(halo->rho[k] == G->rho[id], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt64_FMT ": rho = %.17g, owner has %.17g", stage, rank, id, (double)halo->rho[k], (double)G->rho[id]);
    PetscCheck(halo->m[k] == G->m[id], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt64_FMT ": m = %.17g, owner has %.17g", stage, rank, id, (double)halo->m[k], (double)G->m[id]);
    PetscCheck(halo->kind[k] == G->kind[id], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt64_FMT ": kind = %" PetscInt_FMT ", owner has %" PetscInt_FMT, stage, rank, id, halo->kind[k], G->kind[id]);
  }
  /* cells: each ghost in the cell of the position it was built with, owned by its owner rank, and
     each ghost cell one contiguous run [start, start + count) of the ghost set */
  for (PetscInt k = 0; k < halo->ng; k++) {
    const PetscInt c = halo->cell[k];
    PetscCheck(c >= 0 && c < grid->ncells && grid->owner[c] == G->owner[halo->id[k]], PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "%s: [%d] ghost %" PetscInt64_FMT " in cell %" PetscInt_FMT " owned by %" PetscInt_FMT ", but the particle is owned by rank %" PetscInt_FMT, stage, rank, halo->id[k], c, c >= 0 && c < grid->ncells ? grid->owner[c] : -99,
               G->owner[halo->id[k]]);
    PetscCheck(k >= grid->start[c] && k < grid->start[c] + grid->count[c], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt_FMT " (cell %" PetscInt_FMT ") outside its cell list range [%" PetscInt_FMT ", %" PetscInt_FMT ")", stage, rank,
               k, c, grid->start[c], grid->start[c] + grid->count[c]);
  }
  /* the exact ghost set: particles of other ranks in cells touching an owned cell */
  PetscCall(PetscCalloc1(grid->ncells, &touch));
  for (PetscInt c = 0; c < grid->ncells; c++) {
    if (grid->owner[c] == rank || grid->owner[c] < 0) continue;
    for (int s = 0; s < 27; s++)
      if (grid->owner[c + grid->full[s]] == rank) touch[c] = 1;
  }
  for (PetscInt j = 0; j < N; j++) {
    const PetscInt c = SphGridCellOf(grid, &G->x[3 * j]);
    if (G->owner[j] == rank) continue;
    if (touch[c] && where[j] != 1) nmissing++;
    if (!touch[c] && where[j] == 1) nextra++;
  }
  PetscCheck(!nmissing && !nextra, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] %" PetscInt_FMT " particles of cells touching this rank's cells are no ghosts here, %" PetscInt_FMT " ghosts lie in cells that touch none", stage, rank, nmissing, nextra);
  /* the requirement itself: everything within 2h of an owned particle is here */
  *nclose = 0;
  for (PetscInt i = 0; i < f->n; i++) {
    const PetscInt64 a = f->id[i];
    for (PetscInt b = 0; b < N; b++) {
      const PetscReal dx = G->x[3 * a] - G->x[3 * b], dy = G->x[3 * a + 1] - G->x[3 * b + 1], dz = G->x[3 * a + 2] - G->x[3 * b + 2];
      if (b == a || dx * dx + dy * dy + dz * dz >= support * support) continue;
      PetscCheck(where[b] >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt_FMT " (rank %" PetscInt_FMT ") lies within 2h of owned particle %" PetscInt64_FMT " (distance %g, 2h = %g) but is neither owned nor a ghost here", stage,
                 rank, b, G->owner[b], a, (double)PetscSqrtReal(dx * dx + dy * dy + dz * dz), (double)support);
      if (where[b] == 1) (*nclose)++;
    }
  }
  *nsrc = 0;
  for (PetscMPIInt r = 0; r < size; r++)
    if (srcs[r]) (*nsrc)++;
  PetscCall(PetscFree(touch));
  PetscCall(PetscFree(srcs));
  PetscCall(PetscFree(where));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  MPI_Comm        comm;
  PetscMPIInt     rank, size;
  SphFluid        fl;
  SphGrid         grid;
  SphPartition    part;
  SphHalo         halo;
  SphDomain       dom;
  SphParticles    ps;
  SphFields       f;
  TestGlobal      G;
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {1.2, 0.8, 0.6}, g[3] = {0, 0, -9.81}, dp = 0.04;
  PetscInt        N = 3000, nsrc, nclose, nsrc2, nclose2, nclose_tot, ng1, ng2tot, permits = 0, gpermits, maxsrc, *allsrc, *allng;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Ghost layer test on 2-3 ranks"));
  PetscCall(SphLogRegister());
  comm = PETSC_COMM_WORLD;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-n", &N, NULL));

  PetscCall(PetscMemzero(&fl, sizeof(fl)));
  {
    SphScheme sc;
    PetscCall(SphSchemeSetFromOptions(&sc, comm));
    PetscCall(SphFluidSetFromOptions(&fl, &sc, comm));
  }
  PetscCall(SphFluidSetUp(&fl, dp, 0.3, g, PETSC_TRUE));
  PetscCall(TestSetUpModules(comm, &fl, lo, hi, &grid, &part, &halo, &dom, &ps));
  PetscCall(TestCreateRandomParticles(&ps, N, lo, hi));
  PetscCall(SphParticlesGetFields(&ps, &f));
  for (PetscInt k = 0; k < f.n; k++) {
    const PetscInt64 i = f.id[k];
    for (int d = 0; d < 3; d++) f.v[3 * k + d] = TestUniform(i, 6 + d) - 0.5;
    f.rho[k] = 1000.0 + 10.0 * TestUniform(i, 4);
    f.m[k]   = 0.064 * (1.0 + 0.1 * TestUniform(i, 5));
  }
  PetscCall(SphParticlesRestoreFields(&ps, &f));

  PetscCall(SphDomainUpdate(&dom, &ps, &grid, &part, &halo, 0));
  PetscCall(SphParticlesGetFields(&ps, &f));
  PetscCall(SphHaloUpdate(&halo, &f));
  PetscCall(TestGatherAll(comm, &f, N, &G));
  PetscCall(CheckGhosts(comm, &grid, &halo, &f, &G, fl.kernel.support, "after SphDomainUpdate + SphHaloUpdate", &nsrc, &nclose));
  PetscCall(TestGlobalFree(&G));
  ng1 = halo.ng;

  /* the owners move (within a small fraction of a cell) and change state: one refresh suffices */
  for (PetscInt i = 0; i < f.n; i++) {
    const PetscInt64 id = f.id[i];
    for (int d = 0; d < 3; d++) {
      f.x[3 * i + d] += 1e-3 * (TestUniform(id, 10 + d) - 0.5);
      f.v[3 * i + d] = 2.0 * f.v[3 * i + d] + (PetscReal)id;
    }
    f.rho[i] += 1.0 + 1e-3 * (PetscReal)id;
  }
  PetscCall(SphHaloUpdate(&halo, &f));
  {
    /* the ghost set was chosen with the old positions: check values only, with cells from those */
    PetscInt bad = -1;
    PetscCall(TestGatherAll(comm, &f, N, &G));
    for (PetscInt q = 0; q < halo.ng && bad < 0; q++) {
      const PetscInt64 id = halo.id[q];
      if (halo.rho[q] != G.rho[id]) bad = q;
      for (int d = 0; d < 3; d++)
        if (halo.x[3 * q + d] != G.x[3 * id + d] || halo.v[3 * q + d] != G.v[3 * id + d]) bad = q;
    }
    PetscCheck(bad < 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "[%d] after the owners changed, SphHaloUpdate left ghost %" PetscInt64_FMT " stale: rho %.17g (owner %.17g), x0 %.17g (owner %.17g)", rank, halo.id[bad], (double)halo.rho[bad],
               (double)G.rho[halo.id[bad]], (double)halo.x[3 * bad], (double)G.x[3 * halo.id[bad]]);
    PetscCall(TestGlobalFree(&G));
  }

  /* a second step: every particle shifted by 0.3 of the box in x (wrapped), so that most cross cells
     and many cross ranks; the halo is rebuilt after the migration and must be exact again */
  for (PetscInt i = 0; i < f.n; i++) {
    const PetscInt64 id = f.id[i];
    for (int d = 0; d < 3; d++) f.x[3 * i + d] = lo[d] + (hi[d] - lo[d]) * TestUniform(id, d);
    f.x[3 * i] += 0.3 * (hi[0] - lo[0]);
    if (f.x[3 * i] >= hi[0]) f.x[3 * i] -= hi[0] - lo[0];
  }
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(SphDomainUpdate(&dom, &ps, &grid, &part, &halo, 1));
  PetscCall(SphParticlesGetFields(&ps, &f));
  PetscCall(SphHaloUpdate(&halo, &f));
  PetscCall(TestGatherAll(comm, &f, N, &G));
  PetscCall(CheckGhosts(comm, &grid, &halo, &f, &G, fl.kernel.support, "after a shift and a second SphDomainUpdate", &nsrc2, &nclose2));
  PetscCall(TestGlobalFree(&G));
  PetscCheck(dom.nmigrations >= 2, comm, PETSC_ERR_PLIB, "The shift caused no migration (%" PetscInt_FMT " in all): the test does not exercise the rebuild", dom.nmigrations);

  /* ghost sources per rank; can some rank touch the cells of two others? */
  {
    PetscInt *nb;
    PetscCall(PetscCalloc1(size, &nb));
    for (PetscInt c = 0; c < grid.ncells; c++) {
      if (grid.owner[c] != rank) continue;
      for (int s = 0; s < 27; s++) {
        const PetscInt o = grid.owner[c + grid.full[s]];
        if (o >= 0 && o != rank && grid.count[c + grid.full[s]] > 0) nb[o] = 1;
      }
    }
    for (PetscMPIInt r = 0; r < size; r++) permits += nb[r];
    permits = permits > 1;
    PetscCall(PetscFree(nb));
  }
  PetscCall(PetscMalloc2(size, &allsrc, size, &allng));
  PetscCallMPI(MPI_Allgather(&nsrc, 1, MPIU_INT, allsrc, 1, MPIU_INT, comm));
  PetscCallMPI(MPI_Allgather(&ng1, 1, MPIU_INT, allng, 1, MPIU_INT, comm));
  PetscCall(MPIU_Allreduce(&halo.ng, &ng2tot, 1, MPIU_INT, MPI_SUM, comm));
  PetscCall(MPIU_Allreduce(&permits, &gpermits, 1, MPIU_INT, MPI_MAX, comm));
  PetscCall(MPIU_Allreduce(&nclose, &nclose_tot, 1, MPIU_INT, MPI_SUM, comm));
  maxsrc = 0;
  for (PetscMPIInt r = 0; r < size; r++) maxsrc = PetscMax(maxsrc, allsrc[r]);
  PetscCall(PetscPrintf(comm, "test_halo: %d ranks, %" PetscInt_FMT " particles, %d x %d x %d cells; ghosts (source ranks) per rank:", size, N, (int)grid.n[0], (int)grid.n[1], (int)grid.n[2]));
  for (PetscMPIInt r = 0; r < size; r++) PetscCall(PetscPrintf(comm, " %" PetscInt_FMT " (%" PetscInt_FMT ")", allng[r], allsrc[r]));
  PetscCall(PetscPrintf(comm,
                        "; every particle within 2h present (%" PetscInt_FMT
                        " owned-ghost pairs within 2h), ghost set exact, values exact, refresh exact; a rank touching two others: %s; the same after a shift by 0.3 L_x and a second update (%" PetscInt_FMT " ghosts)\n",
                        nclose_tot, gpermits ? "yes" : "no", ng2tot));
  for (PetscMPIInt r = 0; r < size; r++) PetscCheck(allng[r] > 0, comm, PETSC_ERR_PLIB, "Rank %d has no ghosts: the test geometry is degenerate", r);
  PetscCheck(size < 3 || !gpermits || maxsrc > 1, comm, PETSC_ERR_PLIB, "A rank touches cells of two other ranks, but no rank has ghosts from more than one rank");
  PetscCall(PetscFree2(allsrc, allng));
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(SphParticlesDestroy(&ps));
  PetscCall(SphDomainDestroy(&dom));
  PetscCall(SphHaloDestroy(&halo));
  PetscCall(SphGridDestroy(&grid));
  PetscCall(SphFluidDestroy(&fl));
  PetscCall(PetscFinalize());
  return 0;
}
