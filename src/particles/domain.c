#include <sphdem/domain.h>
#include <sphdem/log.h>

PetscErrorCode SphDomainCreate(MPI_Comm comm, SphDomain *dom)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(dom, sizeof(*dom)));
  dom->comm = comm;
  PetscFunctionReturn(0);
}

PetscErrorCode SphDomainDestroy(SphDomain *dom)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(dom->cell, dom->work));
  PetscCall(PetscFree3(dom->lidx, dom->ocell, dom->hist));
  dom->cap = 0;
  PetscFunctionReturn(0);
}

static PetscErrorCode DomainReserve(SphDomain *dom, PetscInt n)
{
  PetscFunctionBeginUser;
  if (n <= dom->cap && dom->cell) PetscFunctionReturn(0);
  PetscCall(PetscFree2(dom->cell, dom->work));
  dom->cap = n + n / 50 + 64; /* 2 % slack: a particle costs memory in every array */
  PetscCall(PetscMalloc2(dom->cap, &dom->cell, dom->cap, &dom->work));
  PetscFunctionReturn(0);
}

/* After the cell-to-rank map changed: the owned-cell index used by the sort, and the halo topology. */
static PetscErrorCode DomainSetUpMap(SphDomain *dom, SphGrid *g, SphHalo *halo)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree3(dom->lidx, dom->ocell, dom->hist));
  dom->nocell = 0;
  for (PetscInt c = 0; c < g->ncells; c++)
    if (g->owner[c] == g->rank) dom->nocell++;
  PetscCall(PetscMalloc3(g->ncells, &dom->lidx, dom->nocell + 1, &dom->ocell, 2 * dom->nocell + 1, &dom->hist));
  dom->nocell = 0;
  for (PetscInt c = 0; c < g->ncells; c++) {
    dom->lidx[c] = -1;
    if (g->owner[c] == g->rank) {
      dom->lidx[c]              = dom->nocell;
      dom->ocell[dom->nocell++] = c;
    }
  }
  PetscCall(SphHaloSetUpTopology(halo, g));
  PetscFunctionReturn(0);
}

/* Cell and destination of every owned particle; returns local counts of movers and leavers. */
static PetscErrorCode DomainBin(SphDomain *dom, SphParticles *ps, const SphGrid *g, PetscInt *nmove, PetscInt *nout)
{
  SphFields f;

  PetscFunctionBeginUser;
  PetscCall(SphParticlesGetFields(ps, &f));
  PetscCall(DomainReserve(dom, f.n));
  *nmove = *nout = 0;
  for (PetscInt i = 0; i < f.n; i++) {
    const PetscInt c = SphGridCellOf(g, &f.x[3 * i]);
    dom->cell[i]     = c;
    if (c < 0) {
      dom->work[i] = -1;
      (*nout)++;
    } else {
      dom->work[i] = g->owner[c];
      if (dom->work[i] != g->rank) (*nmove)++;
    }
  }
  PetscCall(SphParticlesRestoreFields(ps, &f));
  PetscFunctionReturn(0);
}

/* Partition the cells for the given work per cell (this rank's part; summed inside). */
static PetscErrorCode DomainPartition(SphDomain *dom, SphGrid *g, SphPartition *part, SphHalo *halo, const PetscInt work[])
{
  PetscInt *old = NULL;

  PetscFunctionBeginUser;
  if (dom->decomposed) {
    /* the partitioner wants a rank for every cell: padding cells (always empty) count as rank 0 */
    PetscCall(PetscMalloc1(g->ncells, &old));
    for (PetscInt c = 0; c < g->ncells; c++) old[c] = g->owner[c] < 0 ? 0 : g->owner[c];
  }
  {
    /* METIS partitions blocks of 2 x 2 x 2 cells once the grid is large: the graph, and METIS's
       memory on rank 0, shrink eightfold while a block is still far smaller than a rank's part */
    const PetscInt b = g->ncells >= 8192 * g->size ? 2 : 1;
    PetscInt       C[3], nc, *cw, *co, *cold = NULL;
    for (int d = 0; d < 3; d++) C[d] = (g->N[d] + b - 1) / b;
    nc = C[0] * C[1] * C[2];
    PetscCall(PetscCalloc2(nc, &cw, nc, &co));
    if (old) {
      PetscCall(PetscMalloc1(nc, &cold));
      for (PetscInt q = 0; q < nc; q++) cold[q] = -1;
    }
    for (PetscInt k = 0; k < g->N[2]; k++)
      for (PetscInt j = 0; j < g->N[1]; j++)
        for (PetscInt i = 0; i < g->N[0]; i++) {
          const PetscInt c = (k * g->N[1] + j) * g->N[0] + i, q = ((k / b) * C[1] + j / b) * C[0] + i / b;
          cw[q] += work[c];
          if (old && (cold[q] < 0 || g->owner[c] >= 0)) cold[q] = old[c]; /* an interior cell's owner wins */
        }
    PetscCall(SphPartitionCells(dom->comm, part->objective, C, cw, cold, co));
    for (PetscInt k = 0; k < g->N[2]; k++)
      for (PetscInt j = 0; j < g->N[1]; j++)
        for (PetscInt i = 0; i < g->N[0]; i++) g->owner[(k * g->N[1] + j) * g->N[0] + i] = co[((k / b) * C[1] + j / b) * C[0] + i / b];
    PetscCall(PetscFree2(cw, co));
    PetscCall(PetscFree(cold));
  }
  /* padding cells stay nobody's: they never hold particles */
  for (PetscInt k = 0; k < g->N[2]; k++)
    for (PetscInt j = 0; j < g->N[1]; j++)
      for (PetscInt i = 0; i < g->N[0]; i++)
        if (i == 0 || j == 0 || k == 0 || i == g->N[0] - 1 || j == g->N[1] - 1 || k == g->N[2] - 1) g->owner[(k * g->N[1] + j) * g->N[0] + i] = -1;
  PetscCall(PetscFree(old));
  PetscCall(DomainSetUpMap(dom, g, halo));
  part->nrepartitions++;
  dom->decomposed = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphDomainDecompose(SphDomain *dom, SphGrid *g, SphPartition *part, SphHalo *halo, const PetscInt work[])
{
  PetscFunctionBeginUser;
  PetscCall(DomainPartition(dom, g, part, halo, work));
  PetscFunctionReturn(0);
}

/* Work of this rank's particles, per cell (for a repartition) and in all. */
static PetscErrorCode DomainWork(SphDomain *dom, SphParticles *ps, const SphGrid *g, PetscInt *count, PetscInt *total)
{
  SphFields f;

  PetscFunctionBeginUser;
  PetscCall(SphParticlesGetFields(ps, &f));
  *total = 0;
  for (PetscInt i = 0; i < f.n; i++) {
    const PetscInt w = SphDomainWork(f.kind[i]);
    if (count && dom->cell[i] >= 0) count[dom->cell[i]] += w;
    *total += w;
  }
  if (dom->cellpairs)
    for (PetscInt q = 0; q < dom->nocell; q++) {
      const PetscInt c = dom->ocell[q], w = dom->cellpairs[c] / SPH_WORK_PAIRS;
      if (count) count[c] += w;
      *total += w;
    }
  PetscCall(SphParticlesRestoreFields(ps, &f));
  PetscFunctionReturn(0);
}

/* Load imbalance of the map in g for the work per cell of this rank's share (summed inside): what a
   repartition reached. The measured part of the load is known only where it was measured, so this
   is computed from the cells, not from the new owners' own counts. */
static PetscErrorCode DomainProjectedImbalance(const SphDomain *dom, const SphGrid *g, const PetscInt work[], PetscReal *imbalance)
{
  PetscInt64 *loc, *tot, max = 0, sum = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc2(g->size, &loc, g->size, &tot));
  for (PetscInt c = 0; c < g->ncells; c++)
    if (g->owner[c] >= 0) loc[g->owner[c]] += work[c];
  PetscCallMPI(MPI_Allreduce(loc, tot, g->size, MPIU_INT64, MPI_SUM, dom->comm));
  for (PetscMPIInt r = 0; r < g->size; r++) {
    max = PetscMax(max, tot[r]);
    sum += tot[r];
  }
  *imbalance = sum > 0 ? (PetscReal)max * g->size / (PetscReal)sum : 1.0;
  PetscCall(PetscFree2(loc, tot));
  PetscFunctionReturn(0);
}

static PetscErrorCode DomainRepartition(SphDomain *dom, SphParticles *ps, SphGrid *g, SphPartition *part, SphHalo *halo)
{
  PetscInt n, *count, total;

  PetscFunctionBeginUser;
  PetscCall(SphParticlesGetLocalSize(ps, &n));
  PetscCall(PetscCalloc1(g->ncells, &count));
  PetscCall(DomainWork(dom, ps, g, count, &total));
  PetscCall(DomainPartition(dom, g, part, halo, count));
  PetscCall(DomainProjectedImbalance(dom, g, count, &dom->imbalance_reached));
  PetscCall(PetscFree(count));
  for (PetscInt i = 0; i < n; i++) dom->work[i] = dom->cell[i] < 0 ? -1 : g->owner[dom->cell[i]];
  PetscFunctionReturn(0);
}

static PetscErrorCode DomainMigrate(SphDomain *dom, SphParticles *ps, SphGrid *g, PetscInt nmove, PetscInt nout)
{
  PetscInt loc[2] = {nmove, nout}, glob[2];

  PetscFunctionBeginUser;
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_INT, MPI_SUM, dom->comm));
  if (glob[0] + glob[1] > 0) {
    PetscCall(SphParticlesMigrate(ps, dom->work));
    dom->nremoved += glob[1];
    dom->nmigrations++;
    PetscCall(DomainBin(dom, ps, g, &nmove, &nout));
    PetscCheck(nmove == 0 && nout == 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Migration left %" PetscInt_FMT " particles on the wrong rank", nmove + nout);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphDomainUpdate(SphDomain *dom, SphParticles *ps, SphGrid *g, SphPartition *part, SphHalo *halo, PetscInt step)
{
  PetscInt  nmove, nout, n;
  SphFields f;
  PetscBool sorted = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_Migrate, 0, 0, 0, 0));
  PetscCall(DomainBin(dom, ps, g, &nmove, &nout));
  if (!dom->decomposed) {
    PetscCall(DomainRepartition(dom, ps, g, part, halo));
    nmove = 0;
    PetscCall(SphParticlesGetLocalSize(ps, &n));
    for (PetscInt i = 0; i < n; i++)
      if (dom->work[i] >= 0 && dom->work[i] != g->rank) nmove++;
  }
  PetscCall(DomainMigrate(dom, ps, g, nmove, nout));
  /* the load is measured after this step's migration, so a repartition answers the current state */
  if (g->size > 1 && step > 0 && step % part->check_interval == 0) {
    PetscInt w;
    PetscCall(SphParticlesGetLocalSize(ps, &n));
    PetscCall(DomainWork(dom, ps, g, NULL, &w));
    PetscCall(SphPartitionImbalance(dom->comm, w, &dom->imbalance));
    /* Repartition above the threshold, unless the last repartition could do no better than this:
       with fewer occupied cells than ranks, or a few crowded cells, the best partition stays
       above the threshold and repartitioning again at every check would only cost. A new attempt
       then waits until the imbalance has grown by the threshold factor over what was reached. */
    if (dom->imbalance > part->imbalance_max && dom->imbalance > dom->imbalance_reached * part->imbalance_max) {
      PetscCall(DomainRepartition(dom, ps, g, part, halo));
      nmove = 0;
      for (PetscInt i = 0; i < n; i++)
        if (dom->work[i] != g->rank) nmove++;
      PetscCall(DomainMigrate(dom, ps, g, nmove, 0));
    }
  }
  PetscCall(PetscLogEventEnd(SPH_Migrate, 0, 0, 0, 0));

  /* Counting sort of the owned particles by cell (cells ascending), so neighbours sit together, and
     within a cell the fluid first: a boundary particle pairs with fluid only, so the sweep reads
     just the fluid part of each neighbour cell for it. Key 2 (cell slot) + (not fluid). */
  PetscCall(PetscLogEventBegin(SPH_Sort, 0, 0, 0, 0));
  PetscCall(SphParticlesGetLocalSize(ps, &n));
  PetscCall(PetscArrayzero(dom->hist, 2 * dom->nocell + 1));
  PetscCall(SphParticlesGetFields(ps, &f));
  {
    PetscInt prev = -1;
    for (PetscInt i = 0; i < n; i++) {
      const PetscInt k = 2 * dom->lidx[dom->cell[i]] + (f.kind[i] != SPH_KIND_FLUID);
      dom->hist[k + 1]++;
      if (k < prev) sorted = PETSC_FALSE;
      prev = k;
    }
  }
  if (!sorted) {
    for (PetscInt k = 0; k < 2 * dom->nocell; k++) dom->hist[k + 1] += dom->hist[k];
    for (PetscInt i = 0; i < n; i++) dom->work[dom->hist[2 * dom->lidx[dom->cell[i]] + (f.kind[i] != SPH_KIND_FLUID)]++] = i;
  }
  PetscCall(SphParticlesRestoreFields(ps, &f));
  if (!sorted) {
    PetscCall(SphParticlesPermute(ps, dom->work));
    for (PetscInt i = 0; i < n; i++) dom->work[i] = dom->cell[dom->work[i]];
    PetscCall(PetscArraycpy(dom->cell, dom->work, n));
    dom->nsorts++;
  }
  PetscCall(PetscLogEventEnd(SPH_Sort, 0, 0, 0, 0));

  PetscCall(PetscLogEventBegin(SPH_CellList, 0, 0, 0, 0));
  PetscCall(SphGridClearLists(g));
  PetscCall(SphGridAddSortedSet(g, n, dom->cell, PETSC_TRUE));
  PetscCall(PetscLogEventEnd(SPH_CellList, 0, 0, 0, 0));
  PetscCall(SphParticlesGetFields(ps, &f));
  PetscCall(SphHaloBuild(halo, g, &f));
  PetscCall(SphParticlesRestoreFields(ps, &f));
  PetscFunctionReturn(0);
}

/* Checkpoint part: the count of particles that left the domain since the start. */
PetscErrorCode SphDomainCheckpointSave(SphDomain *dom, SphCheckpointFile *cf)
{
  const int64_t nremoved = dom->nremoved;

  PetscFunctionBeginUser;
  PetscCall(SphH5WriteAttribute(cf->fid, "nremoved", H5T_STD_I64LE, H5T_NATIVE_INT64, &nremoved, cf->fname));
  PetscFunctionReturn(0);
}

PetscErrorCode SphDomainCheckpointLoad(SphDomain *dom, SphCheckpointFile *cf)
{
  int64_t nremoved;

  PetscFunctionBeginUser;
  PetscCall(SphH5ReadAttribute(cf->comm, cf->fid, "nremoved", H5T_NATIVE_INT64, &nremoved, cf->fname));
  dom->nremoved = (PetscInt)nremoved;
  PetscFunctionReturn(0);
}
