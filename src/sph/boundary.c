#include <sphdem/boundary.h>
#include <sphdem/vec3.h>
#include <sphdem/options.h>
#include <sphdem/log.h>
#include <sphdem/registry.h>
#include <sphdem/bodydistance.h>

const char *const SphBoundaryVelocityTypes[] = {"own", "noslip", "freeslip", "SphBoundaryVelocity", "SPH_BOUNDARY_VELOCITY_", NULL};

/* The registered boundary rules (SphBoundaryRuleRegister). */
static SphRegistry Rules = {.what = "boundary rule", .size = sizeof(SphBoundaryRuleOps)};
static PetscBool   Registered;

/* The position of the rule named name in the registry. */
static PetscErrorCode RuleIndex(const char name[], PetscInt *k)
{
  PetscFunctionBeginUser;
  for (*k = 0; *k < Rules.n; (*k)++) {
    PetscBool same;
    PetscCall(PetscStrcmp(Rules.list[*k], name, &same));
    if (same) PetscFunctionReturn(0);
  }
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_PLIB, "The scheme's boundary rule %s is not registered", name);
}

PetscErrorCode SphBoundarySetFromOptions(SphBoundary *b, const SphScheme *sc, MPI_Comm comm)
{
  PetscInt walls, bodies;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(b, sizeof(*b)));
  b->comm = comm;
  PetscCall(SphBoundaryRuleRegisterAll());
  PetscCall(RuleIndex(sc->walls, &walls));
  PetscCall(RuleIndex(sc->bodies, &bodies));
  b->repulsion  = 0.1;
  b->body_accel = PETSC_FALSE; /* the lagged acceleration feeds back: unstable for light bodies (boundary.h) */
  PetscOptionsBegin(comm, NULL, "Boundary particle options", NULL);
  PetscCall(PetscOptionsEList("-sph_boundary_walls",
                              "Boundary rule of the fixed boundary particles (tank, obstacles): mdbc (from a ghost node in the water, English 2021), dynamic (continuity, the paper's) or extrapolated (from the water, Adami 2012)",
                              "SphBoundarySetFromOptions", Rules.list, Rules.n, Rules.list[walls], &walls, NULL));
  PetscCall(PetscOptionsEList("-sph_boundary_bodies", "Boundary rule of the bodies' boundary particles: mdbc, dynamic or extrapolated (as -sph_boundary_walls)", "SphBoundarySetFromOptions", Rules.list, Rules.n, Rules.list[bodies], &bodies, NULL));
  PetscCall(SphOptionsCheckBool(comm, "-sph_boundary_body_acceleration"));
  PetscCall(PetscOptionsBool("-sph_boundary_body_acceleration",
                             "Extrapolated body boundaries: include the linear and angular acceleration of the last evaluation in (g - a_b) (default: only the centripetal part; the lagged term destabilises light bodies)", "SphBoundarySetFromOptions",
                             b->body_accel, &b->body_accel, NULL));
  PetscCall(PetscOptionsEnum("-sph_boundary_velocity",
                             "Velocity boundary particles show the water's viscous terms: own (the wall's, a body's rigid motion), noslip (mirrored through it from the water's at the ghost node: the water's velocity is the wall's at its surface) or "
                             "freeslip (no shear along the surface); the mirrors need a rule with ghost nodes (mdbc)",
                             "SphBoundarySetFromOptions", SphBoundaryVelocityTypes, (PetscEnum)b->velocity, (PetscEnum *)&b->velocity, NULL));
  PetscCall(SphOptionsReal("-sph_body_repulsion",
                           "Strength beta of the short-range repulsion that keeps water out of bodies: beta c0^2/dp (1 - phi/r0)^2 per unit mass along the surface normal, phi the distance to the body surface, within r0 = dp/2 [-]; 0 turns it off",
                           "SphBoundarySetFromOptions", b->repulsion, &b->repulsion, NULL));
  PetscCall(SphOptionsReal("-sph_wall_repulsion", "Strength beta of the same repulsion from the solid boxes of the tank's walls and the obstacles [-]; 0 turns it off (default: the walls' rule's, 0.1 extrapolated, 0 dynamic)",
                           "SphBoundarySetFromOptions", b->wall_repulsion, &b->wall_repulsion, &b->wall_repulsion_set));
  PetscOptionsEnd();
  b->walls  = (const SphBoundaryRuleOps *)Rules.entry[walls];
  b->bodies = (const SphBoundaryRuleOps *)Rules.entry[bodies];
  PetscCheck(!b->wall_repulsion_set || (b->wall_repulsion >= 0 && b->wall_repulsion <= 10), comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_wall_repulsion must be in [0, 10], got %g", (double)b->wall_repulsion);
  PetscCheck(b->repulsion >= 0 && b->repulsion <= 10, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_body_repulsion must be in [0, 10], got %g", (double)b->repulsion);
  PetscFunctionReturn(0);
}

PetscErrorCode SphBoundarySetUp(SphBoundary *b, PetscBool has_fluid, PetscBool has_walls, PetscInt nb, const PetscReal g[3], const SphFluid *fl)
{
  PetscFunctionBeginUser;
  b->computed[SPH_KIND_FIXED]  = (PetscBool)(has_fluid && !b->walls->integrates_density);
  b->computed[SPH_KIND_MOVING] = (PetscBool)(has_fluid && nb > 0 && !b->bodies->integrates_density);
  b->active                    = (PetscBool)(b->computed[SPH_KIND_FIXED] || b->computed[SPH_KIND_MOVING]);
  b->wetting                   = (PetscBool)((b->computed[SPH_KIND_FIXED] && b->walls->wetting) || (b->computed[SPH_KIND_MOVING] && b->bodies->wetting));
  b->nb                        = nb;
  b->mirror[SPH_KIND_FIXED]    = (PetscBool)(b->velocity != SPH_BOUNDARY_VELOCITY_OWN && b->computed[SPH_KIND_FIXED] && b->walls->mirrors_velocity);
  b->mirror[SPH_KIND_MOVING]   = (PetscBool)(b->velocity != SPH_BOUNDARY_VELOCITY_OWN && b->computed[SPH_KIND_MOVING] && b->bodies->mirrors_velocity);
  /* a mirror asked where no rule of the scene's boundaries makes one would be ignored */
  PetscCheck(b->velocity == SPH_BOUNDARY_VELOCITY_OWN || !has_fluid || !(has_walls || nb) || ((b->mirror[SPH_KIND_FIXED] || !has_walls) && (b->mirror[SPH_KIND_MOVING] || !nb)), fl->comm, PETSC_ERR_ARG_INCOMP,
             "-sph_boundary_velocity %s needs ghost nodes, which the rule %s of the %s does not make: use -sph_boundary_%s mdbc", SphBoundaryVelocityTypes[b->velocity], (has_walls && !b->mirror[SPH_KIND_FIXED]) ? b->walls->name : b->bodies->name,
             (has_walls && !b->mirror[SPH_KIND_FIXED]) ? "walls" : "bodies", (has_walls && !b->mirror[SPH_KIND_FIXED]) ? "walls" : "bodies");
  b->repel = (PetscBool)(has_fluid && nb > 0 && b->repulsion > 0);
  if (!b->wall_repulsion_set) b->wall_repulsion = b->walls->wall_repulsion; /* the walls' rule's default */
  b->wall_repel = (PetscBool)(has_fluid && has_walls && b->wall_repulsion > 0);
  b->wall_K     = b->wall_repulsion * fl->c0 * fl->c0 / fl->dp;
  b->rep_r0     = 0.5 * fl->dp;
  b->rep_K      = b->repulsion * fl->c0 * fl->c0 / fl->dp;
  for (int d = 0; d < 3; d++) b->g[d] = g[d];
  PetscCall(PetscFree(b->acc));
  PetscCall(PetscFree(b->rep_ft));
  if (nb) PetscCall(PetscCalloc1(12 * nb, &b->acc));
  if (b->repel) PetscCall(PetscCalloc1(6 * nb, &b->rep_ft));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBoundarySetWalls(SphBoundary *b, PetscInt ntank, PetscInt n, const PetscReal box[])
{
  PetscFunctionBeginUser;
  PetscCheck(n >= 0 && n <= SPH_BOUNDARY_MAX_WALLS, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "at most %d wall boxes, got %" PetscInt_FMT, SPH_BOUNDARY_MAX_WALLS, n);
  PetscCheck(ntank == 0 || (ntank == 5 && n >= 5), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "a tank has 5 wall boxes (floor, sides x lo, x hi, y lo, y hi), got %" PetscInt_FMT " of %" PetscInt_FMT, ntank, n);
  b->nwall = n;
  b->ntank = ntank;
  for (PetscInt k = 0; k < 6 * n; k++) b->wall[k] = box[k];
  if (ntank) { /* the water's box: bounded by the sides' inner faces, the floor's top and the sides' tops */
    b->wet[0] = box[6 * 1 + 3];
    b->wet[3] = box[6 * 2 + 0];
    b->wet[1] = box[6 * 3 + 4];
    b->wet[4] = box[6 * 4 + 1];
    b->wet[2] = box[6 * 0 + 5];
    b->wet[5] = box[6 * 1 + 5];
  }
  /* an obstacle's face is wet unless it stands on the floor or against a wall (or beyond them) */
  for (PetscInt k = 0; k < n; k++)
    for (int f = 0; f < 6; f++) {
      const int       d     = f % 3;
      const PetscReal tol   = 1e-9 * (1 + PetscAbsReal(box[6 * k + f]));
      b->wetface[6 * k + f] = (PetscBool)(k >= ntank && (!ntank || (f < 3 ? box[6 * k + d] > b->wet[d] + tol : box[6 * k + 3 + d] < b->wet[3 + d] - tol)));
    }
  PetscFunctionReturn(0);
}

PetscBool SphBoundarySurfacePoint(const SphBoundary *bd, const SphBodies *bs, PetscInt kind, PetscInt k, const PetscReal xb[3], const PetscReal x[3], PetscReal p[3])
{
  PetscReal best  = PETSC_MAX_REAL;
  PetscBool found = PETSC_FALSE;

  if (kind == SPH_KIND_MOVING) { /* a body's layer: along the outward normal of its true surface */
    const SphBody  *b = &bs->b[k];
    PetscReal       nb[3];
    const PetscReal phi = SphBodyDistanceNormal(b, &bs->dist[k], xb, nb);
    if (!(phi < 0) || phi == PETSC_MAX_REAL) return PETSC_FALSE;
    for (int d = 0; d < 3; d++) p[d] = x[d] - phi * (b->R[3 * d] * nb[0] + b->R[3 * d + 1] * nb[1] + b->R[3 * d + 2] * nb[2]);
    return PETSC_TRUE;
  }
  if (kind != SPH_KIND_FIXED) return PETSC_FALSE;
  if (bd->ntank) { /* outside the water's box: its nearest point, on a face, an edge or a corner */
    const PetscReal *W = bd->wet;
    PetscReal        q[3], d2 = 0;
    for (int d = 0; d < 3; d++) {
      q[d] = PetscMin(PetscMax(x[d], W[d]), W[3 + d]);
      d2 += (q[d] - x[d]) * (q[d] - x[d]);
    }
    if (d2 > 0) {
      best = d2;
      for (int d = 0; d < 3; d++) p[d] = q[d];
      found = PETSC_TRUE;
    }
  }
  for (PetscInt w = bd->ntank; w < bd->nwall; w++) { /* inside an obstacle: its nearest wet face */
    const PetscReal *B  = &bd->wall[6 * w];
    PetscBool        in = PETSC_TRUE;
    for (int d = 0; d < 3; d++) in = (PetscBool)(in && x[d] > B[d] && x[d] < B[3 + d]);
    if (!in) continue;
    PetscReal depth[6], smin = PETSC_MAX_REAL;
    for (int f = 0; f < 6; f++) {
      const int d = f % 3;
      depth[f]    = f < 3 ? x[d] - B[d] : B[3 + d] - x[d]; /* under face f */
      if (bd->wetface[6 * w + f]) smin = PetscMin(smin, depth[f]);
    }
    if (smin == PETSC_MAX_REAL || smin * smin >= best) continue;
    /* the nearest point: across the nearest face, or on the edge or corner of faces as near (a
       particle on a convex edge's or corner's diagonal mirrors through it) */
    best = smin * smin;
    for (int e = 0; e < 3; e++) p[e] = x[e];
    for (int f = 0; f < 6; f++)
      if (bd->wetface[6 * w + f] && depth[f] <= smin * (1 + 1e-9)) p[f % 3] += f < 3 ? -depth[f] : depth[f];
    found = PETSC_TRUE;
  }
  return found;
}

PetscErrorCode SphBoundaryView(const SphBoundary *b, PetscViewer v)
{
  PetscBool extrap_bodies;

  PetscFunctionBeginUser;
  PetscCall(PetscStrcmp(b->bodies->name, "extrapolated", &extrap_bodies)); /* -sph_boundary_body_acceleration is that rule's */
  PetscCall(PetscViewerASCIIPrintf(v, "Boundary particle pressure: walls %s, bodies %s%s\n", b->walls->name, b->bodies->name, extrap_bodies ? (b->body_accel ? " (with the body's acceleration)" : " (without the body's lagged acceleration)") : ""));
  PetscCall(PetscViewerASCIIPrintf(v, "  walls: %s\n", b->walls->summary));
  if (b->bodies != b->walls) PetscCall(PetscViewerASCIIPrintf(v, "  bodies: %s\n", b->bodies->summary));
  if (b->wall_repel) PetscCall(PetscViewerASCIIPrintf(v, "Water-wall repulsion: beta %g, within r0 = %g m of a wall's face, %g m/s^2 at r0/2\n", (double)b->wall_repulsion, (double)b->rep_r0, (double)(0.25 * b->wall_K)));
  if (b->repel) PetscCall(PetscViewerASCIIPrintf(v, "Water-body repulsion: beta %g, within r0 = %g m of a body's surface, %g m/s^2 at r0/2\n", (double)b->repulsion, (double)b->rep_r0, (double)(0.25 * b->rep_K)));
  if (b->mirror[SPH_KIND_FIXED] || b->mirror[SPH_KIND_MOVING])
    PetscCall(PetscViewerASCIIPrintf(v, "Boundary velocity in the viscous terms: %s, mirrored from the water at the ghost nodes (%s%s%s)\n", SphBoundaryVelocityTypes[b->velocity], b->mirror[SPH_KIND_FIXED] ? "walls" : "",
                                     b->mirror[SPH_KIND_FIXED] && b->mirror[SPH_KIND_MOVING] ? " and " : "", b->mirror[SPH_KIND_MOVING] ? "bodies" : ""));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBoundaryDestroy(SphBoundary *b)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(b->acc));
  PetscCall(PetscFree(b->rep_ft));
  PetscCall(PetscFree(b->meff));
  PetscCall(PetscFree(b->gmeff));
  b->meff_cap = b->gmeff_cap = 0;
  PetscCall(PetscFree(b->vw));
  PetscCall(PetscFree(b->gvw));
  b->vw_cap = b->gvw_cap = 0;
  if (b->ctx_destroy) PetscCall(b->ctx_destroy(&b->ctx));
  b->ctx_destroy = NULL;
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------------
   The rules' registry and the density pass. */

PetscErrorCode SphBoundaryRuleRegisterAll(void)
{
  PetscFunctionBeginUser;
  if (Registered) PetscFunctionReturn(0);
  Registered = PETSC_TRUE; /* first, since SphBoundaryRuleRegister calls back here */
  SPH_REGISTER_BUILTIN(SphBoundaryRuleOps, SphBoundaryRuleRegister, dynamic);
  SPH_REGISTER_BUILTIN(SphBoundaryRuleOps, SphBoundaryRuleRegister, extrapolated);
  SPH_REGISTER_BUILTIN(SphBoundaryRuleOps, SphBoundaryRuleRegister, mdbc);
  PetscFunctionReturn(0);
}

PetscErrorCode SphBoundaryRuleRegister(const char name[], const SphBoundaryRuleOps *ops)
{
  PetscFunctionBeginUser;
  PetscCall(SphBoundaryRuleRegisterAll());
  PetscCheck(ops && (ops->integrates_density || ops->Compute), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Boundary rule \"%s\": a rule either integrates density or computes it (Compute)", name ? name : "(null)");
  PetscCall(SphRegistryAdd(&Rules, name, ops, NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBoundaryComputeDensity(SphBoundary *bd, const SphFluid *fl, const SphGrid *g, const SphPairSet set[2], const SphFields *f, const SphBodies *bs, PetscBool first)
{
  PetscBool kinds[4] = {PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE};

  PetscFunctionBeginUser;
  if (!bd->active) PetscFunctionReturn(0);
  if (bd->wetting && first) {
    /* every particle acts with its own mass until its rule says how wet it is */
    if (f->n > bd->meff_cap) {
      PetscCall(PetscFree(bd->meff));
      bd->meff_cap = f->n + f->n / 50 + 64;
      PetscCall(PetscMalloc1(bd->meff_cap, &bd->meff));
    }
    PetscCall(PetscArraycpy(bd->meff, f->m, f->n));
  }
  /* one pass for both kinds where walls and bodies share the rule */
  kinds[SPH_KIND_FIXED]  = bd->computed[SPH_KIND_FIXED];
  kinds[SPH_KIND_MOVING] = (PetscBool)(bd->computed[SPH_KIND_MOVING] && bd->bodies == bd->walls);
  if ((kinds[SPH_KIND_FIXED] || kinds[SPH_KIND_MOVING]) && (first || !bd->walls->per_step)) PetscCall(bd->walls->Compute(bd, fl, g, set, f, bs, kinds));
  if (bd->computed[SPH_KIND_MOVING] && bd->bodies != bd->walls && (first || !bd->bodies->per_step)) {
    kinds[SPH_KIND_FIXED]  = PETSC_FALSE;
    kinds[SPH_KIND_MOVING] = PETSC_TRUE;
    PetscCall(bd->bodies->Compute(bd, fl, g, set, f, bs, kinds));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphBoundaryViscousVelocity(SphBoundary *bd, const SphFields *f, SphHalo *h, const PetscReal **vw, const PetscReal **gvw)
{
  PetscFunctionBeginUser;
  *vw = *gvw = NULL;
  if (!bd->mirror[SPH_KIND_FIXED] && !bd->mirror[SPH_KIND_MOVING]) PetscFunctionReturn(0);
  PetscCheck(bd->vw && bd->vw_cap >= f->n, PETSC_COMM_SELF, PETSC_ERR_ORDER, "The mirrored velocities were not computed for this step's particles");
  /* the water's (and any unmirrored particle's) own velocity, now; the mirrors are the rule's */
  for (PetscInt i = 0; i < f->n; i++)
    if (!bd->mirror[f->kind[i]])
      for (int d = 0; d < 3; d++) bd->vw[3 * i + d] = f->v[3 * i + d];
  if (h->ng > bd->gvw_cap) {
    PetscCall(PetscFree(bd->gvw));
    bd->gvw_cap = h->ng + h->ng / 50 + 64;
    PetscCall(PetscMalloc1(3 * bd->gvw_cap, &bd->gvw));
  }
  PetscCall(SphHaloBcastReal3(h, bd->vw, bd->gvw));
  *vw  = bd->vw;
  *gvw = bd->gvw;
  PetscFunctionReturn(0);
}

/* Squared distance from point c to the box [lo, lo + w] (0 inside). */
static inline PetscReal BoxDistance2(const PetscReal lo[3], const PetscReal w[3], const PetscReal c[3])
{
  PetscReal d2 = 0;
  for (int d = 0; d < 3; d++) {
    const PetscReal e = c[d] < lo[d] ? lo[d] - c[d] : c[d] > lo[d] + w[d] ? c[d] - lo[d] - w[d] : 0;
    d2 += e * e;
  }
  return d2;
}

/* The lower corner lo of owned cell c and the end of its water in own (a cell holds its water
   first, domain.c): its water is [start[c], the returned index). */
static inline PetscInt CellWater(const SphGrid *g, const SphPairSet *own, PetscInt c, PetscReal lo[3])
{
  const PetscInt ci[3] = {c % g->N[0], (c / g->N[0]) % g->N[1], c / (g->N[0] * g->N[1])};
  const PetscInt c1    = g->start[c] + g->count[c];
  PetscInt       cf    = g->start[c];
  for (int d = 0; d < 3; d++) lo[d] = g->lo[d] + (ci[d] - 1) * g->cs[d];
  while (cf < c1 && own->kind[cf] == SPH_KIND_FLUID) cf++;
  return cf;
}

/* The repulsion's push per unit mass at distance phi from a surface (negative: beyond it): zero
   with zero slope at r0; deeper than r0 inside it stops growing (4 K), within the time-step bound. */
static inline PetscReal FacePush(PetscReal phi, PetscReal r0, PetscReal ir0, PetscReal K)
{
  const PetscReal e = 1.0 - PetscMax(phi, -r0) * ir0;
  return K * e * e;
}

PetscErrorCode SphBoundaryRepel(SphBoundary *bd, const SphGrid *g, const SphPairSet *own, const SphBodies *bs, PetscReal *acc)
{
  const PetscReal r0 = bd->rep_r0, ir0 = 1.0 / r0, K = bd->rep_K;
  PetscLogDouble  n = 0;

  PetscFunctionBeginUser;
  if (!bd->repel) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_BodyRepulsion, 0, 0, 0, 0));
  PetscCall(PetscArrayzero(bd->rep_ft, 6 * bd->nb));
  /* The body state is on every rank, so each rank pushes its own water and no ghost is needed;
     a cell is looked at for a body only if it comes within r0 of the body's bounding sphere. */
  for (PetscInt a = 0; a < g->nactive_owned; a++) {
    PetscReal      lo[3];
    const PetscInt c0 = g->start[g->active[a]], cf = CellWater(g, own, g->active[a], lo);
    if (cf == c0) continue;
    for (PetscInt k = 0; k < bs->n; k++) {
      const SphBody  *b  = &bs->b[k];
      const PetscReal Rk = bs->rbound[k] + r0, *R = b->R, *X = b->x;
      if (BoxDistance2(lo, g->cs, X) >= Rk * Rk) continue;
      PetscReal *ft = &bd->rep_ft[6 * k];
      for (PetscInt i = c0; i < cf; i++) {
        const PetscReal *x = &own->x[3 * i], r[3] = {x[0] - X[0], x[1] - X[1], x[2] - X[2]};
        if (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] >= Rk * Rk) continue;
        const PetscReal pb[3] = {R[0] * r[0] + R[3] * r[1] + R[6] * r[2], R[1] * r[0] + R[4] * r[1] + R[7] * r[2], R[2] * r[0] + R[5] * r[1] + R[8] * r[2]};
        PetscReal       nb[3];
        const PetscReal phi = SphBodyDistanceNormal(b, &bs->dist[k], pb, nb);
        if (phi >= r0) continue;
        const PetscReal s     = FacePush(phi, r0, ir0, K);
        const PetscReal nw[3] = {R[0] * nb[0] + R[1] * nb[1] + R[2] * nb[2], R[3] * nb[0] + R[4] * nb[1] + R[5] * nb[2], R[6] * nb[0] + R[7] * nb[1] + R[8] * nb[2]};
        const PetscReal sm = -s * own->m[i], F[3] = {sm * nw[0], sm * nw[1], sm * nw[2]};
        for (int d = 0; d < 3; d++) {
          acc[3 * i + d] += s * nw[d];
          ft[d] += F[d];
        }
        /* the torque about the centre: the lever r differs from the surface point's by a multiple of n */
        ft[3] += r[1] * F[2] - r[2] * F[1];
        ft[4] += r[2] * F[0] - r[0] * F[2];
        ft[5] += r[0] * F[1] - r[1] * F[0];
        n++;
      }
    }
  }
  PetscCall(PetscLogFlops(60.0 * n));
  PetscCall(PetscLogEventEnd(SPH_BodyRepulsion, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* Squared gap between the boxes [alo, alo + aw] and [blo, bhi] (0 where they overlap). */
static inline PetscReal BoxBoxGap2(const PetscReal alo[3], const PetscReal aw[3], const PetscReal blo[3], const PetscReal bhi[3])
{
  PetscReal d2 = 0;
  for (int d = 0; d < 3; d++) {
    const PetscReal e = alo[d] > bhi[d] ? alo[d] - bhi[d] : blo[d] > alo[d] + aw[d] ? blo[d] - alo[d] - aw[d] : 0;
    d2 += e * e;
  }
  return d2;
}

PetscErrorCode SphBoundaryRepelWalls(SphBoundary *bd, const SphGrid *g, const SphPairSet *own, PetscReal *acc)
{
  const PetscReal r0 = bd->rep_r0, ir0 = 1.0 / r0, K = bd->wall_K;
  PetscInt        near[SPH_BOUNDARY_MAX_WALLS], nnear;
  PetscLogDouble  n = 0;

  PetscFunctionBeginUser;
  if (!bd->wall_repel) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_WallRepulsion, 0, 0, 0, 0));
  for (PetscInt a = 0; a < g->nactive_owned; a++) {
    PetscReal      lo[3];
    const PetscInt c0 = g->start[g->active[a]], cf = CellWater(g, own, g->active[a], lo);
    if (cf == c0) continue;
    /* the boxes that come within r0 of the cell */
    nnear = 0;
    for (PetscInt k = 0; k < bd->nwall; k++)
      if (BoxBoxGap2(lo, g->cs, &bd->wall[6 * k], &bd->wall[6 * k + 3]) < r0 * r0) near[nnear++] = k;
    if (!nnear) continue;
    for (PetscInt i = c0; i < cf; i++) {
      const PetscReal *x = &own->x[3 * i];
      for (PetscInt kk = 0; kk < nnear; kk++) {
        const PetscReal *ol = &bd->wall[6 * near[kk]], *oh = ol + 3;
        PetscReal        q[3], e2 = 0, qmax = -PETSC_MAX_REAL, nv[3] = {0, 0, 0}, phi;
        int              dmax = 0;
        for (int d = 0; d < 3; d++) {
          q[d] = PetscMax(ol[d] - x[d], x[d] - oh[d]); /* > 0: outside the box in d, by q */
          if (q[d] > 0) e2 += q[d] * q[d];
          if (q[d] > qmax) {
            qmax = q[d];
            dmax = d;
          }
        }
        if (e2 >= r0 * r0) continue;
        if (qmax > 0) { /* outside: from the nearest point of the box */
          phi = PetscSqrtReal(e2);
          for (int d = 0; d < 3; d++)
            if (q[d] > 0) nv[d] = (x[d] > oh[d] ? q[d] : -q[d]) / phi;
        } else { /* inside: out through the nearest face */
          phi      = qmax;
          nv[dmax] = x[dmax] - ol[dmax] > oh[dmax] - x[dmax] ? 1 : -1;
        }
        const PetscReal s = FacePush(phi, r0, ir0, K);
        for (int d = 0; d < 3; d++) acc[3 * i + d] += s * nv[d];
        n++;
      }
    }
  }
  PetscCall(PetscLogFlops(20.0 * n));
  PetscCall(PetscLogEventEnd(SPH_WallRepulsion, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
