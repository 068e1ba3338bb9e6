/* Body shape "sphere": radius R about the centre of mass. */
#include <sphdem/bodydistance.h>
#include <sphdem/vec3.h>
#include <sphdem/options.h>

PetscErrorCode SphBodySetSphere(SphBody *b, PetscReal radius)
{
  PetscFunctionBeginUser;
  PetscCheck(radius > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Sphere radius must be positive [m], got %g", (double)radius);
  PetscCall(SphBodySetShape(b, "sphere"));
  b->radius = radius;
  PetscCall(SphBodySetUpShape(b));
  PetscFunctionReturn(0);
}

static PetscErrorCode SphereSetFromOptions(SphBody *b, MPI_Comm comm, const char prefix[])
{
  PetscReal   radius = 0;
  const char *pre    = prefix ? prefix : "";

  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, prefix, "Rigid body: sphere", NULL);
  PetscCall(SphOptionsReal("-radius", "Sphere radius [m]", "SphBodySetFromOptions", radius, &radius, NULL));
  PetscOptionsEnd();
  PetscCheck(radius > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sradius must be positive for a sphere [m], got %g", pre, (double)radius);
  PetscCall(SphBodySetSphere(b, radius));
  PetscFunctionReturn(0);
}

static PetscErrorCode SphereMassProperties(SphBody *b)
{
  const PetscReal radius = b->radius;

  PetscFunctionBeginUser;
  b->volume = 4.0 / 3.0 * PETSC_PI * radius * radius * radius;
  b->J[0] = b->J[4] = b->J[8] = 0.4 * b->volume * radius * radius;
  PetscFunctionReturn(0);
}

static PetscReal SphereDistance(const SphBody *b, const PetscReal p[3])
{
  return PetscSqrtReal(SphDot3(p, p)) - b->radius;
}

static PetscReal SphereDistanceNormal(const SphBody *b, const SphDistanceGrid *G, const PetscReal p[3], PetscReal n[3])
{
  const PetscReal r = PetscSqrtReal(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  if (r > 0)
    for (int d = 0; d < 3; d++) n[d] = p[d] / r;
  else {
    n[0] = n[1] = 0;
    n[2]        = 1;
  }
  return r - b->radius;
}

static void SphereBounds(const SphBody *b, PetscReal lo[3], PetscReal hi[3])
{
  for (int d = 0; d < 3; d++) {
    lo[d] = -b->radius;
    hi[d] = b->radius;
  }
}

/* Latitude rings at equal polar steps, the poles exactly, so that a body falling on a pole touches
   with a sample (bodysurface.h). */
static PetscErrorCode SphereSample(const SphBody *b, PetscReal s, PetscInt *n, PetscReal **xb)
{
  const PetscReal R = b->radius;
  SphPointList    p = {0, 0, NULL};

  PetscFunctionBeginUser;
  PetscCheck(R > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's shape before sampling its surface");
  PetscCheck(s <= 2 * R, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Surface particle spacing %g m exceeds the sphere's diameter %g m", (double)s, (double)(2 * R));
  {
    const PetscInt nth = PetscMax(2, SphSurfaceIntervals(PETSC_PI * R, s));
    PetscCall(SphPointListPush(&p, 0, 0, R));
    for (PetscInt k = 1; k < nth; k++) {
      const PetscReal th = PETSC_PI * (PetscReal)k / (PetscReal)nth, r = R * PetscSinReal(th);
      PetscCall(SphPointListPushRing(&p, r, R * PetscCosReal(th), PetscMax(1, SphSurfaceIntervals(2 * PETSC_PI * r, s)), (PetscBool)(k % 2)));
    }
    PetscCall(SphPointListPush(&p, 0, 0, -R));
  }
  *n  = p.n;
  *xb = p.x;
  PetscFunctionReturn(0);
}

static PetscErrorCode SphereView(const SphBody *b, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "Rigid body: sphere, radius %g m", (double)b->radius));
  PetscFunctionReturn(0);
}

static const char *const SphereOptions[] = {"radius", NULL};

const SphBodyShapeOps SphBodyShapeOps_sphere = {
    .options        = SphereOptions,
    .SetFromOptions = SphereSetFromOptions,
    .MassProperties = SphereMassProperties,
    .Distance       = SphereDistance,
    .DistanceNormal = SphereDistanceNormal,
    .Bounds         = SphereBounds,
    .Sample         = SphereSample,
    .View           = SphereView,
};
