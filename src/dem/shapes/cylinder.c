/* Body shape "cylinder": radius R, length L along body z, centred on the centre of mass. */
#include <sphdem/bodydistance.h>
#include <sphdem/options.h>

PetscErrorCode SphBodySetCylinder(SphBody *b, PetscReal radius, PetscReal length)
{
  PetscFunctionBeginUser;
  PetscCheck(radius > 0 && length > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Cylinder radius and length must be positive [m], got %g and %g", (double)radius, (double)length);
  PetscCall(SphBodySetShape(b, "cylinder"));
  b->radius = radius;
  b->length = length;
  PetscCall(SphBodySetUpShape(b));
  PetscFunctionReturn(0);
}

static PetscErrorCode CylinderSetFromOptions(SphBody *b, MPI_Comm comm, const char prefix[])
{
  PetscReal   radius = 0, length = 0;
  const char *pre = prefix ? prefix : "";

  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, prefix, "Rigid body: cylinder", NULL);
  PetscCall(SphOptionsReal("-radius", "Cylinder radius [m]", "SphBodySetFromOptions", radius, &radius, NULL));
  PetscCall(SphOptionsReal("-length", "Cylinder length, along body z [m]", "SphBodySetFromOptions", length, &length, NULL));
  PetscOptionsEnd();
  PetscCheck(radius > 0 && length > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sradius and -%slength must be positive for a cylinder [m], got %g and %g", pre, pre, (double)radius, (double)length);
  PetscCall(SphBodySetCylinder(b, radius, length));
  PetscFunctionReturn(0);
}

static PetscErrorCode CylinderMassProperties(SphBody *b)
{
  const PetscReal radius = b->radius, length = b->length;

  PetscFunctionBeginUser;
  b->volume = PETSC_PI * radius * radius * length;
  b->J[0] = b->J[4] = b->volume * (3 * radius * radius + length * length) / 12.0;
  b->J[8]           = 0.5 * b->volume * radius * radius;
  PetscFunctionReturn(0);
}

static PetscReal CylinderDistance(const SphBody *b, const PetscReal p[3])
{
  const PetscReal d0 = PetscSqrtReal(p[0] * p[0] + p[1] * p[1]) - b->radius, d1 = PetscAbsReal(p[2]) - 0.5 * b->length;
  const PetscReal o0 = PetscMax(d0, 0.0), o1 = PetscMax(d1, 0.0);
  return PetscMin(PetscMax(d0, d1), 0.0) + PetscSqrtReal(o0 * o0 + o1 * o1);
}

/* Outside: towards the nearest point of the side, a cap or a rim; inside: the nearest face's normal. */
static PetscReal CylinderDistanceNormal(const SphBody *b, const SphDistanceGrid *G, const PetscReal p[3], PetscReal n[3])
{
  const PetscReal rr = PetscSqrtReal(p[0] * p[0] + p[1] * p[1]), qr = rr - b->radius, qz = PetscAbsReal(p[2]) - 0.5 * b->length;
  const PetscReal er[2] = {rr > 0 ? p[0] / rr : 1, rr > 0 ? p[1] / rr : 0}, sz = p[2] >= 0 ? 1 : -1;
  (void)G;
  if (qr > 0 || qz > 0) {
    const PetscReal orr = PetscMax(qr, 0), oz = PetscMax(qz, 0), o = PetscSqrtReal(orr * orr + oz * oz);
    n[0] = orr / o * er[0];
    n[1] = orr / o * er[1];
    n[2] = oz / o * sz;
    return o;
  }
  if (qr > qz) {
    n[0] = er[0];
    n[1] = er[1];
    n[2] = 0;
    return qr;
  }
  n[0] = n[1] = 0;
  n[2]        = sz;
  return qz;
}

static void CylinderBounds(const SphBody *b, PetscReal lo[3], PetscReal hi[3])
{
  lo[0] = lo[1] = -b->radius;
  hi[0] = hi[1] = b->radius;
  lo[2]         = -0.5 * b->length;
  hi[2]         = 0.5 * b->length;
}

/* Caps: the centre and inner rings (the rim ring belongs to the side); the side: rings, the two rims
   included. Alternate rings staggered. */
static PetscErrorCode CylinderSample(const SphBody *b, PetscReal s, PetscInt *n, PetscReal **xb)
{
  const PetscReal R = b->radius, L = b->length;
  SphPointList    p = {0, 0, NULL};

  PetscFunctionBeginUser;
  PetscCheck(R > 0 && L > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's shape before sampling its surface");
  PetscCheck(s <= PetscMin(2 * R, L), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Surface particle spacing %g m exceeds the cylinder's smallest dimension %g m (diameter %g m, length %g m)", (double)s, (double)PetscMin(2 * R, L), (double)(2 * R),
             (double)L);
  {
    const PetscInt nr = SphSurfaceIntervals(R, s), nz = SphSurfaceIntervals(L, s), mrim = SphSurfaceIntervals(2 * PETSC_PI * R, s);
    for (int c = 0; c < 2; c++) {
      const PetscReal z = c ? 0.5 * L : -0.5 * L;
      PetscCall(SphPointListPush(&p, 0, 0, z));
      for (PetscInt j = 1; j < nr; j++) {
        const PetscReal r = R * (PetscReal)j / (PetscReal)nr;
        PetscCall(SphPointListPushRing(&p, r, z, PetscMax(1, SphSurfaceIntervals(2 * PETSC_PI * r, s)), (PetscBool)(j % 2)));
      }
    }
    for (PetscInt k = 0; k <= nz; k++) PetscCall(SphPointListPushRing(&p, R, SphSurfaceGridCoord(k, nz, 0.5 * L), mrim, (PetscBool)(k % 2)));
  }
  *n  = p.n;
  *xb = p.x;
  PetscFunctionReturn(0);
}

static PetscErrorCode CylinderView(const SphBody *b, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "Rigid body: cylinder, radius %g m, length %g m along body z", (double)b->radius, (double)b->length));
  PetscFunctionReturn(0);
}

static const char *const CylinderOptions[] = {"radius", "length", NULL};

const SphBodyShapeOps SphBodyShapeOps_cylinder = {
    .options        = CylinderOptions,
    .SetFromOptions = CylinderSetFromOptions,
    .MassProperties = CylinderMassProperties,
    .Distance       = CylinderDistance,
    .DistanceNormal = CylinderDistanceNormal,
    .Bounds         = CylinderBounds,
    .Sample         = CylinderSample,
    .View           = CylinderView,
};
