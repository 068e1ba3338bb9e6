#include <sphdem/scene.h>
#include <sphdem/domain.h>
#include <sphdem/options.h>

static PetscErrorCode ReadBoxes(PetscOptionItems *PetscOptionsObject, MPI_Comm comm, const char *name, const char *help, PetscReal *boxes, PetscInt *nbox)
{
  PetscInt  n = 6 * SPH_MAX_BOXES;
  PetscBool set;

  PetscFunctionBeginUser;
  *nbox = 0;
  PetscCall(SphOptionsRealArray(name, help, "SphSceneSetFromOptions", boxes, &n, &set));
  if (!set) PetscFunctionReturn(0);
  PetscCheck(n > 0 && n % 6 == 0, comm, PETSC_ERR_ARG_SIZ, "%s expects 6 numbers per box (x0,y0,z0,x1,y1,z1 in m), got %" PetscInt_FMT " numbers (at most %d boxes)", name, n, SPH_MAX_BOXES);
  *nbox = n / 6;
  for (PetscInt b = 0; b < *nbox; b++)
    for (int d = 0; d < 3; d++)
      PetscCheck(boxes[6 * b + d] < boxes[6 * b + 3 + d], comm, PETSC_ERR_ARG_OUTOFRANGE, "%s: box %" PetscInt_FMT " has lower corner %g >= upper corner %g in direction %c", name, b, (double)boxes[6 * b + d], (double)boxes[6 * b + 3 + d], "xyz"[d]);
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadVec3(PetscOptionItems *PetscOptionsObject, MPI_Comm comm, const char *name, const char *help, PetscReal v[3], PetscBool *set)
{
  PetscInt n = 3;

  PetscFunctionBeginUser;
  PetscCall(SphOptionsRealArray(name, help, "SphSceneSetFromOptions", v, &n, set));
  PetscCheck(!*set || n == 3, comm, PETSC_ERR_ARG_SIZ, "%s expects 3 numbers (x,y,z), got %" PetscInt_FMT, name, n);
  PetscFunctionReturn(0);
}

/* A box's lattice must be indexable: its corners within 2^30 dp of the anchor (so that i and i + 1
   fit a PetscInt) and fewer points in all than particles can be counted; an unchecked box of 1e12 m
   overflowed the lattice range and its loops never ended. b < 0: the tank. */
static PetscErrorCode CheckLattice(const SphScene *sc, MPI_Comm comm, const char *name, PetscInt b, const PetscReal *B)
{
  const PetscReal lim       = 1073741824.0;
  PetscReal       total     = 1;
  char            which[32] = "";

  PetscFunctionBeginUser;
  if (b >= 0) PetscCall(PetscSNPrintf(which, sizeof(which), ": box %" PetscInt_FMT, b));
  for (int d = 0; d < 3; d++) {
    const PetscReal r0 = (B[d] - sc->anchor[d]) / sc->dp, r1 = (B[3 + d] - sc->anchor[d]) / sc->dp;
    PetscCheck(PetscAbsReal(r0) < lim && PetscAbsReal(r1) < lim, comm, PETSC_ERR_ARG_OUTOFRANGE, "%s%s reaches %.4g dp from the lattice's origin in %c, more than the %.4g a lattice index can count: use a larger -dp or smaller boxes", name, which,
               (double)PetscMax(PetscAbsReal(r0), PetscAbsReal(r1)), "xyz"[d], (double)lim);
    total *= PetscMax(1.0, r1 - r0);
  }
  PetscCheck(total < PETSC_MAX_INT, comm, PETSC_ERR_ARG_OUTOFRANGE, "%s%s holds %.4g lattice points at dp = %g m, more than the %d particles this build can index: use a larger -dp or smaller boxes", name, which, (double)total, (double)sc->dp,
             PETSC_MAX_INT);
  PetscFunctionReturn(0);
}

PetscErrorCode SphSceneSetFromOptions(SphScene *sc, MPI_Comm comm)
{
  PetscBool set, lo_set, hi_set;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(sc, sizeof(*sc)));
  sc->dp     = 0.01;
  sc->layers = 0;
  sc->g[2]   = -9.81;
  PetscOptionsBegin(comm, NULL, "Scene options", NULL);
  PetscCall(SphOptionsReal("-dp", "Particle spacing [m]", "SphSceneSetFromOptions", sc->dp, &sc->dp, NULL));
  PetscCall(ReadVec3(PetscOptionsObject, comm, "-tank_size", "Open-top box tank, inner size Lx,Ly,Lz [m] (no tank if not given)", sc->tank_size, &sc->has_tank));
  PetscCall(ReadVec3(PetscOptionsObject, comm, "-tank_origin", "Inner lower corner of the tank [m] (default 0,0,0)", sc->tank_origin, &set));
  PetscCheck(!set || sc->has_tank, comm, PETSC_ERR_ARG_WRONG, "-tank_origin given without -tank_size");
  PetscCall(SphOptionsInt("-boundary_layers", "Layers of dynamic boundary particles in walls and obstacles [-] (default 0: enough to fill the kernel support of the fluid next to a wall)", "SphSceneSetFromOptions", sc->layers, &sc->layers, NULL));
  PetscCall(ReadBoxes(PetscOptionsObject, comm, "-fluid_boxes", "Water blocks at rest: x0,y0,z0,x1,y1,z1 per block [m]", sc->fluid, &sc->nfluid));
  PetscCall(ReadBoxes(PetscOptionsObject, comm, "-obstacle_boxes", "Fixed solid boxes made of boundary particles: x0,y0,z0,x1,y1,z1 per box [m]", sc->obstacle, &sc->nobstacle));
  PetscCall(ReadVec3(PetscOptionsObject, comm, "-gravity", "Gravity gx,gy,gz [m/s^2] (default 0,0,-9.81)", sc->g, &set));
  PetscCall(ReadVec3(PetscOptionsObject, comm, "-domain_lo", "Lower corner of the domain box [m]; particles leaving it are removed (default: everything plus a margin of 2h)", sc->domain_lo, &lo_set));
  PetscCall(ReadVec3(PetscOptionsObject, comm, "-domain_hi", "Upper corner of the domain box [m] (default: everything plus 2h, and half the height above for splashes)", sc->domain_hi, &hi_set));
  PetscOptionsEnd();
  PetscCheck(sc->dp > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-dp must be positive [m], got %g", (double)sc->dp);
  PetscCheck(sc->layers >= 0 && sc->layers <= 8, comm, PETSC_ERR_ARG_OUTOFRANGE, "-boundary_layers must be in [0, 8] (0: automatic), got %" PetscInt_FMT, sc->layers);
  PetscCheck(sc->g[2] <= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-gravity: z is up, so gz must be <= 0 (got %g)", (double)sc->g[2]);
  PetscCheck(lo_set == hi_set, comm, PETSC_ERR_ARG_WRONG, "Give both -domain_lo and -domain_hi, or neither");
  if (sc->has_tank)
    for (int d = 0; d < 3; d++) PetscCheck(sc->tank_size[d] >= 2 * sc->dp, comm, PETSC_ERR_ARG_OUTOFRANGE, "-tank_size must be at least 2 dp in every direction, got %g in %c", (double)sc->tank_size[d], "xyz"[d]);
  for (PetscInt b = 0; b < sc->nfluid; b++) {
    const PetscReal *B = &sc->fluid[6 * b];
    sc->depth          = PetscMax(sc->depth, B[5] - B[2]);
    if (sc->has_tank)
      for (int d = 0; d < 3; d++)
        PetscCheck(B[d] >= sc->tank_origin[d] - 1e-12 && B[3 + d] <= sc->tank_origin[d] + sc->tank_size[d] + 1e-12, comm, PETSC_ERR_ARG_OUTOFRANGE, "-fluid_boxes: box %" PetscInt_FMT " reaches outside the tank's inner box in %c", b, "xyz"[d]);
  }
  if (lo_set) {
    for (int d = 0; d < 3; d++) PetscCheck(sc->domain_lo[d] < sc->domain_hi[d], comm, PETSC_ERR_ARG_OUTOFRANGE, "-domain_lo must be below -domain_hi in %c", "xyz"[d]);
  } else {
    for (int d = 0; d < 3; d++) {
      sc->domain_lo[d] = PETSC_MAX_REAL;
      sc->domain_hi[d] = -PETSC_MAX_REAL;
    }
  }
  for (int d = 0; d < 3; d++) sc->anchor[d] = sc->has_tank ? sc->tank_origin[d] : (sc->nfluid ? sc->fluid[d] : sc->obstacle[d]);
  /* lattice indices are PetscInt, counted from the anchor: every box must fit before the loops run */
  if (sc->has_tank) {
    PetscReal B[6];
    for (int d = 0; d < 3; d++) {
      B[d]     = sc->tank_origin[d] - 8 * sc->dp; /* its walls: at most 8 layers */
      B[3 + d] = sc->tank_origin[d] + sc->tank_size[d] + 8 * sc->dp;
    }
    PetscCall(CheckLattice(sc, comm, "-tank_size", -1, B));
  }
  for (PetscInt b = 0; b < sc->nfluid; b++) PetscCall(CheckLattice(sc, comm, "-fluid_boxes", b, &sc->fluid[6 * b]));
  for (PetscInt b = 0; b < sc->nobstacle; b++) PetscCall(CheckLattice(sc, comm, "-obstacle_boxes", b, &sc->obstacle[6 * b]));
  /* With a tank, its walls stand on the faces the options give, whatever dp, and the water fills the
     whole columns of dp that fit inside: n = floor(L / dp) across x and y, centred, so the water and
     walls are as symmetric as the tank (laid from one corner, the water of a 150 mm tank at dp = 4 mm
     ended 2 mm from one wall and 4 mm from the other, and a block centred in the tank drifted), and
     whole layers up from the floor; the side walls rise in whole layers to within dp/2 of the top. */
  if (sc->has_tank)
    for (int d = 0; d < 3; d++) {
      sc->ncol[d] = (PetscInt)PetscFloorReal(sc->tank_size[d] / sc->dp + (d < 2 ? 1e-6 : 0.5)); /* the walls' top: the nearest whole layer */
      if (d < 2) sc->anchor[d] += 0.5 * (sc->tank_size[d] - sc->dp * sc->ncol[d]);
    }
  PetscFunctionReturn(0);
}

/* Lattice index range [*i0, *i1] of the points anchor + (i + 1/2) dp in [x0, x1). */
static void LatticeRange(PetscReal a, PetscReal dp, PetscReal x0, PetscReal x1, PetscInt *i0, PetscInt *i1)
{
  *i0 = (PetscInt)PetscCeilReal((x0 - a) / dp - 0.5 - 1e-9);
  *i1 = (PetscInt)PetscCeilReal((x1 - a) / dp - 0.5 - 1e-9) - 1;
}

typedef struct {
  PetscInt lo[3], hi[3];
} IBox;

static IBox BoxLattice(const SphScene *sc, const PetscReal *B)
{
  IBox b;
  for (int d = 0; d < 3; d++) LatticeRange(sc->anchor[d], sc->dp, B[d], B[3 + d], &b.lo[d], &b.hi[d]);
  return b;
}

static PetscBool InIBox(const IBox *b, const PetscInt i[3])
{
  for (int d = 0; d < 3; d++)
    if (i[d] < b->lo[d] || i[d] > b->hi[d]) return PETSC_FALSE;
  return PETSC_TRUE;
}

/* The tank's lattice: index boxes of its walls' outer extent and of the water inside. The inner
   columns are the water's lattice (anchor + (i + 1/2) dp); the walls' layers, at negative indices
   and beyond the last column, are laid from the tank's faces (TankCoord). */
static void TankLattice(const SphScene *sc, IBox *outer, IBox *inner)
{
  for (int d = 0; d < 3; d++) {
    inner->lo[d] = 0;
    inner->hi[d] = sc->ncol[d] - 1;
    outer->lo[d] = -sc->layers;
    outer->hi[d] = sc->ncol[d] - 1 + (d < 2 ? sc->layers : 0);
  }
}

/* Coordinate of tank lattice index j in direction d: the water's columns inside, the walls' layers
   dp/2, 3dp/2, ... behind the faces outside. */
static PetscReal TankCoord(const SphScene *sc, int d, PetscInt j)
{
  if (j < 0) return sc->tank_origin[d] + (j + 0.5) * sc->dp;
  if (j >= sc->ncol[d]) return sc->tank_origin[d] + sc->tank_size[d] + (j - sc->ncol[d] + 0.5) * sc->dp;
  return sc->anchor[d] + (j + 0.5) * sc->dp;
}

/* An obstacle's boundary lattice in direction d: m columns of spacing s across its width, the first
   and last s/2 inside its faces, so that it stands where the options put it; s = w / round(w / dp),
   dp itself where the width w is a whole number of dp. */
static void ObstacleColumns(const SphScene *sc, const PetscReal *B, int d, PetscInt *m, PetscReal *s)
{
  const PetscReal w = B[3 + d] - B[d];
  *m                = PetscMax(1, (PetscInt)PetscFloorReal(w / sc->dp + 0.5));
  *s                = w / *m;
}

static PetscBool InBox(const PetscReal *B, const PetscReal x[3], PetscReal widen)
{
  for (int d = 0; d < 3; d++)
    if (x[d] < B[d] - widen || x[d] > B[3 + d] + widen) return PETSC_FALSE;
  return PETSC_TRUE;
}

/* A point of an obstacle that the tank's walls or floor hold already. */
static PetscBool InTankWalls(const SphScene *sc, const PetscReal x[3])
{
  if (!sc->has_tank) return PETSC_FALSE;
  for (int d = 0; d < 3; d++)
    if (x[d] < sc->tank_origin[d] || (d < 2 && x[d] > sc->tank_origin[d] + sc->tank_size[d])) return PETSC_TRUE;
  return PETSC_FALSE;
}

PetscErrorCode SphSceneWallBoxes(const SphScene *sc, PetscInt *n, PetscReal box[])
{
  PetscFunctionBeginUser;
  *n = 0;
  if (sc->has_tank) {
    PetscReal       Bo[6], Bi[6]; /* outer and inner (water) box */
    const PetscReal t = sc->layers * sc->dp;
    for (int d = 0; d < 3; d++) {
      Bi[d]     = sc->tank_origin[d];
      Bi[3 + d] = sc->tank_origin[d] + (d < 2 ? sc->tank_size[d] : sc->ncol[2] * sc->dp);
      Bo[d]     = Bi[d] - t;
      Bo[3 + d] = Bi[3 + d] + (d < 2 ? t : 0);
    }
    /* the floor under the whole tank, then the sides x lo, x hi, y lo, y hi from it to the top */
    for (int k = 0; k < 5; k++) {
      PetscReal *B = &box[6 * k];
      for (int d = 0; d < 6; d++) B[d] = Bo[d];
      B[5] = Bi[5];
      if (k == 0) B[5] = Bi[2];
      else {
        const int d = (k - 1) / 2;
        if ((k - 1) % 2 == 0) B[3 + d] = Bi[d];
        else B[d] = Bi[3 + d];
      }
    }
    *n = 5;
  }
  for (PetscInt b = 0; b < sc->nobstacle; b++, (*n)++)
    for (int d = 0; d < 6; d++) box[6 * *n + d] = sc->obstacle[6 * b + d];
  PetscFunctionReturn(0);
}

static PetscBool IsTankWall(const SphScene *sc, const IBox *outer, const IBox *inner, const PetscInt i[3])
{
  if (!sc->has_tank) return PETSC_FALSE;
  return (PetscBool)(InIBox(outer, i) && !InIBox(inner, i) && i[2] <= inner->hi[2]);
}

PetscErrorCode SphSceneSetDomain(SphScene *sc, PetscReal support, MPI_Comm comm)
{
  PetscReal lo[3], hi[3];

  PetscFunctionBeginUser;
  /* A fluid particle dp/2 from a wall sees 2h - dp/2 into it: that many layers make its kernel whole,
     without which the wall pulls the water next to it into a circulation. */
  if (!sc->layers) sc->layers = PetscMax(1, (PetscInt)PetscCeilReal(support / sc->dp - 0.5 - 1e-9));
  /* Narrower than h, the water between two walls (the bodies' walls are planes, any width holds them) is thinner than one smoothing length: no particle
     in it has a kernel that is mostly water. */
  if (sc->has_tank && sc->nfluid)
    for (int d = 0; d < 3; d++)
      PetscCheck(sc->tank_size[d] >= 0.5 * support, comm, PETSC_ERR_ARG_OUTOFRANGE, "-tank_size %g m in %c is narrower than the smoothing length h = %g m (half the kernel support 2h = %g m): use a wider tank, a smaller -dp or a smaller -sph_hfac",
                 (double)sc->tank_size[d], "xyz"[d], (double)(0.5 * support), (double)support);
  if (sc->domain_lo[0] < sc->domain_hi[0]) PetscFunctionReturn(0); /* given by the user */
  for (int d = 0; d < 3; d++) {
    lo[d] = PETSC_MAX_REAL;
    hi[d] = -PETSC_MAX_REAL;
  }
  if (sc->has_tank)
    for (int d = 0; d < 3; d++) {
      lo[d] = PetscMin(lo[d], sc->tank_origin[d] - sc->layers * sc->dp);
      hi[d] = PetscMax(hi[d], sc->tank_origin[d] + sc->tank_size[d] + (d < 2 ? sc->layers * sc->dp : 0));
    }
  for (PetscInt b = 0; b < sc->nfluid + sc->nobstacle; b++) {
    const PetscReal *B = b < sc->nfluid ? &sc->fluid[6 * b] : &sc->obstacle[6 * (b - sc->nfluid)];
    for (int d = 0; d < 3; d++) {
      lo[d] = PetscMin(lo[d], B[d]);
      hi[d] = PetscMax(hi[d], B[3 + d]);
    }
  }
  if (sc->bodies)
    for (PetscInt k = 0; k < sc->bodies->n; k++)
      for (int d = 0; d < 3; d++) {
        lo[d] = PetscMin(lo[d], sc->bodies->b[k].x[d] - sc->bodies->rbound[k]);
        hi[d] = PetscMax(hi[d], sc->bodies->b[k].x[d] + sc->bodies->rbound[k]);
      }
  for (int d = 0; d < 3; d++) {
    sc->domain_lo[d] = lo[d] - support;
    sc->domain_hi[d] = hi[d] + support;
  }
  /* room above for splashes: half the height of everything */
  sc->domain_hi[2] += 0.5 * (hi[2] - lo[2]);
  PetscFunctionReturn(0);
}

/* The free surface of a fluid block as its particles make it: the top of its highest lattice layer,
   anchor + (i1 + 1) dp, not the block's nominal top (131 mm of water at dp = 5 mm is 26 layers,
   130 mm: starting from the nominal top would put 1 mm of pressure too much everywhere). */
static PetscReal LatticeTop(const SphScene *sc, const PetscReal *B)
{
  PetscInt i0, i1;
  LatticeRange(sc->anchor[2], sc->dp, B[2], B[5], &i0, &i1);
  return sc->anchor[2] + (i1 + 1) * sc->dp;
}

/* Depth below the free surface for the hydrostatic start: the highest lattice top of the fluid
   blocks whose footprint (widened by `widen` for wall particles beside the water) contains the point. */
static PetscReal Depth(const SphScene *sc, const PetscReal x[3], PetscReal widen)
{
  PetscReal top = -PETSC_MAX_REAL;
  for (PetscInt b = 0; b < sc->nfluid; b++) {
    const PetscReal *B = &sc->fluid[6 * b];
    if (x[0] >= B[0] - widen && x[0] < B[3] + widen && x[1] >= B[1] - widen && x[1] < B[4] + widen) top = PetscMax(top, LatticeTop(sc, B));
  }
  return top == -PETSC_MAX_REAL ? 0.0 : top - x[2];
}

PetscReal SphSceneStartDensity(const SphScene *sc, const SphFluid *fl, const PetscReal x[3], SphKind kind)
{
  if (!sc->nfluid) return fl->rho0;
  return SphFluidHydrostaticDensity(fl, Depth(sc, x, kind == SPH_KIND_FLUID ? 0.0 : (sc->layers + 1) * sc->dp));
}

/* Generation runs twice: once to count this rank's points, then to fill exactly that many slots
   (growing the swarm on the way would leave the peak memory at up to twice the need). */
typedef enum { EMIT_WORK, EMIT_COUNT, EMIT_FILL } EmitMode;

typedef struct {
  SphParticles  *ps;
  const SphGrid *grid;
  SphFields      f;
  EmitMode       mode;
  PetscInt      *work; /* EMIT_WORK: work per cell of this rank's share (id mod size) */
  PetscInt       nlocal;
  PetscInt64     id; /* canonical id of the next accepted point */
} Emitter;

/* One particle at x; body >= 0 with its body-frame offset xb for a surface particle. */
static PetscErrorCode EmitterPushPoint(Emitter *em, const SphScene *sc, const SphFluid *fl, const PetscReal x[3], SphKind kind, PetscInt body, const PetscReal xb[3], PetscReal mass)
{
  PetscFunctionBeginUser;
  const PetscInt64 id = em->id++;
  const PetscInt   c  = SphGridCellOf(em->grid, x);
  PetscCheck(c >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Particle %lld at (%g, %g, %g) m lies outside the domain box: widen -domain_lo/-domain_hi", (long long)id, (double)x[0], (double)x[1], (double)x[2]);
  if (em->mode == EMIT_WORK) {
    if (id % em->ps->size == em->ps->rank) em->work[c] += SphDomainWork(kind);
    PetscFunctionReturn(0);
  }
  if (em->grid->owner[c] != em->ps->rank) PetscFunctionReturn(0);
  if (em->mode == EMIT_COUNT) {
    em->nlocal++;
    PetscFunctionReturn(0);
  }
  const PetscInt k = em->nlocal++;
  for (int d = 0; d < 3; d++) {
    em->f.x[3 * k + d] = x[d];
    em->f.v[3 * k + d] = 0;
  }
  em->f.rho[k]  = SphSceneStartDensity(sc, fl, x, kind); /* no water: rho0, the surface particles are DEM spheres only */
  em->f.m[k]    = mass;
  em->f.kind[k] = kind;
  em->f.id[k]   = id;
  em->f.rank[k] = em->ps->rank;
  if (em->f.body) {
    em->f.body[k] = body;
    for (int d = 0; d < 3; d++) em->f.xb[3 * k + d] = body >= 0 ? xb[d] : 0;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode EmitterPush(Emitter *em, const SphScene *sc, const SphFluid *fl, const PetscInt i[3], SphKind kind)
{
  PetscReal x[3];

  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) x[d] = sc->anchor[d] + (i[d] + 0.5) * sc->dp;
  PetscCall(EmitterPushPoint(em, sc, fl, x, kind, -1, NULL, fl->rho0 * sc->dp * sc->dp * sc->dp));
  PetscFunctionReturn(0);
}

static PetscErrorCode Emit(SphScene *sc, const SphFluid *fl, Emitter *e)
{
  Emitter        em    = *e;
  IBox           outer = {{0}, {0}}, inner = {{0}, {0}}, flu[SPH_MAX_BOXES];
  PetscInt       i[3];
  PetscInt64     n0;
  const PetscInt nb = sc->bodies ? sc->bodies->n : 0;

  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < sc->nfluid; b++) flu[b] = BoxLattice(sc, &sc->fluid[6 * b]);
  /* tank walls: boundary particles exist for the fluid only (the DEM's walls are planes) */
  if (sc->has_tank && sc->nfluid) {
    TankLattice(sc, &outer, &inner);
    for (i[2] = outer.lo[2]; i[2] <= inner.hi[2]; i[2]++)
      for (i[1] = outer.lo[1]; i[1] <= outer.hi[1]; i[1]++)
        for (i[0] = outer.lo[0]; i[0] <= outer.hi[0]; i[0]++)
          if (IsTankWall(sc, &outer, &inner, i)) {
            const PetscReal x[3] = {TankCoord(sc, 0, i[0]), TankCoord(sc, 1, i[1]), TankCoord(sc, 2, i[2])};
            PetscCall(EmitterPushPoint(&em, sc, fl, x, SPH_KIND_FIXED, -1, NULL, fl->rho0 * sc->dp * sc->dp * sc->dp));
          }
  }
  sc->nwall_particles = (PetscInt)em.id;
  /* obstacles: the outer `layers` layers of each box's own lattice (ObstacleColumns), but what the
     tank's walls or an earlier obstacle hold; each particle has the mass of its cell's water */
  n0 = em.id;
  for (PetscInt b = 0; b < (sc->nfluid ? sc->nobstacle : 0); b++) {
    const PetscReal *B = &sc->obstacle[6 * b];
    PetscInt         m[3], k[3];
    PetscReal        s[3];
    for (int d = 0; d < 3; d++) ObstacleColumns(sc, B, d, &m[d], &s[d]);
    for (k[2] = 0; k[2] < m[2]; k[2]++)
      for (k[1] = 0; k[1] < m[1]; k[1]++)
        for (k[0] = 0; k[0] < m[0]; k[0]++) {
          PetscBool shell = PETSC_FALSE, dup = PETSC_FALSE;
          PetscReal x[3];
          for (int d = 0; d < 3; d++) {
            if (k[d] < sc->layers || m[d] - 1 - k[d] < sc->layers) shell = PETSC_TRUE;
            x[d] = B[d] + (k[d] + 0.5) * s[d];
          }
          if (!shell || InTankWalls(sc, x)) continue;
          for (PetscInt c = 0; c < b && !dup; c++) dup = InBox(&sc->obstacle[6 * c], x, 0);
          if (!dup) PetscCall(EmitterPushPoint(&em, sc, fl, x, SPH_KIND_FIXED, -1, NULL, fl->rho0 * s[0] * s[1] * s[2]));
        }
  }
  sc->nobstacle_particles = (PetscInt)(em.id - n0);
  /* water: lattice points of the blocks outside walls, obstacles and earlier blocks, and no closer
     than dp/2 to an obstacle's or a body's surface (the lattice's own gap) */
  n0 = em.id;
  for (PetscInt b = 0; b < sc->nfluid; b++) {
    const IBox *o = &flu[b];
    for (i[2] = o->lo[2]; i[2] <= o->hi[2]; i[2]++)
      for (i[1] = o->lo[1]; i[1] <= o->hi[1]; i[1]++)
        for (i[0] = o->lo[0]; i[0] <= o->hi[0]; i[0]++) {
          PetscBool skip = IsTankWall(sc, &outer, &inner, i);
          PetscReal x[3];
          for (int d = 0; d < 3; d++) x[d] = sc->anchor[d] + (i[d] + 0.5) * sc->dp;
          for (PetscInt c = 0; c < sc->nobstacle && !skip; c++) skip = InBox(&sc->obstacle[6 * c], x, 0.5 * sc->dp * (1 - 1e-6));
          for (PetscInt c = 0; c < b && !skip; c++)
            if (InIBox(&flu[c], i)) skip = PETSC_TRUE;
          if (!skip && nb) skip = SphBodiesExclude(sc->bodies, x, 0.5 * sc->dp * (1 - 1e-6));
          if (!skip) PetscCall(EmitterPush(&em, sc, fl, i, SPH_KIND_FLUID));
        }
  }
  sc->nfluid_particles = (PetscInt)(em.id - n0);
  /* the bodies, where they are now: surface spheres (massless for the water unless they are its
     boundary, the shell of -body_fluid_boundary shell), then the boundary layers inside */
  n0 = em.id;
  for (PetscInt k = 0; k < nb; k++) {
    const SphBodies *bs = sc->bodies;
    const PetscReal  ms = bs->mass_factor * fl->rho0 * sc->dp * sc->dp * sc->dp;
    for (PetscInt j = bs->xoff[k]; j < bs->xoff[k + 1]; j++) {
      PetscReal x[3];
      SphBodyToWorld(&bs->b[k], &bs->xb[3 * j], x);
      PetscCall(EmitterPushPoint(&em, sc, fl, x, SphBodiesDEMKind(bs), k, &bs->xb[3 * j], ms));
    }
    for (PetscInt j = bs->foff[k]; j < bs->foff[k + 1]; j++) {
      PetscReal x[3];
      SphBodyToWorld(&bs->b[k], &bs->xfill[3 * j], x);
      PetscCall(EmitterPushPoint(&em, sc, fl, x, SPH_KIND_MOVING, k, &bs->xfill[3 * j], bs->mfill[k]));
    }
  }
  sc->nbody_particles = (PetscInt)(em.id - n0);
  *e                  = em;
  PetscFunctionReturn(0);
}

PetscErrorCode SphSceneCountWork(SphScene *sc, const SphFluid *fl, const SphGrid *g, SphParticles *ps, PetscInt work[])
{
  Emitter em;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&em, sizeof(em)));
  em.ps   = ps;
  em.grid = g;
  em.mode = EMIT_WORK;
  em.work = work;
  PetscCall(PetscArrayzero(work, g->ncells));
  PetscCall(Emit(sc, fl, &em));
  PetscFunctionReturn(0);
}

PetscErrorCode SphSceneGenerate(SphScene *sc, const SphFluid *fl, const SphGrid *g, SphParticles *ps)
{
  Emitter em;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&em, sizeof(em)));
  em.ps   = ps;
  em.grid = g;
  em.mode = EMIT_COUNT;
  PetscCall(Emit(sc, fl, &em));
  PetscCall(SphParticlesSetLocalSize(ps, em.nlocal));
  PetscCall(SphParticlesGetFields(ps, &em.f));
  em.nlocal = 0;
  em.id     = 0;
  em.mode   = EMIT_FILL;
  PetscCall(Emit(sc, fl, &em));
  PetscCall(SphParticlesRestoreFields(ps, &em.f));
  if (sc->bodies && sc->bodies->n) {
    /* every surface particle carries its offset now; body velocities follow from the state */
    PetscCall(SphParticlesGetFields(ps, &em.f));
    PetscCall(SphBodiesPlaceParticles(sc->bodies, &em.f));
    PetscCall(SphParticlesRestoreFields(ps, &em.f));
  }
  PetscCheck(em.id > 0, ps->comm, PETSC_ERR_ARG_WRONG, "The scene produced no particles: check -dp against the box sizes");
  /* every rank enumerates every point, so the counts are global and the same everywhere */
  PetscCheck(!sc->nfluid || sc->nfluid_particles > 0, ps->comm, PETSC_ERR_ARG_WRONG,
             "-fluid_boxes: the %" PetscInt_FMT " water block(s) hold no particle at dp = %g m (inside obstacles, bodies or walls, or thinner than dp): check the boxes against -dp", sc->nfluid, (double)sc->dp);
  PetscCheck(em.id < PETSC_MAX_INT, ps->comm, PETSC_ERR_ARG_OUTOFRANGE, "%lld particles exceed this PETSc's 32-bit indices", (long long)em.id);
  PetscFunctionReturn(0);
}

PetscErrorCode SphSceneView(SphScene *sc, PetscViewer v)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(v, "Scene: dp = %g m, %" PetscInt_FMT " fluid, %" PetscInt_FMT " wall, %" PetscInt_FMT " obstacle and %" PetscInt_FMT " body particles (%" PetscInt_FMT " in all), %" PetscInt_FMT " boundary layers\n",
                                   (double)sc->dp, sc->nfluid_particles, sc->nwall_particles, sc->nobstacle_particles, sc->nbody_particles, sc->nfluid_particles + sc->nwall_particles + sc->nobstacle_particles + sc->nbody_particles, sc->layers));
  if (sc->has_tank) {
    PetscCall(PetscViewerASCIIPrintf(v, "  open-top tank: inner corner (%g, %g, %g) m, size %g x %g x %g m\n", (double)sc->tank_origin[0], (double)sc->tank_origin[1], (double)sc->tank_origin[2], (double)sc->tank_size[0], (double)sc->tank_size[1],
                                     (double)sc->tank_size[2]));
    /* what the lattice cannot match exactly: the water's gap to the side walls, the walls' top */
    const PetscReal gx = 0.5 * (sc->tank_size[0] - sc->ncol[0] * sc->dp), gy = 0.5 * (sc->tank_size[1] - sc->ncol[1] * sc->dp), hz = sc->ncol[2] * sc->dp;
    if (gx > 1e-6 * sc->dp || gy > 1e-6 * sc->dp || sc->tank_size[2] - hz > 1e-6 * sc->dp)
      PetscCall(PetscViewerASCIIPrintf(v, "  built: walls on the tank's faces, %g m high; the water's %" PetscInt_FMT " x %" PetscInt_FMT " columns of dp leave %.2f mm and %.2f mm beside the x and y walls (%.2f and %.2f dp)\n", (double)hz,
                                       sc->ncol[0], sc->ncol[1], (double)(1e3 * gx), (double)(1e3 * gy), (double)(gx / sc->dp), (double)(gy / sc->dp)));
  }
  for (PetscInt b = 0; b < sc->nobstacle; b++) {
    PetscInt  m[3];
    PetscReal s[3];
    for (int d = 0; d < 3; d++) ObstacleColumns(sc, &sc->obstacle[6 * b], d, &m[d], &s[d]);
    if (PetscAbsReal(s[0] - sc->dp) > 1e-6 * sc->dp || PetscAbsReal(s[1] - sc->dp) > 1e-6 * sc->dp || PetscAbsReal(s[2] - sc->dp) > 1e-6 * sc->dp)
      PetscCall(PetscViewerASCIIPrintf(v, "  built: obstacle %" PetscInt_FMT " as given, its particles %g x %g x %g m apart (dp %g m)\n", b, (double)s[0], (double)s[1], (double)s[2], (double)sc->dp));
  }
  PetscCall(
      PetscViewerASCIIPrintf(v, "  %" PetscInt_FMT " fluid block(s), deepest %g m; %" PetscInt_FMT " obstacle(s); gravity (%g, %g, %g) m/s^2\n", sc->nfluid, (double)sc->depth, sc->nobstacle, (double)sc->g[0], (double)sc->g[1], (double)sc->g[2]));
  PetscCall(PetscViewerASCIIPrintf(v, "  domain [%g, %g] x [%g, %g] x [%g, %g] m\n", (double)sc->domain_lo[0], (double)sc->domain_hi[0], (double)sc->domain_lo[1], (double)sc->domain_hi[1], (double)sc->domain_lo[2], (double)sc->domain_hi[2]));
  PetscFunctionReturn(0);
}

/* Checkpoint part: the particle spacing, which a restart must share with the run it continues. */
PetscErrorCode SphSceneCheckpointSave(SphScene *sc, SphCheckpointFile *cf)
{
  const double dp = sc->dp;

  PetscFunctionBeginUser;
  PetscCall(SphH5WriteAttribute(cf->fid, "dp", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &dp, cf->fname));
  PetscFunctionReturn(0);
}

PetscErrorCode SphSceneCheckpointLoad(SphScene *sc, SphCheckpointFile *cf)
{
  double dp;

  PetscFunctionBeginUser;
  PetscCall(SphH5ReadAttribute(cf->comm, cf->fid, "dp", H5T_NATIVE_DOUBLE, &dp, cf->fname));
  PetscCheck(PetscAbsReal(dp - sc->dp) <= 1e-12 * dp, cf->comm, PETSC_ERR_ARG_INCOMP, "-ts_restart %s: the checkpoint has dp = %g m, the options -dp = %g m: restart with the run's own options", cf->fname, dp, (double)sc->dp);
  PetscFunctionReturn(0);
}
