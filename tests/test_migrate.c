/* Unit test of the domain update (src/domain.c: binning, removal, SphParticlesMigrate, the cell sort
   and, with -test_repartition, the load-driven repartition), run on 1, 2 and 3 ranks.
   Every particle carries values that are a known function of its id: rho = 1000 + id,
   mass = 1 + 1e-3 id, v = (id, -2 id, id/2 + 1), kind = id % 3, and a deterministic pseudo-random position in the box.
   After each SphDomainUpdate the test checks: the global count and SphDomain.nremoved, the sorted
   list of ids (gathered) against the expected one, every value and the position of every particle
   against its id, the cell sort (cell index non-decreasing over the owned particles, dom->cell and
   the grid's cell lists consistent with it), that every owned particle lies in a cell this rank owns
   (grid->owner[cell] == rank) and that its DMSwarm_rank is this rank, and that no ghost is owned.
   Stages: (1) the first decomposition; (2) every particle shifted by 0.3 of the box in x and 0.25
   in y, wrapped, except a few sent out of the domain (beyond the upper x face, just below the lower
   y face, or to a NaN position) and a few put exactly on the lower x face (kept); (3) an update
   without motion: no migration, no sort; (4) with -test_repartition (2 or more ranks), every
   particle moved into the lower corner of the box (x -> lo + 0.4 (x - lo)), check_interval = 1 and
   imbalance_max = 1.05: a repartition must happen within two updates and the particle imbalance
   must drop below what the old map gives the corner. The load check counts the particles a rank
   owns before this update's migration, so the repartition may come one update late;
   -test_repartition_max_updates 1 demands it in the first update after the move.
   -test_grid_resetup instead sets one SphGrid up twice, for two boxes of different shape.
   Options: -n (particles, default 3000), -test_repartition, -test_repartition_max_updates,
   -test_grid_resetup. */
#include <sphdem/domain.h>
#include <sphdem/fluid.h>
#include <sphdem/log.h>
#include "testutil.h"
#include <stdint.h>
#include <math.h>

typedef struct {
  MPI_Comm     comm;
  PetscMPIInt  rank, size;
  PetscInt     N;
  PetscReal    lo[3], hi[3];
  SphFluid     fl;
  SphGrid      grid;
  SphPartition part;
  SphHalo      halo;
  SphDomain    dom;
  SphParticles ps;
  PetscReal   *X;     /* [N][3] expected position of every id */
  PetscBool   *alive; /* [N] expected to be in the domain */
  PetscInt    *owner; /* [N] owner rank at the last check, -1 if gone */
} Ctx;

static void Values(PetscInt64 id, PetscReal v[3], PetscReal *rho, PetscReal *m, PetscInt *kind)
{
  const PetscReal d = (PetscReal)id;
  v[0]              = d;
  v[1]              = -2.0 * d;
  v[2]              = 0.5 * d + 1.0;
  *rho              = 1000.0 + d;
  *m                = 1.0 + 1e-3 * d;
  *kind             = (PetscInt)(id % 3);
}

static PetscBool Inside(const Ctx *c, const PetscReal x[3])
{
  for (int d = 0; d < 3; d++)
    if (!(x[d] >= c->lo[d] && x[d] < c->hi[d])) return PETSC_FALSE;
  return PETSC_TRUE;
}

/* Every invariant of the state after a domain update. Returns the number of particles (all ranks)
   whose rank changed since the last check, and the particle imbalance. */
static PetscErrorCode CheckState(Ctx *c, const char *stage, PetscInt *arrived, PetscReal *imbalance)
{
  SphFields   f;
  PetscInt    nexp = 0, Nglob, prev = -1, sumcount = 0, *own, *ownall, narr = 0;
  PetscMPIInt n, *cnt, *dsp, tot = 0;
  PetscInt64 *ids, *all;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < c->N; i++)
    if (c->alive[i]) nexp++;
  PetscCall(SphParticlesGetGlobalSize(&c->ps, &Nglob));
  PetscCheck(Nglob == nexp, c->comm, PETSC_ERR_PLIB, "%s: %" PetscInt_FMT " particles in the domain, expected %" PetscInt_FMT, stage, Nglob, nexp);
  PetscCheck(c->dom.nremoved == c->N - nexp, c->comm, PETSC_ERR_PLIB, "%s: SphDomain.nremoved = %" PetscInt_FMT ", but %" PetscInt_FMT " particles left the domain", stage, c->dom.nremoved, c->N - nexp);
  PetscCall(SphParticlesGetFields(&c->ps, &f));
  n = (PetscMPIInt)f.n;
  /* local: values, position, cell, owner, sort, cell lists */
  for (PetscInt i = 0; i < f.n; i++) {
    const PetscInt64 id = f.id[i];
    PetscReal        v[3], rho, m;
    PetscInt         kind, cell;
    PetscCheck(id >= 0 && id < c->N && c->alive[id], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] slot %" PetscInt_FMT " holds id %" PetscInt64_FMT ", which should not exist", stage, c->rank, i, id);
    Values(id, v, &rho, &m, &kind);
    for (int d = 0; d < 3; d++) {
      PetscCheck(f.x[3 * i + d] == c->X[3 * id + d], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt64_FMT ": x[%d] = %.17g, expected %.17g", stage, c->rank, id, d, (double)f.x[3 * i + d], (double)c->X[3 * id + d]);
      PetscCheck(f.v[3 * i + d] == v[d], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt64_FMT ": v[%d] = %g, expected %g", stage, c->rank, id, d, (double)f.v[3 * i + d], (double)v[d]);
    }
    PetscCheck(f.rho[i] == rho && f.m[i] == m && f.kind[i] == kind, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt64_FMT ": rho %.17g, m %.17g, kind %" PetscInt_FMT "; expected %.17g, %.17g, %" PetscInt_FMT, stage, c->rank, id,
               (double)f.rho[i], (double)f.m[i], f.kind[i], (double)rho, (double)m, kind);
    PetscCheck(f.rank[i] == c->rank, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt64_FMT " has DMSwarm_rank %" PetscInt_FMT, stage, c->rank, id, f.rank[i]);
    cell = SphGridCellOf(&c->grid, &f.x[3 * i]);
    PetscCheck(cell >= 0 && c->grid.owner[cell] == c->rank, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] particle %" PetscInt64_FMT " lies in cell %" PetscInt_FMT ", owned by rank %" PetscInt_FMT, stage, c->rank, id, cell,
               cell >= 0 ? c->grid.owner[cell] : -99);
    PetscCheck(cell >= prev, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] not sorted by cell: slot %" PetscInt_FMT " (particle %" PetscInt64_FMT ") is in cell %" PetscInt_FMT " after cell %" PetscInt_FMT, stage, c->rank, i, id, cell, prev);
    PetscCheck(c->dom.cell[i] == cell, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] dom->cell[%" PetscInt_FMT "] = %" PetscInt_FMT ", but the particle is in cell %" PetscInt_FMT, stage, c->rank, i, c->dom.cell[i], cell);
    PetscCheck(i >= c->grid.start[cell] && i < c->grid.start[cell] + c->grid.count[cell], PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] slot %" PetscInt_FMT " outside the cell list [%" PetscInt_FMT ", %" PetscInt_FMT ") of its cell %" PetscInt_FMT,
               stage, c->rank, i, c->grid.start[cell], c->grid.start[cell] + c->grid.count[cell], cell);
    prev = cell;
  }
  for (PetscInt a = 0; a < c->grid.nactive_owned; a++) sumcount += c->grid.count[c->grid.active[a]];
  PetscCheck(sumcount == f.n, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] the owned cell lists hold %" PetscInt_FMT " particles, the rank owns %" PetscInt_FMT, stage, c->rank, sumcount, f.n);
  /* the ghosts of the rebuilt halo are not owned, and come from another rank's cell */
  for (PetscInt k = 0; k < c->halo.ng; k++) {
    const PetscInt cg = c->halo.cell[k];
    PetscCheck(cg >= 0 && c->grid.owner[cg] >= 0 && c->grid.owner[cg] != c->rank, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: [%d] ghost %" PetscInt64_FMT " in cell %" PetscInt_FMT " owned by %" PetscInt_FMT, stage, c->rank, c->halo.id[k], cg,
               cg >= 0 ? c->grid.owner[cg] : -99);
  }
  /* global: the sorted ids are exactly the expected ones */
  PetscCall(PetscMalloc2(c->size, &cnt, c->size, &dsp));
  PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, cnt, 1, MPI_INT, c->comm));
  for (PetscMPIInt r = 0; r < c->size; r++) {
    dsp[r] = tot;
    tot += cnt[r];
  }
  PetscCall(PetscMalloc2(PetscMax(n, 1), &ids, PetscMax(tot, 1), &all));
  for (PetscInt i = 0; i < f.n; i++) ids[i] = f.id[i];
  PetscCallMPI(MPI_Allgatherv(ids, n, MPIU_INT64, all, cnt, dsp, MPIU_INT64, c->comm));
  PetscCall(PetscSortInt64(tot, all));
  {
    PetscInt q = 0;
    for (PetscInt64 id = 0; id < c->N; id++) {
      if (!c->alive[id]) continue;
      PetscCheck(q < tot && all[q] == id, c->comm, PETSC_ERR_PLIB, "%s: sorted id list differs from the expected one at position %" PetscInt_FMT ": %" PetscInt64_FMT " instead of %" PetscInt64_FMT, stage, q, q < tot ? all[q] : (PetscInt64)-1, id);
      q++;
    }
    PetscCheck(q == tot, c->comm, PETSC_ERR_PLIB, "%s: %d ids gathered, %" PetscInt_FMT " expected", stage, tot, q);
  }
  /* who moved rank since the last check */
  PetscCall(PetscMalloc2(c->N, &own, c->N, &ownall));
  for (PetscInt i = 0; i < c->N; i++) own[i] = -1;
  for (PetscInt i = 0; i < f.n; i++) own[f.id[i]] = c->rank;
  PetscCall(MPIU_Allreduce(own, ownall, c->N, MPIU_INT, MPI_MAX, c->comm));
  for (PetscInt i = 0; i < c->N; i++) {
    if (ownall[i] >= 0 && c->owner[i] >= 0 && ownall[i] != c->owner[i]) narr++;
    c->owner[i] = ownall[i];
  }
  *arrived = narr;
  PetscCall(PetscFree2(own, ownall));
  PetscCall(PetscFree2(ids, all));
  PetscCall(PetscFree2(cnt, dsp));
  PetscCall(SphParticlesRestoreFields(&c->ps, &f));
  PetscCall(SphPartitionImbalance(c->comm, (PetscInt)n, imbalance));
  PetscFunctionReturn(0);
}

/* Apply a motion to the owned particles and to the expected positions of all ids alike. */
typedef void (*MoveFn)(const Ctx *, PetscInt64 id, PetscReal x[3]);

static void MoveShift(const Ctx *c, PetscInt64 id, PetscReal x[3])
{
  const PetscReal L0 = c->hi[0] - c->lo[0], L1 = c->hi[1] - c->lo[1];
  x[0] += 0.3 * L0;
  if (x[0] >= c->hi[0]) x[0] -= L0;
  x[1] += 0.25 * L1;
  if (x[1] >= c->hi[1]) x[1] -= L1;
  if (id % 53 == 0) x[0] = c->lo[0];        /* exactly on the lower face: stays */
  if (id % 41 == 0) x[0] = c->hi[0] + 0.05; /* beyond the upper x face */
  if (id % 43 == 0) x[1] = c->lo[1] - 1e-9; /* just below the lower y face */
  if (id % 47 == 0) x[2] = NAN;             /* broken state */
}

static void MoveCorner(const Ctx *c, PetscInt64 id, PetscReal x[3])
{
  for (int d = 0; d < 3; d++) x[d] = c->lo[d] + 0.4 * (x[d] - c->lo[d]);
}

static PetscErrorCode Move(Ctx *c, MoveFn fn)
{
  SphFields f;

  PetscFunctionBeginUser;
  PetscCall(SphParticlesGetFields(&c->ps, &f));
  for (PetscInt i = 0; i < f.n; i++) fn(c, f.id[i], &f.x[3 * i]);
  PetscCall(SphParticlesRestoreFields(&c->ps, &f));
  for (PetscInt64 id = 0; id < c->N; id++) {
    if (!c->alive[id]) continue;
    fn(c, id, &c->X[3 * id]);
    c->alive[id] = Inside(c, &c->X[3 * id]);
  }
  PetscFunctionReturn(0);
}

/* Particle imbalance the current map would give the current positions (what a migration without
   repartition would produce). */
static PetscErrorCode MapImbalance(Ctx *c, PetscReal *imb)
{
  PetscInt  *load, *gload;
  PetscInt64 tot = 0, mx = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc2(c->size, &load, c->size, &gload));
  {
    SphFields f;
    PetscCall(SphParticlesGetFields(&c->ps, &f));
    for (PetscInt i = 0; i < f.n; i++) {
      const PetscInt cell = SphGridCellOf(&c->grid, &f.x[3 * i]);
      if (cell >= 0) load[c->grid.owner[cell]]++;
    }
    PetscCall(SphParticlesRestoreFields(&c->ps, &f));
  }
  PetscCall(MPIU_Allreduce(load, gload, c->size, MPIU_INT, MPI_SUM, c->comm));
  for (PetscMPIInt r = 0; r < c->size; r++) {
    tot += gload[r];
    mx = PetscMax(mx, (PetscInt64)gload[r]);
  }
  *imb = tot ? (PetscReal)mx * c->size / (PetscReal)tot : 1.0;
  PetscCall(PetscFree2(load, gload));
  PetscFunctionReturn(0);
}

/* -test_grid_resetup: SphGridSetUp frees and reallocates its maps, so a grid can be set up again for
   another box. Two tiny grids, 1 x 29998 x 1 cells and then 29998 x 1 x 1 cells (270 000 padded cells
   each), must both set up. */
static PetscErrorCode TestGridResetup(MPI_Comm comm)
{
  SphGrid         gr;
  const PetscReal lo[3] = {0, 0, 0}, hiA[3] = {1, 29998, 1}, hiB[3] = {29998, 1, 1};

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&gr, sizeof(gr)));
  PetscCall(SphGridSetFromOptions(&gr, PETSC_COMM_WORLD));
  gr.skin = 0; /* cells of exactly the support, 1 m */
  PetscCall(SphGridSetUp(&gr, comm, lo, hiA, 1.0));
  PetscCheck(gr.N[0] == 3 && gr.N[1] == 30000 && gr.N[2] == 3, comm, PETSC_ERR_PLIB, "grid A: %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " padded cells, expected 3 x 30000 x 3", gr.N[0], gr.N[1], gr.N[2]);
  PetscCall(SphGridSetUp(&gr, comm, lo, hiB, 1.0));
  PetscCheck(gr.N[0] == 30000 && gr.N[1] == 3 && gr.N[2] == 3 && gr.ncells == 270000, comm, PETSC_ERR_PLIB, "grid B: %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " padded cells, expected 30000 x 3 x 3", gr.N[0], gr.N[1], gr.N[2]);
  PetscCall(PetscPrintf(comm, "  grid set up again for another box: 3 x 30000 x 3 then 30000 x 3 x 3 padded cells\n"));
  PetscCall(SphGridDestroy(&gr));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  Ctx             c;
  SphFields       f;
  const PetscReal g[3] = {0, 0, -9.81}, dp = 0.04;
  PetscInt        nloc = 0, k = 0, narr, gone, nmig, nsort, step = 0;
  PetscReal       imb;
  PetscInt        maxupd = 2;
  PetscBool       repart = PETSC_FALSE, resetup = PETSC_FALSE;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Domain update test: migration, removal, sort, repartition"));
  PetscCall(SphLogRegister());
  PetscCall(PetscMemzero(&c, sizeof(c)));
  c.comm  = PETSC_COMM_WORLD;
  c.N     = 3000;
  c.lo[0] = c.lo[1] = c.lo[2] = 0;
  c.hi[0]                     = 1.2;
  c.hi[1]                     = 0.8;
  c.hi[2]                     = 0.6;
  PetscCallMPI(MPI_Comm_rank(c.comm, &c.rank));
  PetscCallMPI(MPI_Comm_size(c.comm, &c.size));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-n", &c.N, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-test_repartition", &repart, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-test_repartition_max_updates", &maxupd, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-test_grid_resetup", &resetup, NULL));
  if (resetup) {
    PetscCall(TestGridResetup(c.comm));
    PetscCall(PetscPrintf(c.comm, "test_migrate -test_grid_resetup: passed\n"));
    PetscCall(PetscFinalize());
    return 0;
  }

  {
    SphScheme sc;
    PetscCall(SphSchemeSetFromOptions(&sc, c.comm));
    PetscCall(SphFluidSetFromOptions(&c.fl, &sc, c.comm));
  }
  PetscCall(SphFluidSetUp(&c.fl, dp, 0.3, g, PETSC_TRUE));
  PetscCall(SphGridSetFromOptions(&c.grid, PETSC_COMM_WORLD));
  PetscCall(SphGridSetUp(&c.grid, c.comm, c.lo, c.hi, c.fl.kernel.support));
  PetscCall(SphPartitionSetFromOptions(&c.part, PETSC_COMM_WORLD));
  PetscCall(SphHaloCreate(c.comm, &c.halo));
  PetscCall(SphDomainCreate(PETSC_COMM_WORLD, &c.dom));
  PetscCall(SphParticlesCreate(c.comm, PETSC_FALSE, &c.ps));
  PetscCall(PetscMalloc3(3 * c.N, &c.X, c.N, &c.alive, c.N, &c.owner));

  for (PetscInt64 i = 0; i < c.N; i++) {
    for (int d = 0; d < 3; d++) c.X[3 * i + d] = c.lo[d] + (c.hi[d] - c.lo[d]) * TestUniform(i, d);
    c.alive[i] = PETSC_TRUE;
    c.owner[i] = -1;
    if (i % c.size == c.rank) nloc++;
  }
  PetscCall(SphParticlesSetLocalSize(&c.ps, nloc));
  PetscCall(SphParticlesGetFields(&c.ps, &f));
  for (PetscInt64 i = 0; i < c.N; i++) {
    if (i % c.size != c.rank) continue;
    for (int d = 0; d < 3; d++) f.x[3 * k + d] = c.X[3 * i + d];
    Values(i, &f.v[3 * k], &f.rho[k], &f.m[k], &f.kind[k]);
    f.id[k]   = i;
    f.rank[k] = c.rank;
    k++;
  }
  PetscCall(SphParticlesRestoreFields(&c.ps, &f));

  /* 1. first decomposition */
  PetscCall(SphDomainUpdate(&c.dom, &c.ps, &c.grid, &c.part, &c.halo, step++));
  PetscCall(CheckState(&c, "first decomposition", &narr, &imb));
  PetscCall(PetscPrintf(c.comm, "  first decomposition: %" PetscInt_FMT " particles, imbalance %.3f, %" PetscInt_FMT " migration(s), %" PetscInt_FMT " sort(s)\n", c.N, (double)imb, c.dom.nmigrations, c.dom.nsorts));
  PetscCheck(c.part.nrepartitions == 1, c.comm, PETSC_ERR_PLIB, "first decomposition: %" PetscInt_FMT " partitions, expected 1", c.part.nrepartitions);

  /* 2. shift, wrap, a few out */
  nmig = c.dom.nmigrations;
  PetscCall(Move(&c, MoveShift));
  gone = 0;
  for (PetscInt i = 0; i < c.N; i++)
    if (!c.alive[i]) gone++;
  PetscCall(SphDomainUpdate(&c.dom, &c.ps, &c.grid, &c.part, &c.halo, step++));
  PetscCall(CheckState(&c, "after the shift", &narr, &imb));
  {
    const PetscInt garr = narr; /* already a global count */
    PetscCall(PetscPrintf(
        c.comm, "  shift by 0.3 L_x, 0.25 L_y: %" PetscInt_FMT " removed (nremoved %" PetscInt_FMT "), %" PetscInt_FMT " particles left, %" PetscInt_FMT " changed rank, imbalance %.3f; ids, values, positions, cell sort and cell owners correct\n",
        gone, c.dom.nremoved, c.N - gone, garr, (double)imb));
    PetscCheck(gone > 0 && gone < c.N / 10, c.comm, PETSC_ERR_PLIB, "the shift removed %" PetscInt_FMT " particles: the test set-up is wrong", gone);
    PetscCheck(c.size == 1 || garr > c.N / 10, c.comm, PETSC_ERR_PLIB, "only %" PetscInt_FMT " particles changed rank: the test does not exercise the migration", garr);
    PetscCheck(c.dom.nmigrations == nmig + 1, c.comm, PETSC_ERR_PLIB, "after the shift: %" PetscInt_FMT " migrations, expected %" PetscInt_FMT, c.dom.nmigrations, nmig + 1);
  }

  /* 3. nothing moves: no migration and no sort */
  nmig  = c.dom.nmigrations;
  nsort = c.dom.nsorts;
  PetscCall(SphDomainUpdate(&c.dom, &c.ps, &c.grid, &c.part, &c.halo, step++));
  PetscCall(CheckState(&c, "update without motion", &narr, &imb));
  PetscCheck(c.dom.nmigrations == nmig && c.dom.nsorts == nsort, c.comm, PETSC_ERR_PLIB, "update without motion: migrations %" PetscInt_FMT " -> %" PetscInt_FMT ", sorts %" PetscInt_FMT " -> %" PetscInt_FMT ", expected no change", nmig,
             c.dom.nmigrations, nsort, c.dom.nsorts);
  PetscCall(PetscPrintf(c.comm, "  update without motion: no migration, no sort, state unchanged\n"));

  /* 4. everything into a corner: the load check must repartition */
  if (repart && c.size > 1) {
    PetscInt  nrep = c.part.nrepartitions, nupd = 0;
    PetscReal imb_old = 0;

    c.part.check_interval = 1;
    c.part.imbalance_max  = 1.05;
    PetscCall(Move(&c, MoveCorner));
    PetscCall(MapImbalance(&c, &imb_old));
    while (c.part.nrepartitions == nrep && nupd < maxupd) {
      PetscCall(SphDomainUpdate(&c.dom, &c.ps, &c.grid, &c.part, &c.halo, step++));
      nupd++;
      PetscCall(CheckState(&c, nupd == 1 ? "first update after the move to the corner" : "second update after the move to the corner", &narr, &imb));
    }
    PetscCall(PetscPrintf(
        c.comm, "  all particles in the corner: the old map gives imbalance %.3f; %" PetscInt_FMT " repartition(s) after %" PetscInt_FMT " update(s) (check interval 1, threshold 1.05), imbalance now %.3f; ids, values, cell sort and owners correct\n",
        (double)imb_old, c.part.nrepartitions - nrep, nupd, (double)imb));
    PetscCheck(c.part.nrepartitions > nrep, c.comm, PETSC_ERR_PLIB, "no repartition within %" PetscInt_FMT " update(s) although the old map gives imbalance %.3f > 1.05", maxupd, (double)imb_old);
    PetscCheck(imb < imb_old, c.comm, PETSC_ERR_PLIB, "the repartition did not reduce the imbalance: %.3f, the old map gave %.3f", (double)imb, (double)imb_old);
  }

  PetscCall(PetscPrintf(c.comm, "test_migrate: %d rank(s), all checks passed\n", c.size));
  PetscCall(PetscFree3(c.X, c.alive, c.owner));
  PetscCall(SphParticlesDestroy(&c.ps));
  PetscCall(SphDomainDestroy(&c.dom));
  PetscCall(SphHaloDestroy(&c.halo));
  PetscCall(SphGridDestroy(&c.grid));
  PetscCall(SphFluidDestroy(&c.fl));
  PetscCall(PetscFinalize());
  return 0;
}
