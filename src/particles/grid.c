#include <sphdem/grid.h>
#include <sphdem/options.h>

PetscErrorCode SphGridSetFromOptions(SphGrid *g, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  g->skin = 0.05;
  PetscOptionsBegin(comm, NULL, "Cell grid options", NULL);
  PetscCall(SphOptionsReal("-grid_skin", "Relative margin on the cell size over the kernel support 2h, for the particle motion within one step [-]", "SphGridSetFromOptions", g->skin, &g->skin, NULL));
  PetscOptionsEnd();
  PetscCheck(g->skin >= 0 && g->skin <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-grid_skin must be in [0, 1], got %g", (double)g->skin);
  PetscFunctionReturn(0);
}

PetscErrorCode SphGridSetUp(SphGrid *g, MPI_Comm comm, const PetscReal lo[3], const PetscReal hi[3], PetscReal support)
{
  PetscInt s = 0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &g->rank));
  PetscCallMPI(MPI_Comm_size(comm, &g->size));
  {
    /* the cell counts in double first: a domain of many supports overflows PetscInt in the cast or
       in the product before any check on the product could run */
    PetscReal n[3], total = 1;
    for (int d = 0; d < 3; d++) {
      const PetscReal L = hi[d] - lo[d];
      PetscCheck(L > 0 && PetscIsNormalReal(L), comm, PETSC_ERR_ARG_OUTOFRANGE, "Domain box is empty or not finite in direction %c: lo %g, hi %g m", "xyz"[d], (double)lo[d], (double)hi[d]);
      n[d] = PetscMax(1.0, PetscFloorReal(L / (support * (1.0 + g->skin))));
      total *= n[d] + 2;
    }
    PetscCheck(total < 2.0e9, comm, PETSC_ERR_ARG_OUTOFRANGE, "Cell grid of %.4g x %.4g x %.4g cells (domain [%g, %g] x [%g, %g] x [%g, %g] m, cells of the kernel support %g m) too large for 32-bit indices: use a larger -dp or a smaller domain",
               (double)n[0], (double)n[1], (double)n[2], (double)lo[0], (double)hi[0], (double)lo[1], (double)hi[1], (double)lo[2], (double)hi[2], (double)support);
    for (int d = 0; d < 3; d++) {
      g->lo[d]  = lo[d];
      g->hi[d]  = hi[d];
      g->n[d]   = (PetscInt)n[d];
      g->cs[d]  = (hi[d] - lo[d]) / g->n[d];
      g->ics[d] = 1.0 / g->cs[d];
      g->N[d]   = g->n[d] + 2;
    }
  }
  g->ncells = g->N[0] * g->N[1] * g->N[2];
  for (PetscInt dz = -1; dz <= 1; dz++)
    for (PetscInt dy = -1; dy <= 1; dy++)
      for (PetscInt dx = -1; dx <= 1; dx++) {
        PetscInt off                                  = (dz * g->N[1] + dy) * g->N[0] + dx;
        g->full[(dz + 1) * 9 + (dy + 1) * 3 + dx + 1] = off;
        if (dz > 0 || (dz == 0 && dy > 0) || (dz == 0 && dy == 0 && dx > 0)) g->half[s++] = off;
      }
  PetscCall(PetscFree3(g->owner, g->start, g->count));
  PetscCall(PetscMalloc3(g->ncells, &g->owner, g->ncells, &g->start, g->ncells, &g->count));
  for (PetscInt k = 0; k < g->N[2]; k++)
    for (PetscInt j = 0; j < g->N[1]; j++)
      for (PetscInt i = 0; i < g->N[0]; i++) {
        PetscBool pad                             = (i == 0 || j == 0 || k == 0 || i == g->N[0] - 1 || j == g->N[1] - 1 || k == g->N[2] - 1);
        g->owner[(k * g->N[1] + j) * g->N[0] + i] = pad ? -1 : 0;
      }
  PetscCall(PetscArrayzero(g->count, g->ncells));
  PetscCall(PetscArrayzero(g->start, g->ncells));
  g->nactive = g->nactive_owned = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphGridView(SphGrid *g, PetscViewer v)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(v, "Cell grid: %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " cells of %.4g x %.4g x %.4g m over [%g, %g] x [%g, %g] x [%g, %g] m\n", g->n[0], g->n[1], g->n[2], (double)g->cs[0], (double)g->cs[1],
                                   (double)g->cs[2], (double)g->lo[0], (double)g->hi[0], (double)g->lo[1], (double)g->hi[1], (double)g->lo[2], (double)g->hi[2]));
  PetscFunctionReturn(0);
}

PetscErrorCode SphGridDestroy(SphGrid *g)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree3(g->owner, g->start, g->count));
  PetscCall(PetscFree(g->active));
  g->nactive = g->active_cap = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphGridClearLists(SphGrid *g)
{
  PetscFunctionBeginUser;
  for (PetscInt a = 0; a < g->nactive; a++) g->count[g->active[a]] = 0;
  g->nactive = g->nactive_owned = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphGridAddSortedSet(SphGrid *g, PetscInt n, const PetscInt cell[], PetscBool owned)
{
  PetscFunctionBeginUser;
  PetscCheck(!owned || g->nactive == 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Add the owned set first");
  for (PetscInt i = 0; i < n;) {
    PetscInt c = cell[i], i0 = i;
    while (i < n && cell[i] == c) i++;
    PetscCheck(g->count[c] == 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Cell %" PetscInt_FMT " appears twice in the cell lists: set not sorted by cell", c);
    if (g->nactive == g->active_cap) {
      PetscInt *na;
      g->active_cap = PetscMax(64, 2 * g->active_cap);
      PetscCall(PetscMalloc1(g->active_cap, &na));
      PetscCall(PetscArraycpy(na, g->active, g->nactive));
      PetscCall(PetscFree(g->active));
      g->active = na;
    }
    g->active[g->nactive++] = c;
    g->start[c]             = i0;
    g->count[c]             = i - i0;
  }
  if (owned) g->nactive_owned = g->nactive;
  PetscFunctionReturn(0);
}
