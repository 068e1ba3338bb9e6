#include <sphdem/bodysurface.h>
#include <sphdem/bodyshape.h>

PetscErrorCode SphPointListPush(SphPointList *p, PetscReal x, PetscReal y, PetscReal z)
{
  PetscFunctionBeginUser;
  if (p->n == p->cap) {
    PetscReal *nx;
    /* 3 coordinates per point must stay indexable; doubled in 64 bits */
    PetscCheck(p->n < PETSC_MAX_INT / 3, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "A body's point list reached %" PetscInt_FMT " points, as many as can be indexed: use a larger spacing", p->n);
    p->cap = (PetscInt)PetscMin((PetscInt64)PETSC_MAX_INT / 3, PetscMax(64, 2 * (PetscInt64)p->cap));
    PetscCall(PetscMalloc1(3 * (size_t)p->cap, &nx));
    if (p->n) PetscCall(PetscArraycpy(nx, p->x, 3 * (size_t)p->n));
    PetscCall(PetscFree(p->x));
    p->x = nx;
  }
  p->x[3 * p->n]     = x;
  p->x[3 * p->n + 1] = y;
  p->x[3 * p->n + 2] = z;
  p->n++;
  PetscFunctionReturn(0);
}

PetscErrorCode SphPointListPushRing(SphPointList *p, PetscReal r, PetscReal z, PetscInt m, PetscBool stagger)
{
  PetscFunctionBeginUser;
  for (PetscInt j = 0; j < m; j++) {
    const PetscReal phi = 2 * PETSC_PI * ((PetscReal)j + (stagger ? 0.5 : 0.0)) / (PetscReal)m;
    PetscCall(SphPointListPush(p, r * PetscCosReal(phi), r * PetscSinReal(phi), z));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySurfaceSample(const SphBody *b, PetscReal s, PetscInt *n, PetscReal **xb)
{
  PetscFunctionBeginUser;
  PetscCheck(s > 0 && PetscIsNormalReal(s), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Surface particle spacing must be positive [m], got %g", (double)s);
  PetscCheck(b->ops, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's shape before sampling its surface");
  PetscCall(b->ops->Sample(b, s, n, xb));
  PetscFunctionReturn(0);
}

PetscReal SphBodySurfaceBoundingRadius(PetscInt n, const PetscReal xb[])
{
  PetscReal r2 = 0;
  for (PetscInt i = 0; i < n; i++) r2 = PetscMax(r2, xb[3 * i] * xb[3 * i] + xb[3 * i + 1] * xb[3 * i + 1] + xb[3 * i + 2] * xb[3 * i + 2]);
  return PetscSqrtReal(r2);
}
