/* The boundary's geometry as each boundary particle sees it (SphBoundarySurfacePoint): "normal", the
   unit normal into the water at the nearest point of the surface that water can touch, and
   "surface_distance", how far that point is [m]; both 0 for the water, the bodies' surface samples
   and a boundary particle with no such surface. Written in scenes with walls or bodies, so that the
   mirror of the mdbc rule can be checked in ParaView (its ghost node is x + 2 d n). */
#include <sphdem/iofield.h>

static PetscBool HasBoundary(const SphFields *f, const SphIOFieldContext *ctx)
{
  return (PetscBool)(ctx->boundary && (ctx->boundary->nwall > 0 || (ctx->bodies && ctx->bodies->n > 0)));
}

/* d n = p - x of particle i, or 0 */
static void Offset(const SphFields *f, const SphIOFieldContext *ctx, PetscInt i, PetscReal o[3])
{
  PetscReal p[3];
  o[0] = o[1] = o[2] = 0;
  if (SphBoundarySurfacePoint(ctx->boundary, ctx->bodies, f->kind[i], f->body ? f->body[i] : -1, f->xb ? &f->xb[3 * i] : NULL, &f->x[3 * i], p))
    for (int d = 0; d < 3; d++) o[d] = p[d] - f->x[3 * i + d];
}

static void GetNormal(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  PetscReal *n = (PetscReal *)buf;
  for (PetscInt i = 0; i < f->n; i++) {
    PetscReal o[3];
    PetscReal l;
    Offset(f, ctx, i, o);
    l = PetscSqrtReal(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    for (int d = 0; d < 3; d++) n[3 * i + d] = l > 0 ? o[d] / l : 0;
  }
  *data = n;
}

static void GetDistance(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  PetscReal *s = (PetscReal *)buf;
  for (PetscInt i = 0; i < f->n; i++) {
    PetscReal o[3];
    Offset(f, ctx, i, o);
    s[i] = PetscSqrtReal(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
  }
  *data = s;
}

/* the walls' geometry does not change: written once for them */
const SphIOFieldOps SphIOFieldOps_normal           = {.ncol = 3, .type = SPH_IO_REAL, .units = "1", .fixed_constant = PETSC_TRUE, .Present = HasBoundary, .Get = GetNormal};
const SphIOFieldOps SphIOFieldOps_surface_distance = {.ncol = 1, .type = SPH_IO_REAL, .units = "m", .fixed_constant = PETSC_TRUE, .Present = HasBoundary, .Get = GetDistance};
