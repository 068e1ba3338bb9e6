/* Body shape "box": edge lengths size[0..2] along body x, y, z, centred on the centre of mass. */
#include <sphdem/bodydistance.h>
#include <sphdem/options.h>

PetscErrorCode SphBodySetBox(SphBody *b, const PetscReal size[3])
{
  PetscFunctionBeginUser;
  PetscCheck(size[0] > 0 && size[1] > 0 && size[2] > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Box edge lengths must be positive [m], got %g x %g x %g", (double)size[0], (double)size[1], (double)size[2]);
  PetscCall(SphBodySetShape(b, "box"));
  for (int d = 0; d < 3; d++) b->size[d] = size[d];
  PetscCall(SphBodySetUpShape(b));
  PetscFunctionReturn(0);
}

static PetscErrorCode BoxSetFromOptions(SphBody *b, MPI_Comm comm, const char prefix[])
{
  PetscReal   size[3] = {0, 0, 0};
  PetscInt    n       = 3;
  PetscBool   set;
  const char *pre = prefix ? prefix : "";

  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, prefix, "Rigid body: box", NULL);
  PetscCall(SphOptionsRealArray("-size", "Box edge lengths along body x, y, z [m]", "SphBodySetFromOptions", size, &n, &set));
  PetscOptionsEnd();
  PetscCheck(!set || n == 3, comm, PETSC_ERR_ARG_SIZ, "-%ssize takes 3 values, got %" PetscInt_FMT, pre, n);
  PetscCheck(size[0] > 0 && size[1] > 0 && size[2] > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%ssize must be three positive lengths for a box [m]", pre);
  PetscCall(SphBodySetBox(b, size));
  PetscFunctionReturn(0);
}

static PetscErrorCode BoxMassProperties(SphBody *b)
{
  const PetscReal *size = b->size;

  PetscFunctionBeginUser;
  b->volume = size[0] * size[1] * size[2];
  b->J[0]   = b->volume * (size[1] * size[1] + size[2] * size[2]) / 12.0;
  b->J[4]   = b->volume * (size[0] * size[0] + size[2] * size[2]) / 12.0;
  b->J[8]   = b->volume * (size[0] * size[0] + size[1] * size[1]) / 12.0;
  PetscFunctionReturn(0);
}

static PetscReal BoxDistance(const SphBody *b, const PetscReal p[3])
{
  PetscReal q[3], out = 0, in = -PETSC_MAX_REAL;
  for (int d = 0; d < 3; d++) {
    q[d] = PetscAbsReal(p[d]) - 0.5 * b->size[d];
    out += q[d] > 0 ? q[d] * q[d] : 0;
    in = PetscMax(in, q[d]);
  }
  return PetscSqrtReal(out) + PetscMin(in, 0.0);
}

/* Outside: towards the nearest point of a face, edge or corner; inside: the nearest face's normal. */
static PetscReal BoxDistanceNormal(const SphBody *b, const SphDistanceGrid *G, const PetscReal p[3], PetscReal n[3])
{
  PetscReal q[3], o2 = 0, in = -PETSC_MAX_REAL;
  int       kin = 0;
  (void)G;
  for (int d = 0; d < 3; d++) {
    q[d] = PetscAbsReal(p[d]) - 0.5 * b->size[d];
    if (q[d] > 0) o2 += q[d] * q[d];
    if (q[d] > in) {
      in  = q[d];
      kin = d;
    }
  }
  if (o2 > 0) {
    const PetscReal o = PetscSqrtReal(o2);
    for (int d = 0; d < 3; d++) n[d] = q[d] > 0 ? PetscCopysignReal(q[d] / o, p[d]) : 0;
    return o;
  }
  n[0] = n[1] = n[2] = 0;
  n[kin]             = p[kin] >= 0 ? 1 : -1;
  return in;
}

static void BoxBounds(const SphBody *b, PetscReal lo[3], PetscReal hi[3])
{
  for (int d = 0; d < 3; d++) {
    lo[d] = -0.5 * b->size[d];
    hi[d] = 0.5 * b->size[d];
  }
}

/* The surface nodes of the (n0+1) x (n1+1) x (n2+1) lattice: each edge and corner node once, the
   faces exact planes. */
static PetscErrorCode BoxSample(const SphBody *b, PetscReal s, PetscInt *np, PetscReal **xb)
{
  const PetscReal smallest = PetscMin(b->size[0], PetscMin(b->size[1], b->size[2]));
  SphPointList    p        = {0, 0, NULL};
  PetscInt        n[3];
  PetscReal       h[3];

  PetscFunctionBeginUser;
  PetscCheck(smallest > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's shape before sampling its surface");
  PetscCheck(s <= smallest, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Surface particle spacing %g m exceeds the box's shortest edge %g m (box %g x %g x %g m)", (double)s, (double)smallest, (double)b->size[0], (double)b->size[1],
             (double)b->size[2]);
  for (int d = 0; d < 3; d++) {
    n[d] = SphSurfaceIntervals(b->size[d], s);
    h[d] = 0.5 * b->size[d];
  }
  for (PetscInt i = 0; i <= n[0]; i++)
    for (PetscInt j = 0; j <= n[1]; j++) {
      const PetscBool side = (PetscBool)(i == 0 || i == n[0] || j == 0 || j == n[1]);
      for (PetscInt k = 0; k <= n[2]; k += side ? 1 : n[2]) PetscCall(SphPointListPush(&p, SphSurfaceGridCoord(i, n[0], h[0]), SphSurfaceGridCoord(j, n[1], h[1]), SphSurfaceGridCoord(k, n[2], h[2])));
    }
  *np = p.n;
  *xb = p.x;
  PetscFunctionReturn(0);
}

/* The box's own lattice of about dp (a whole number of cells per edge), the first layer dp/2 under
   each face as the tank walls under theirs; layer l lies at depth (l + 1/2) h. */
static PetscErrorCode BoxFill(const SphBody *b, PetscReal dp, PetscInt layers, PetscInt *n, PetscReal **xb, PetscReal *vol)
{
  PetscReal h[3], lo[3];
  PetscInt  N[3], m = 0;

  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) {
    N[d]  = PetscMax(1, (PetscInt)PetscFloorReal(b->size[d] / dp + 0.5));
    h[d]  = b->size[d] / N[d];
    lo[d] = -0.5 * b->size[d];
  }
  PetscCall(PetscMalloc1(3 * (size_t)N[0] * (size_t)N[1] * (size_t)N[2] + 3, xb)); /* sized in 64 bits; FillSample (bodies.c) bounds the count */
  for (PetscInt k = 0; k < N[2]; k++)
    for (PetscInt j = 0; j < N[1]; j++)
      for (PetscInt i = 0; i < N[0]; i++) {
        PetscInt l = PETSC_MAX_INT;
        l          = PetscMin(l, PetscMin(i, N[0] - 1 - i));
        l          = PetscMin(l, PetscMin(j, N[1] - 1 - j));
        l          = PetscMin(l, PetscMin(k, N[2] - 1 - k));
        if (l >= layers) continue;
        (*xb)[3 * m]     = lo[0] + (i + 0.5) * h[0];
        (*xb)[3 * m + 1] = lo[1] + (j + 0.5) * h[1];
        (*xb)[3 * m + 2] = lo[2] + (k + 0.5) * h[2];
        m++;
      }
  *n   = m;
  *vol = h[0] * h[1] * h[2];
  PetscFunctionReturn(0);
}

static PetscErrorCode BoxView(const SphBody *b, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "Rigid body: box %g x %g x %g m", (double)b->size[0], (double)b->size[1], (double)b->size[2]));
  PetscFunctionReturn(0);
}

static const char *const BoxOptions[] = {"size", NULL};

const SphBodyShapeOps SphBodyShapeOps_box = {
    .options        = BoxOptions,
    .SetFromOptions = BoxSetFromOptions,
    .MassProperties = BoxMassProperties,
    .Distance       = BoxDistance,
    .DistanceNormal = BoxDistanceNormal,
    .Bounds         = BoxBounds,
    .Sample         = BoxSample,
    .Fill           = BoxFill,
    .View           = BoxView,
};
