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

   Wetness: a wall particle beside or above the free surface mirrors no water, yet it would fill
   the kernel of the surface water next to it and push that water off the wall with the water's
   own pressure term (in a still tank, a slosh along the walls). Such a particle acts on the water
   with its mass times its wetness, through bd->meff (boundary.h): 1 where water lies in front of
   it on its normal line (within SPH_MDBC_WET_LO spacings of the line), 0 from SPH_MDBC_WET_HI
   spacings off it, so a wall's row at the waterline is wet and the rows above it are dry. A floor
   (normal within 45 degrees of the upward vertical) is always wet: water rests on it, and its dry
   part ahead of a surge still holds and brakes the front (dam break, doc/validation.md).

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
/* The wetness ramp, on the distance from the particle's normal line (through x_b toward its ghost
   node) to the nearest water particle in front of it [dp], and the floors' cosine to the vertical. */
#define SPH_MDBC_WET_LO    0.6
#define SPH_MDBC_WET_HI    1.0
#define SPH_MDBC_FLOOR_COS 0.7
/* A ghost node's answer: the density, the wetness, the water's velocity there and whether it has one */
#define NANS 6

/* The rule's scratch: ghost nodes in other ranks' cells, sent there (node, offset) and answered;
   and, per evaluation, what the ghost-node sums read: single-precision coordinates of both sets for
   the distance filter (as the pair sweep's, fluid.c), the water at the head of each cell, and one
   node's candidate list. */
typedef struct {
  PetscInt     cap, n;  /* room, and outgoing requests */
  PetscReal   *q;       /* [cap][6] x_g, e */
  PetscInt    *idx;     /* [cap] the particle each is for */
  PetscMPIInt *to;      /* [cap] the rank owning its ghost node's cell */
  PetscInt     rcap;    /* room for incoming requests */
  PetscReal   *rq, *rv; /* [rcap][6] incoming, [rcap][NANS] their answers */
  PetscReal   *v, *sq;  /* [cap][NANS] the answers, [cap][6] outgoing in rank order */
  PetscInt    *perm;    /* [cap] outgoing order */
  float       *xf[2], *yf[2], *zf[2];
  PetscInt     fcap[2];
  PetscInt    *nfl, nflcap; /* [ncells] water particles first in each active cell, 0 elsewhere */
  PetscInt    *jl;          /* [jcap] a node's candidates: index, and set in js */
  int         *js, *mk;
  PetscReal   *rx, *ry, *rz, *W, *F, *m, *V; /* [jcap] its neighbours: x_j - x_g, kernel, mass, volume */
  PetscReal   *vx, *vy, *vz;                 /* [jcap] ... and velocity, with a mirrored velocity */
  PetscInt     jcap;
} Mdbc;

/* The value carried back from ghost node xg by e = x_b - x_g, from the water of the cells around
   cell cg (this rank's) within the kernel's support of xg, and the particle's wetness *wet. */
static PetscReal GhostValue(Mdbc *M, const SphFluid *fl, const SphGrid *g, const SphPairSet set[2], PetscInt cg, const PetscReal xg[3], const PetscReal e[3], PetscBool mirror, PetscReal *wet, PetscReal vg[4], PetscLogDouble *npairs)
{
  const SphKernel    *K   = &fl->kernel;
  const SphKernelType kt  = fl->ktype;
  const PetscReal     s2  = K->support * K->support;
  const float         s2f = (float)(s2 * (1.0 + 1e-4)), xgf = (float)xg[0], ygf = (float)xg[1], zgf = (float)xg[2];
  PetscReal           rho = fl->rho0, lo2[3], hi2[3];
  int                 order;
  SphGhostSums        S;
  PetscInt            nh = 0;
  PetscInt *restrict jl  = M->jl;
  int *restrict js = M->js, *restrict mk = M->mk;

  /* squared distances from xg to its cell's lower and upper faces: a neighbour cell farther than
     the support holds no neighbour */
  for (int d = 0; d < 3; d++) {
    const PetscReal u = (xg[d] - g->lo[d]) * g->ics[d], f = u - PetscFloorReal(u);
    lo2[d] = PetscSqr(f * g->cs[d]);
    hi2[d] = PetscSqr((1 - f) * g->cs[d]);
  }
  SphGhostSumsZero(&S);
  for (int dz = -1; dz <= 1; dz++)
    for (int dy = -1; dy <= 1; dy++)
      for (int dx = -1; dx <= 1; dx++) {
        const PetscReal dd = (dx < 0 ? lo2[0] : dx > 0 ? hi2[0] : 0) + (dy < 0 ? lo2[1] : dy > 0 ? hi2[1] : 0) + (dz < 0 ? lo2[2] : dz > 0 ? hi2[2] : 0);
        const int       n  = (dz + 1) * 9 + (dy + 1) * 3 + dx + 1;
        PetscInt        j0, j1;
        if (dd >= s2) continue;
        const int      sb = SphGridNeighbour(g, cg, n, &j0, &j1);
        const PetscInt nf = M->nfl[cg + g->full[n]]; /* the fluid comes first in a cell */
        const float   *X = M->xf[sb] + j0, *Y = M->yf[sb] + j0, *Z = M->zf[sb] + j0;
        /* the single-precision filter over contiguous coordinates, slightly generous; the exact
           test in double follows */
        for (PetscInt k = 0; k < nf; k++) {
          const float ex = X[k] - xgf, ey = Y[k] - ygf, ez = Z[k] - zgf;
          mk[k] = (ex * ex + ey * ey + ez * ez) < s2f;
        }
        for (PetscInt k = 0; k < nf; k++) {
          jl[nh] = j0 + k;
          js[nh] = sb;
          nh += mk[k];
        }
      }
  {
    /* the unit normal from x_b toward its ghost node, for the wetness */
    const PetscReal el     = PetscSqrtReal(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    const PetscReal n[3]   = {el > 0 ? -e[0] / el : 0, el > 0 ? -e[1] / el : 0, el > 0 ? -e[2] / el : 0};
    PetscReal       lat2   = PETSC_MAX_REAL;
    PetscReal *restrict rx = M->rx, *restrict ry = M->ry, *restrict rz = M->rz, *restrict W = M->W, *restrict F = M->F, *restrict m = M->m, *restrict V = M->V;
    PetscInt nn = 0;
    /* the exact test in double; the neighbours gathered contiguous (W holds r^2 until the kernel) */
    for (PetscInt l = 0; l < nh; l++) {
      const SphPairSet *B  = &set[js[l]];
      const PetscInt    j  = jl[l];
      const PetscReal   dx = B->x[3 * j] - xg[0], dy = B->x[3 * j + 1] - xg[1], dz = B->x[3 * j + 2] - xg[2];
      const PetscReal   r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= s2) continue;
      rx[nn] = dx;
      ry[nn] = dy;
      rz[nn] = dz;
      W[nn]  = r2;
      m[nn]  = B->m[j];
      V[nn]  = B->m[j] / B->rho[j];
      if (mirror) {
        M->vx[nn] = B->v[3 * j];
        M->vy[nn] = B->v[3 * j + 1];
        M->vz[nn] = B->v[3 * j + 2];
      }
      nn++;
    }
    /* the kernel, a loop per type so that each vectorises */
    if (kt == SPH_KERNEL_WENDLAND)
      for (PetscInt k = 0; k < nn; k++) {
        const PetscReal rr = PetscSqrtReal(W[k]);
        F[k]               = SphKernelF(K, SPH_KERNEL_WENDLAND, rr);
        W[k]               = SphKernelW(K, SPH_KERNEL_WENDLAND, rr);
      }
    else
      for (PetscInt k = 0; k < nn; k++) {
        const PetscReal rr = PetscSqrtReal(W[k]);
        F[k]               = SphKernelF(K, SPH_KERNEL_CUBIC, rr);
        W[k]               = SphKernelW(K, SPH_KERNEL_CUBIC, rr);
      }
      /* the wetness: the nearest water in front of the particle, by its distance off the normal line
       (x_j - x_b = r - e: its part along n, and the rest) */
#pragma omp simd reduction(min : lat2)
    for (PetscInt k = 0; k < nn; k++) {
      const PetscReal d0 = rx[k] - e[0], d1 = ry[k] - e[1], d2 = rz[k] - e[2], a = d0 * n[0] + d1 * n[1] + d2 * n[2];
      const PetscReal t = d0 * d0 + d1 * d1 + d2 * d2 - a * a;
      lat2              = a > 0 && t < lat2 ? t : lat2;
    }
    SphGhostSumsAccumulate(&S, nn, rx, ry, rz, W, F, m, V);
    *npairs += nn;
    if (mirror) {
      /* the water's velocity at the node itself (vg[3]: 1 if it has one) */
      const PetscReal *vc[3] = {M->vx, M->vy, M->vz};
      PetscBool        ok    = PETSC_TRUE;
      for (int c = 0; c < 3 && ok; c++) {
        PetscReal bf[4];
        SphGhostFieldAccumulate(nn, rx, ry, rz, W, F, V, vc[c], bf);
        ok = SphGhostFieldSolve(&S, fl->h, SPH_MDBC_DET_MIN, bf, &vg[c]);
      }
      vg[3] = ok ? 1.0 : 0.0;
    }
    if (fl->gmag > 0 && el > 0 && (n[0] * fl->g[0] + n[1] * fl->g[1] + n[2] * fl->g[2]) < -SPH_MDBC_FLOOR_COS * fl->gmag) *wet = 1.0; /* a floor: water rests on it */
    else if (el == 0) *wet = nn > 0 ? 1.0 : 0.0;                                                                                      /* on the surface itself: no line (boundary particles lie below it) */
    else if (lat2 == PETSC_MAX_REAL) *wet = 0.0;
    else {
      const PetscReal lat = PetscSqrtReal(PetscMax(lat2, 0.0)) / fl->dp;
      *wet                = PetscMin(1.0, PetscMax(0.0, (SPH_MDBC_WET_HI - lat) / (SPH_MDBC_WET_HI - SPH_MDBC_WET_LO)));
    }
  }
  {
    /* the hydrostatic gradient, assumed where the water does not give one */
    const PetscReal k = fl->rho0 / (fl->c0 * fl->c0), G[3] = {k * fl->g[0], k * fl->g[1], k * fl->g[2]};
    SphGhostSumsSolve(&S, fl->h, SPH_MDBC_DET_MIN, G, e, &rho, &order);
  }
  return PetscMax(rho, fl->rho0);
}

static PetscErrorCode MdbcDestroy(void **ctx)
{
  Mdbc *M = (Mdbc *)*ctx;

  PetscFunctionBeginUser;
  if (!M) PetscFunctionReturn(0);
  PetscCall(PetscFree6(M->q, M->idx, M->to, M->v, M->sq, M->perm));
  PetscCall(PetscFree2(M->rq, M->rv));
  for (int s = 0; s < 2; s++) PetscCall(PetscFree3(M->xf[s], M->yf[s], M->zf[s]));
  PetscCall(PetscFree(M->nfl));
  PetscCall(PetscFree3(M->jl, M->js, M->mk));
  PetscCall(PetscFree7(M->rx, M->ry, M->rz, M->W, M->F, M->m, M->V));
  PetscCall(PetscFree3(M->vx, M->vy, M->vz));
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
  PetscCall(PetscMalloc6(6 * cap, &q, cap, &idx, cap, &to, NANS * cap, &v, 6 * cap, &sq, cap, &perm));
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

/* What the ghost-node sums of this evaluation read (Mdbc): the sets' coordinates in single
   precision, each active cell's water count, room for a node's candidates. */
static PetscErrorCode MdbcPrepare(Mdbc *M, const SphGrid *g, const SphPairSet set[2])
{
  PetscFunctionBeginUser;
  for (int s = 0; s < 2; s++) {
    const SphPairSet *S = &set[s];
    if (S->n > M->fcap[s]) {
      PetscCall(PetscFree3(M->xf[s], M->yf[s], M->zf[s]));
      M->fcap[s] = S->n + S->n / 50 + 64;
      PetscCall(PetscMalloc3(M->fcap[s], &M->xf[s], M->fcap[s], &M->yf[s], M->fcap[s], &M->zf[s]));
    }
    for (PetscInt i = 0; i < S->n; i++) {
      M->xf[s][i] = (float)S->x[3 * i];
      M->yf[s][i] = (float)S->x[3 * i + 1];
      M->zf[s][i] = (float)S->x[3 * i + 2];
    }
  }
  if (g->ncells > M->nflcap) {
    PetscCall(PetscFree(M->nfl));
    M->nflcap = g->ncells;
    PetscCall(PetscMalloc1(M->nflcap, &M->nfl));
  }
  PetscCall(PetscArrayzero(M->nfl, g->ncells));
  for (PetscInt a = 0; a < g->nactive; a++) {
    const PetscInt  c = g->active[a];
    const PetscInt *k = set[a < g->nactive_owned ? 0 : 1].kind + g->start[c];
    PetscInt        m = 0;
    while (m < g->count[c] && k[m] == SPH_KIND_FLUID) m++;
    M->nfl[c] = m;
  }
  {
    const PetscInt need = 27 * SphGridMaxCellCount(g);
    if (need > M->jcap) {
      PetscCall(PetscFree3(M->jl, M->js, M->mk));
      PetscCall(PetscFree7(M->rx, M->ry, M->rz, M->W, M->F, M->m, M->V));
      PetscCall(PetscFree3(M->vx, M->vy, M->vz));
      M->jcap = need + need / 10 + 64;
      PetscCall(PetscMalloc3(M->jcap, &M->jl, M->jcap, &M->js, M->jcap, &M->mk));
      PetscCall(PetscMalloc7(M->jcap, &M->rx, M->jcap, &M->ry, M->jcap, &M->rz, M->jcap, &M->W, M->jcap, &M->F, M->jcap, &M->m, M->jcap, &M->V));
      PetscCall(PetscMalloc3(M->jcap, &M->vx, M->jcap, &M->vy, M->jcap, &M->vz));
    }
  }
  PetscFunctionReturn(0);
}

/* The velocity particle i shows the water's viscous terms (boundary.h, -sph_boundary_velocity),
   mirrored through its own from the water's at its ghost node, vg[0..2] (vg[3] > 0: the node had
   water; else its own); e = x_b - x_g, along minus the normal. */
static void Mirror(SphBoundary *bd, const SphFields *f, PetscInt i, const PetscReal e[3], const PetscReal vg[4])
{
  const PetscReal *vb = &f->v[3 * i];
  PetscReal       *w  = &bd->vw[3 * i];
  const PetscReal  el = PetscSqrtReal(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);

  if (!bd->mirror[f->kind[i]]) return;
  if (!(vg[3] > 0)) {
    for (int d = 0; d < 3; d++) w[d] = vb[d];
  } else if (bd->velocity == SPH_BOUNDARY_VELOCITY_NOSLIP) {
    for (int d = 0; d < 3; d++) w[d] = 2 * vb[d] - vg[d];
  } else {
    /* free slip: the water's tangential velocity, its normal one reflected through the wall's */
    const PetscReal n[3] = {el > 0 ? -e[0] / el : 0, el > 0 ? -e[1] / el : 0, el > 0 ? -e[2] / el : 0};
    const PetscReal s    = (vb[0] - vg[0]) * n[0] + (vb[1] - vg[1]) * n[1] + (vb[2] - vg[2]) * n[2];
    for (int d = 0; d < 3; d++) w[d] = vg[d] + 2 * s * n[d];
  }
}

static PetscErrorCode MdbcCompute(SphBoundary *bd, const SphFluid *fl, const SphGrid *g, const SphPairSet set[2], const SphFields *f, const SphBodies *bs, const PetscBool kinds[4])
{
  /* the water's velocity at the ghost nodes too, where a kind of this pass mirrors it */
  const PetscBool mirror = (PetscBool)((kinds[SPH_KIND_FIXED] && bd->mirror[SPH_KIND_FIXED]) || (kinds[SPH_KIND_MOVING] && bd->mirror[SPH_KIND_MOVING]));
  PetscLogDouble  npairs = 0;
  Mdbc           *M;
  PetscMPIInt     nto = 0, nfrom, *fromranks, *toranks, tag0 = 7301, tag1 = 7302;
  PetscInt       *tocount, *fromcount, nin = 0;
  MPI_Request    *req;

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
  PetscCall(MdbcPrepare(M, g, set));
  if (mirror && f->n > bd->vw_cap) {
    PetscCall(PetscFree(bd->vw));
    bd->vw_cap = f->n + f->n / 50 + 64;
    PetscCall(PetscMalloc1(3 * bd->vw_cap, &bd->vw));
  }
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
      if (bd->mirror[kind])
        for (int d = 0; d < 3; d++) bd->vw[3 * i + d] = f->v[3 * i + d]; /* ... and its own velocity */
      found = SphBoundarySurfacePoint(bd, bs, kind, f->body ? f->body[i] : -1, f->xb ? &f->xb[3 * i] : NULL, xi, p);
      for (int d = 0; d < 3; d++) xg[d] = 2 * p[d] - xi[d];
      if (!found || (cg = SphGridCellOf(g, xg)) < 0 || g->owner[cg] < 0) continue; /* no surface, or the node is outside the domain: dry */
      for (int d = 0; d < 3; d++) e[d] = xi[d] - xg[d];
      if (g->owner[cg] == g->rank) {
        PetscReal wet, vg[4] = {0, 0, 0, 0};
        f->rho[i] = GhostValue(M, fl, g, set, cg, xg, e, mirror, &wet, vg, &npairs);
        if (bd->wetting) bd->meff[i] = wet * f->m[i];
        if (mirror) Mirror(bd, f, i, e, vg);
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
    PetscCall(PetscMalloc2(6 * M->rcap, &M->rq, NANS * M->rcap, &M->rv));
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
    PetscReal       *a  = &M->rv[NANS * k];
    a[0]                = fl->rho0;
    a[1]                = 0;
    a[5]                = 0;
    if (cg >= 0 && g->owner[cg] == g->rank) a[0] = GhostValue(M, fl, g, set, cg, xg, e, mirror, &a[1], &a[2], &npairs);
  }
  {
    PetscInt o = 0, p = 0;
    for (PetscMPIInt k = 0; k < nto; k++, p += tocount[k - 1]) PetscCallMPI(MPI_Irecv(&M->v[NANS * p], (PetscMPIInt)(NANS * tocount[k]), MPIU_REAL, toranks[k], tag1, bd->comm, &req[k]));
    for (PetscMPIInt k = 0; k < nfrom; k++, o += fromcount[k - 1]) PetscCallMPI(MPI_Isend(&M->rv[NANS * o], (PetscMPIInt)(NANS * fromcount[k]), MPIU_REAL, fromranks[k], tag1, bd->comm, &req[nto + k]));
    PetscCallMPI(MPI_Waitall(nfrom + nto, req, MPI_STATUSES_IGNORE));
  }
  for (PetscInt k = 0; k < M->n; k++) {
    const PetscInt   i = M->idx[M->perm[k]];
    const PetscReal *a = &M->v[NANS * k];
    f->rho[i]          = a[0];
    if (bd->wetting) bd->meff[i] = a[1] * f->m[i];
    if (mirror) Mirror(bd, f, i, &M->q[6 * M->perm[k] + 3], &a[2]);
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
    .wall_repulsion     = 0.1, /* it takes the water's own pressure, about 0 in a thin jet: as extrapolated walls, nothing else stops a jet running at a wall */
    .wetting            = PETSC_TRUE,
    .per_step           = PETSC_TRUE,
    .mirrors_velocity   = PETSC_TRUE,
    .Compute            = MdbcCompute,
};
