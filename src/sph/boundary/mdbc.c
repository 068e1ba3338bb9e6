/* Boundary rule "mdbc": the modified dynamic boundary (English, Dominguez, Vacondio, Crespo, Stansby,
   Lind, Chiapponi and Gomez-Gesteira 2022, Comput. Part. Mech. 9: 1-15). Each boundary particle b
   takes the density of the water at its ghost node x_g, its mirror image across the boundary's
   surface, read by a first-order consistent interpolation and carried back along the mirror line to
   the particle, rho_b = rho_g + (x_b - x_g) . grad rho_g (ghostnode.h); with too few water
   neighbours for the first-order system, the Shepard value carried along the hydrostatic gradient
   rho0 g / c0^2 (a node above the free surface reads the pressure falling to zero there, not the
   top layer's mean); with none, rho0 (a dry wall).
   The density is bounded below by rho0 (a wall never pulls the water). The particle keeps its own
   velocity (the wall's, a body's rigid motion).

   Wetness: a particle whose ghost node lies outside the water mirrors nothing, yet would push the
   water next to it with the water's own pressure term; it acts on the water with its mass times
   its wetness, a ramp on the kernel sum of all volumes at the ghost node (SPH_MDBC_WET_LO/HI),
   through bd->meff (boundary.h).

   The surface, from the geometry: a tank wall particle mirrors through the nearest point of the
   water's box (through the face, the edge or the corner: x_g = 2 p - x_b); an obstacle particle
   across the nearest of the obstacle's faces that water can touch (not one standing on the tank's
   floor or against a wall); a body particle across the body's true surface along its outward normal
   (bodydistance.h), x_g = x_b + 2 |phi| n. The sums run over the water of the 27 cells around the
   ghost node's cell, which the rank owning that cell holds whole (its own and its ghosts): a
   boundary particle whose ghost node lies in another rank's cell sends it there (the node and the
   offset back to the particle) and gets the value back, so the result does not depend on the
   decomposition. Evaluated once per step, at its first force evaluation (the walls do not move
   within a step; DualSPHysics' default too), which halves the rule's cost. */
#include <sphdem/boundary.h>
#include <sphdem/bodydistance.h>
#include <sphdem/ghostnode.h>
#include <sphdem/log.h>

/* Smallest |det| of the scaled first-order system (English et al. 2022 use 1e-3). */
#define SPH_MDBC_DET_MIN 1e-3
/* The wetness ramp, on the kernel sum at the ghost node of water and boundary volumes alike,
   sum_j V_j W_j: 1 inside the water (the boundary fills what water does not), 0.5 on a flat free
   surface, 0.68 at a surface particle of the water's lattice, 0.32-0.44 one spacing above it. */
#define SPH_MDBC_WET_LO 0.5
#define SPH_MDBC_WET_HI 0.65

/* The value carried back from ghost node xg by e = x_b - x_g, from the water of the 27 cells around
   cell cg (this rank's), and the particle's wetness *wet. */
static PetscReal GhostValue(const SphFluid *fl, const SphGrid *g, const SphPairSet set[2], PetscInt cg, const PetscReal xg[3], const PetscReal e[3], PetscReal *wet, PetscLogDouble *npairs)
{
  const SphKernel    *K   = &fl->kernel;
  const SphKernelType kt  = fl->ktype;
  const PetscReal     s2  = K->support * K->support;
  PetscReal           rho = fl->rho0;
  int                 order;
  SphGhostSums        S;
  PetscReal           gb = 0; /* the boundary's share of the kernel sum */

  SphGhostSumsZero(&S);
  for (int n = 0; n < 27; n++) {
    PetscInt          j0, j1;
    const SphPairSet *B = &set[SphGridNeighbour(g, cg, n, &j0, &j1)];
    for (PetscInt j = j0; j < j1 && B->kind[j] == SPH_KIND_FLUID; j++) { /* the fluid comes first in a cell */
      const PetscReal r[3] = {B->x[3 * j] - xg[0], B->x[3 * j + 1] - xg[1], B->x[3 * j + 2] - xg[2]};
      const PetscReal r2   = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      if (r2 >= s2) continue;
      const PetscReal rr = PetscSqrtReal(r2);
      SphGhostSumsAdd(&S, r, SphKernelW(K, kt, rr), SphKernelF(K, kt, rr), B->m[j], B->rho[j]);
      (*npairs)++;
    }
  }
  /* the boundary's share matters only between no water (dry) and water enough alone (wet) */
  if (S.A[0] > 0 && S.A[0] < SPH_MDBC_WET_HI) {
    for (int n = 0; n < 27; n++) {
      PetscInt          j0, j1;
      const SphPairSet *B = &set[SphGridNeighbour(g, cg, n, &j0, &j1)];
      for (PetscInt j = j0; j < j1; j++) { /* the boundary particles: their rest volume (their densities are being set) */
        const PetscReal r[3] = {B->x[3 * j] - xg[0], B->x[3 * j + 1] - xg[1], B->x[3 * j + 2] - xg[2]};
        const PetscReal r2   = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        if (r2 >= s2 || B->kind[j] == SPH_KIND_FLUID || B->kind[j] == SPH_KIND_SURFACE) continue;
        gb += B->m[j] * SphKernelW(K, kt, PetscSqrtReal(r2));
      }
    }
  }
  *wet = S.A[0] > 0 ? PetscMin(1.0, PetscMax(0.0, (S.A[0] + gb / fl->rho0 - SPH_MDBC_WET_LO) / (SPH_MDBC_WET_HI - SPH_MDBC_WET_LO))) : 0.0;
  {
    /* the hydrostatic gradient, assumed where the water does not give one */
    const PetscReal k = fl->rho0 / (fl->c0 * fl->c0), G[3] = {k * fl->g[0], k * fl->g[1], k * fl->g[2]};
    SphGhostSumsSolve(&S, fl->h, SPH_MDBC_DET_MIN, G, e, &rho, &order);
  }
  return PetscMax(rho, fl->rho0);
}

/* The rule's scratch: ghost nodes in other ranks' cells, sent there (node, offset) and answered. */
typedef struct {
  PetscInt     cap, n;  /* room, and outgoing requests */
  PetscReal   *q;       /* [cap][6] x_g, e */
  PetscInt    *idx;     /* [cap] the particle each is for */
  PetscMPIInt *to;      /* [cap] the rank owning its ghost node's cell */
  PetscInt     rcap;    /* room for incoming requests */
  PetscReal   *rq, *rv; /* [rcap][6] incoming, [rcap][2] their density and wetness */
  PetscReal   *v, *sq;  /* [cap][2] the answers, [cap][6] outgoing in rank order */
  PetscInt    *perm;    /* [cap] outgoing order */
} Mdbc;

static PetscErrorCode MdbcDestroy(void **ctx)
{
  Mdbc *M = (Mdbc *)*ctx;

  PetscFunctionBeginUser;
  if (!M) PetscFunctionReturn(0);
  PetscCall(PetscFree6(M->q, M->idx, M->to, M->v, M->sq, M->perm));
  PetscCall(PetscFree2(M->rq, M->rv));
  PetscCall(PetscFree(*ctx));
  PetscFunctionReturn(0);
}

/* Room for n outgoing requests, keeping the M->n listed so far. */
static PetscErrorCode MdbcReserve(Mdbc *M, PetscInt n)
{
  PetscReal   *q, *v, *sq;
  PetscInt    *idx, *perm, cap;
  PetscMPIInt *to;

  PetscFunctionBeginUser;
  if (n <= M->cap) PetscFunctionReturn(0);
  cap = 2 * n + 64;
  PetscCall(PetscMalloc6(6 * cap, &q, cap, &idx, cap, &to, 2 * cap, &v, 6 * cap, &sq, cap, &perm));
  if (M->n) {
    PetscCall(PetscArraycpy(q, M->q, 6 * M->n));
    PetscCall(PetscArraycpy(idx, M->idx, M->n));
    PetscCall(PetscArraycpy(to, M->to, M->n));
  }
  PetscCall(PetscFree6(M->q, M->idx, M->to, M->v, M->sq, M->perm));
  M->q    = q;
  M->idx  = idx;
  M->to   = to;
  M->v    = v;
  M->sq   = sq;
  M->perm = perm;
  M->cap  = cap;
  PetscFunctionReturn(0);
}

static PetscErrorCode MdbcCompute(SphBoundary *bd, const SphFluid *fl, const SphGrid *g, const SphPairSet set[2], const SphFields *f, const SphBodies *bs, const PetscBool kinds[4])
{
  PetscLogDouble npairs = 0;
  Mdbc          *M;
  PetscMPIInt    nto = 0, nfrom, *fromranks, *toranks, tag0 = 7301, tag1 = 7302;
  PetscInt      *tocount, *fromcount, nin = 0;
  MPI_Request   *req;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_BoundaryPressure, 0, 0, 0, 0));
  if (!bd->ctx) {
    PetscCall(PetscNew(&M));
    bd->ctx         = M;
    bd->ctx_destroy = MdbcDestroy;
  }
  M    = (Mdbc *)bd->ctx;
  M->n = 0;
  PetscCall(MdbcReserve(M, 64));
  /* local ghost nodes now; the others listed for their cells' owners */
  for (PetscInt a = 0; a < g->nactive_owned; a++) {
    const PetscInt c = g->active[a], i0 = g->start[c], i1 = i0 + g->count[c];
    for (PetscInt i = i0; i < i1; i++) {
      const PetscInt   kind = f->kind[i];
      const PetscReal *xi   = &f->x[3 * i];
      PetscReal        p[3], xg[3], e[3];
      PetscBool        found;
      PetscInt         cg;

      if (!kinds[kind]) continue;
      f->rho[i] = fl->rho0;
      if (bd->wetting) bd->meff[i] = 0; /* dry until its ghost node says otherwise */
      found = SphBoundarySurfacePoint(bd, bs, kind, f->body ? f->body[i] : -1, f->xb ? &f->xb[3 * i] : NULL, xi, p);
      for (int d = 0; d < 3; d++) xg[d] = 2 * p[d] - xi[d];
      if (!found || (cg = SphGridCellOf(g, xg)) < 0 || g->owner[cg] < 0) continue; /* no surface, or the node is outside the domain: dry */
      for (int d = 0; d < 3; d++) e[d] = xi[d] - xg[d];
      if (g->owner[cg] == g->rank) {
        PetscReal wet;
        f->rho[i] = GhostValue(fl, g, set, cg, xg, e, &wet, &npairs);
        if (bd->wetting) bd->meff[i] = wet * f->m[i];
      } else {
        PetscCall(MdbcReserve(M, M->n + 1));
        for (int d = 0; d < 3; d++) {
          M->q[6 * M->n + d]     = xg[d];
          M->q[6 * M->n + 3 + d] = e[d];
        }
        M->idx[M->n] = i;
        M->to[M->n]  = (PetscMPIInt)g->owner[cg];
        M->n++;
      }
    }
  }
  /* the requests in rank order (a counting pass over the target ranks) */
  PetscCall(PetscMalloc2(g->size, &tocount, g->size, &toranks));
  for (PetscMPIInt r = 0; r < g->size; r++) tocount[r] = 0;
  for (PetscInt k = 0; k < M->n; k++) tocount[M->to[k]]++;
  for (PetscMPIInt r = 0; r < g->size; r++) {
    const PetscInt cnt = tocount[r];
    if (cnt) {
      toranks[nto] = r;
      tocount[nto] = cnt; /* compressed in place: nto <= r */
      nto++;
    }
  }
  {
    PetscInt *start;
    PetscCall(PetscMalloc1(g->size + 1, &start));
    for (PetscMPIInt r = 0; r <= g->size; r++) start[r] = 0;
    for (PetscInt k = 0; k < M->n; k++) start[M->to[k] + 1]++;
    for (PetscMPIInt r = 0; r < g->size; r++) start[r + 1] += start[r];
    for (PetscInt k = 0; k < M->n; k++) M->perm[start[M->to[k]]++] = k;
    for (PetscInt k = 0; k < M->n; k++)
      for (int d = 0; d < 6; d++) M->sq[6 * k + d] = M->q[6 * M->perm[k] + d];
    PetscCall(PetscFree(start));
  }
  PetscCall(PetscCommBuildTwoSided(bd->comm, 1, MPIU_INT, nto, toranks, tocount, &nfrom, &fromranks, &fromcount));
  for (PetscMPIInt k = 0; k < nfrom; k++) nin += fromcount[k];
  if (nin > M->rcap) {
    PetscCall(PetscFree2(M->rq, M->rv));
    M->rcap = 2 * nin + 64;
    PetscCall(PetscMalloc2(6 * M->rcap, &M->rq, 2 * M->rcap, &M->rv));
  }
  PetscCall(PetscMalloc1(2 * (nto + nfrom) + 1, &req));
  {
    PetscInt o = 0, p = 0;
    for (PetscMPIInt k = 0; k < nfrom; k++, o += fromcount[k - 1]) PetscCallMPI(MPI_Irecv(&M->rq[6 * o], (PetscMPIInt)(6 * fromcount[k]), MPIU_REAL, fromranks[k], tag0, bd->comm, &req[k]));
    for (PetscMPIInt k = 0; k < nto; k++, p += tocount[k - 1]) PetscCallMPI(MPI_Isend(&M->sq[6 * p], (PetscMPIInt)(6 * tocount[k]), MPIU_REAL, toranks[k], tag0, bd->comm, &req[nfrom + k]));
    PetscCallMPI(MPI_Waitall(nfrom + nto, req, MPI_STATUSES_IGNORE));
  }
  /* answer the others' ghost nodes, which lie in this rank's cells */
  for (PetscInt k = 0; k < nin; k++) {
    const PetscReal *xg = &M->rq[6 * k], *e = &M->rq[6 * k + 3];
    const PetscInt   cg = SphGridCellOf(g, xg);
    M->rv[2 * k]        = fl->rho0;
    M->rv[2 * k + 1]    = 0;
    if (cg >= 0 && g->owner[cg] == g->rank) M->rv[2 * k] = GhostValue(fl, g, set, cg, xg, e, &M->rv[2 * k + 1], &npairs);
  }
  {
    PetscInt o = 0, p = 0;
    for (PetscMPIInt k = 0; k < nto; k++, p += tocount[k - 1]) PetscCallMPI(MPI_Irecv(&M->v[2 * p], (PetscMPIInt)(2 * tocount[k]), MPIU_REAL, toranks[k], tag1, bd->comm, &req[k]));
    for (PetscMPIInt k = 0; k < nfrom; k++, o += fromcount[k - 1]) PetscCallMPI(MPI_Isend(&M->rv[2 * o], (PetscMPIInt)(2 * fromcount[k]), MPIU_REAL, fromranks[k], tag1, bd->comm, &req[nto + k]));
    PetscCallMPI(MPI_Waitall(nfrom + nto, req, MPI_STATUSES_IGNORE));
  }
  for (PetscInt k = 0; k < M->n; k++) {
    const PetscInt i = M->idx[M->perm[k]];
    f->rho[i]        = M->v[2 * k];
    if (bd->wetting) bd->meff[i] = M->v[2 * k + 1] * f->m[i];
  }
  PetscCall(PetscFree(req));
  PetscCall(PetscFree(fromranks));
  PetscCall(PetscFree(fromcount));
  PetscCall(PetscFree2(tocount, toranks));
  PetscCall(PetscLogFlops(60.0 * npairs));
  PetscCall(PetscLogEventEnd(SPH_BoundaryPressure, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

const SphBoundaryRuleOps SphBoundaryRuleOps_mdbc = {
    .summary            = "density of the water at the mirrored ghost node, first-order consistent (English et al. 2022)",
    .integrates_density = PETSC_FALSE,
    .wall_repulsion     = 0.0,
    .wetting            = PETSC_TRUE,
    .per_step           = PETSC_TRUE,
    .Compute            = MdbcCompute,
};
