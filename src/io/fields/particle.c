/* The particle files' standard fields (iofield.h). Integers are written as int32 copies, so that
   the file layout does not depend on PetscInt's width and HDF5 stays collective (a type conversion
   would make it fall back to independent I/O; io.c converts the reals itself for the same reason). */
#include <sphdem/iofield.h>

static void GetVelocity(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  *data = f->v;
}

static void GetDensity(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  *data = f->rho;
}

/* Not stored: the equation of state of the density (eq. 6), as the sweep uses it. */
static void GetPressure(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  const SphFluid *fl = ctx->fluid;
  PetscReal      *p  = (PetscReal *)buf;
  for (PetscInt i = 0; i < f->n; i++) p[i] = (fl && fl->active) ? SphFluidPressure(fl, f->rho[i]) : 0.0;
  *data = p;
}

static void GetMass(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  *data = f->m;
}

static void GetKind(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  int32_t *k = (int32_t *)buf;
  for (PetscInt i = 0; i < f->n; i++) k[i] = (int32_t)f->kind[i];
  *data = k;
}

/* The rank that owned the particle when it was written. */
static void GetRank(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  int32_t *r = (int32_t *)buf;
  if (f->rank)
    for (PetscInt i = 0; i < f->n; i++) r[i] = (int32_t)f->rank[i];
  else
    for (PetscInt i = 0; i < f->n; i++) r[i] = (int32_t)ctx->rank;
  *data = r;
}

static void GetId(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  *data = f->id;
}

/* Scenes with bodies: each particle's body index, -1 for the water and the walls. */
static PetscBool HasBody(const SphFields *f, const SphIOFieldContext *ctx)
{
  return f->body ? PETSC_TRUE : PETSC_FALSE;
}

static void GetBody(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data)
{
  int32_t *b = (int32_t *)buf;
  for (PetscInt i = 0; i < f->n; i++) b[i] = (int32_t)f->body[i];
  *data = b;
}

/* A fixed boundary particle keeps its place, zero velocity, mass, kind, id and body; its density
   and pressure follow its boundary rule every step, and its rank the decomposition. */
const SphIOFieldOps SphIOFieldOps_velocity = {.ncol = 3, .type = SPH_IO_REAL, .units = "m/s", .fixed_constant = PETSC_TRUE, .Get = GetVelocity};
const SphIOFieldOps SphIOFieldOps_density  = {.ncol = 1, .type = SPH_IO_REAL, .units = "kg/m^3", .Get = GetDensity};
const SphIOFieldOps SphIOFieldOps_pressure = {.ncol = 1, .type = SPH_IO_REAL, .units = "Pa", .Get = GetPressure};
const SphIOFieldOps SphIOFieldOps_mass     = {.ncol = 1, .type = SPH_IO_REAL, .units = "kg", .fixed_constant = PETSC_TRUE, .Get = GetMass};
const SphIOFieldOps SphIOFieldOps_kind     = {.ncol = 1, .type = SPH_IO_I32, .units = "1", .fixed_constant = PETSC_TRUE, .Get = GetKind};
const SphIOFieldOps SphIOFieldOps_rank     = {.ncol = 1, .type = SPH_IO_I32, .units = "1", .Get = GetRank};
const SphIOFieldOps SphIOFieldOps_id       = {.ncol = 1, .type = SPH_IO_I64, .units = "1", .fixed_constant = PETSC_TRUE, .Get = GetId};
const SphIOFieldOps SphIOFieldOps_body     = {.ncol = 1, .type = SPH_IO_I32, .units = "1", .fixed_constant = PETSC_TRUE, .Present = HasBody, .Get = GetBody};
