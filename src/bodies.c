#include <sphdem/bodies.h>
#include <sphdem/bodysurface.h>
#include <sphdem/log.h>

#define SPH_MAX_BODIES 100000

PetscErrorCode SphBodiesSetFromOptions(SphBodies *bs, MPI_Comm comm)
{
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(bs, sizeof(*bs)));
  bs->spacing = -1;
  bs->mass_factor = 1.0;
  PetscOptionsBegin(comm, NULL, "Rigid bodies", NULL);
  PetscCall(PetscOptionsInt("-body_count", "Number of rigid bodies, configured by -body0_*, -body1_*, ... [-]", "SphBodiesSetFromOptions", bs->n, &bs->n, NULL));
  PetscCall(PetscOptionsReal("-body_out_interval", "Simulated time between rows of bodies.csv [s] (0: every step)", "SphBodiesSetFromOptions", bs->out_interval, &bs->out_interval, NULL));
  PetscCall(PetscOptionsReal("-body_particle_spacing", "Spacing of the surface particles of the bodies [m] (default dp/2, as in the paper)", "SphBodiesSetFromOptions", bs->spacing, &bs->spacing, &set));
  PetscCall(PetscOptionsReal("-body_particle_mass", "Mass of a surface particle as the fraction of a fluid particle's, rho0 dp^3 [-]", "SphBodiesSetFromOptions", bs->mass_factor, &bs->mass_factor, NULL));
  PetscOptionsEnd();
  PetscCheck(bs->mass_factor > 0 && bs->mass_factor <= 10, comm, PETSC_ERR_ARG_OUTOFRANGE, "-body_particle_mass must be in (0, 10], got %g", (double)bs->mass_factor);
  PetscCheck(bs->n >= 0 && bs->n <= SPH_MAX_BODIES, comm, PETSC_ERR_ARG_OUTOFRANGE, "-body_count must be in [0, %d], got %" PetscInt_FMT, SPH_MAX_BODIES, bs->n);
  PetscCheck(bs->out_interval >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-body_out_interval must be >= 0 [s], got %g", (double)bs->out_interval);
  PetscCheck(!set || bs->spacing > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-body_particle_spacing must be positive [m], got %g", (double)bs->spacing);
  if (!bs->n) PetscFunctionReturn(0);
  PetscCall(PetscCalloc1(bs->n, &bs->b));
  for (PetscInt k = 0; k < bs->n; k++) {
    char prefix[64];
    PetscCall(PetscSNPrintf(prefix, sizeof(prefix), "body%" PetscInt_FMT "_", k));
    PetscCall(SphBodySetFromOptions(&bs->b[k], comm, prefix));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodiesSetUp(SphBodies *bs, PetscReal dp, const PetscReal g[3], MPI_Comm comm)
{
  PetscFunctionBeginUser;
  if (!bs->n) PetscFunctionReturn(0);
  if (bs->spacing <= 0) bs->spacing = 0.5 * dp;
  PetscCall(PetscCalloc4(bs->n, &bs->rbound, 3 * bs->n, &bs->ext, bs->n, &bs->nsurf, bs->n + 1, &bs->xoff));
  PetscCall(PetscCalloc6(3 * bs->n, &bs->Ff, 3 * bs->n, &bs->Tf, 3 * bs->n, &bs->Fc, 3 * bs->n, &bs->Tc, 3 * bs->n, &bs->F, 3 * bs->n, &bs->T));
  {
    PetscReal **xs;
    PetscCall(PetscMalloc1(bs->n, &xs));
    bs->nsurf_total = 0;
    for (PetscInt k = 0; k < bs->n; k++) {
      PetscCall(SphBodySetGravity(&bs->b[k], g));
      PetscCall(SphBodySurfaceSample(&bs->b[k], bs->spacing, &bs->nsurf[k], &xs[k]));
      bs->rbound[k] = SphBodySurfaceBoundingRadius(bs->nsurf[k], xs[k]);
      for (PetscInt j = 0; j < bs->nsurf[k]; j++)
        for (int d = 0; d < 3; d++) bs->ext[3 * k + d] = PetscMax(bs->ext[3 * k + d], PetscAbsReal(xs[k][3 * j + d]));
      bs->xoff[k]   = bs->nsurf_total;
      bs->nsurf_total += bs->nsurf[k];
    }
    bs->xoff[bs->n] = bs->nsurf_total;
    PetscCall(PetscMalloc1(3 * bs->nsurf_total, &bs->xb));
    for (PetscInt k = 0; k < bs->n; k++) {
      PetscCall(PetscArraycpy(bs->xb + 3 * bs->xoff[k], xs[k], 3 * bs->nsurf[k]));
      PetscCall(PetscFree(xs[k]));
    }
    PetscCall(PetscFree(xs));
  }
  (void)comm;
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodiesFreeSamples(SphBodies *bs)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(bs->xb));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodiesView(const SphBodies *bs, PetscViewer v)
{
  PetscFunctionBeginUser;
  if (!bs->n) PetscFunctionReturn(0);
  PetscCall(PetscViewerASCIIPrintf(v, "Rigid bodies: %" PetscInt_FMT ", %" PetscInt_FMT " surface particles at spacing %g m\n", bs->n, bs->nsurf_total, (double)bs->spacing));
  for (PetscInt k = 0; k < bs->n; k++) {
    PetscCall(PetscViewerASCIIPrintf(v, "  body %" PetscInt_FMT ": %" PetscInt_FMT " surface particles, bounding radius %g m\n", k, bs->nsurf[k], (double)bs->rbound[k]));
    PetscCall(PetscViewerASCIIPushTab(v));
    PetscCall(SphBodyView(&bs->b[k], v));
    PetscCall(PetscViewerASCIIPopTab(v));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodiesDestroy(SphBodies *bs)
{
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < bs->n; k++) PetscCall(SphBodyDestroy(&bs->b[k]));
  PetscCall(PetscFree(bs->b));
  PetscCall(PetscFree4(bs->rbound, bs->ext, bs->nsurf, bs->xoff));
  PetscCall(PetscFree6(bs->Ff, bs->Tf, bs->Fc, bs->Tc, bs->F, bs->T));
  PetscCall(PetscFree(bs->xb));
  bs->n = 0;
  PetscFunctionReturn(0);
}

/* ---- signed distance ------------------------------------------------------------------------ */

static inline PetscReal Dot3(const PetscReal a[3], const PetscReal b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Squared distance from p to triangle abc (closest point by Voronoi regions, Ericson 5.1.5). */
static PetscReal TriangleDistance2(const PetscReal p[3], const PetscReal *a, const PetscReal *b, const PetscReal *c)
{
  PetscReal ab[3], ac[3], ap[3], bp[3], cp[3], q[3], d;
  for (int i = 0; i < 3; i++) { ab[i] = b[i] - a[i]; ac[i] = c[i] - a[i]; ap[i] = p[i] - a[i]; bp[i] = p[i] - b[i]; cp[i] = p[i] - c[i]; }
  const PetscReal d1 = Dot3(ab, ap), d2 = Dot3(ac, ap), d3 = Dot3(ab, bp), d4 = Dot3(ac, bp), d5 = Dot3(ab, cp), d6 = Dot3(ac, cp);
  if (d1 <= 0 && d2 <= 0) { for (int i = 0; i < 3; i++) q[i] = a[i]; }
  else if (d3 >= 0 && d4 <= d3) { for (int i = 0; i < 3; i++) q[i] = b[i]; }
  else if (d6 >= 0 && d5 <= d6) { for (int i = 0; i < 3; i++) q[i] = c[i]; }
  else {
    const PetscReal vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) { const PetscReal t = d1 / (d1 - d3); for (int i = 0; i < 3; i++) q[i] = a[i] + t * ab[i]; }
    else if (vb <= 0 && d2 >= 0 && d6 <= 0) { const PetscReal t = d2 / (d2 - d6); for (int i = 0; i < 3; i++) q[i] = a[i] + t * ac[i]; }
    else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) { const PetscReal t = (d4 - d3) / ((d4 - d3) + (d5 - d6)); for (int i = 0; i < 3; i++) q[i] = b[i] + t * (c[i] - b[i]); }
    else {
      const PetscReal den = 1.0 / (va + vb + vc), v = vb * den, w = vc * den;
      for (int i = 0; i < 3; i++) q[i] = a[i] + v * ab[i] + w * ac[i];
    }
  }
  d = 0;
  for (int i = 0; i < 3; i++) d += (p[i] - q[i]) * (p[i] - q[i]);
  return d;
}

/* Solid angle of triangle abc seen from p (Van Oosterom and Strackee): the winding number of a
   closed outward mesh is sum / (4 pi), 1 inside and 0 outside, robust to a ray grazing an edge. */
static PetscReal SolidAngle(const PetscReal p[3], const PetscReal *a, const PetscReal *b, const PetscReal *c)
{
  PetscReal r1[3], r2[3], r3[3], x[3];
  for (int i = 0; i < 3; i++) { r1[i] = a[i] - p[i]; r2[i] = b[i] - p[i]; r3[i] = c[i] - p[i]; }
  const PetscReal l1 = PetscSqrtReal(Dot3(r1, r1)), l2 = PetscSqrtReal(Dot3(r2, r2)), l3 = PetscSqrtReal(Dot3(r3, r3));
  x[0] = r2[1] * r3[2] - r2[2] * r3[1];
  x[1] = r2[2] * r3[0] - r2[0] * r3[2];
  x[2] = r2[0] * r3[1] - r2[1] * r3[0];
  const PetscReal num = Dot3(r1, x), den = l1 * l2 * l3 + Dot3(r1, r2) * l3 + Dot3(r1, r3) * l2 + Dot3(r2, r3) * l1;
  return 2.0 * PetscAtan2Real(num, den);
}

PetscReal SphBodySignedDistance(const SphBody *b, const PetscReal xw[3])
{
  PetscReal p[3];
  SphBodyToBody(b, xw, p);
  switch (b->shape) {
  case SPH_BODY_SPHERE: return PetscSqrtReal(Dot3(p, p)) - b->radius;
  case SPH_BODY_BOX: {
    PetscReal q[3], out = 0, in = -PETSC_MAX_REAL;
    for (int d = 0; d < 3; d++) {
      q[d] = PetscAbsReal(p[d]) - 0.5 * b->size[d];
      out += q[d] > 0 ? q[d] * q[d] : 0;
      in = PetscMax(in, q[d]);
    }
    return PetscSqrtReal(out) + PetscMin(in, 0.0);
  }
  case SPH_BODY_CYLINDER: {
    const PetscReal d0 = PetscSqrtReal(p[0] * p[0] + p[1] * p[1]) - b->radius, d1 = PetscAbsReal(p[2]) - 0.5 * b->length;
    const PetscReal o0 = PetscMax(d0, 0.0), o1 = PetscMax(d1, 0.0);
    return PetscMin(PetscMax(d0, d1), 0.0) + PetscSqrtReal(o0 * o0 + o1 * o1);
  }
  case SPH_BODY_MESH: {
    PetscReal d2 = PETSC_MAX_REAL, omega = 0;
    for (PetscInt t = 0; t < b->ntri; t++) {
      const PetscReal *T = &b->tri[9 * t];
      d2 = PetscMin(d2, TriangleDistance2(p, T, T + 3, T + 6));
      omega += SolidAngle(p, T, T + 3, T + 6);
    }
    return (omega > 2.0 * PETSC_PI ? -1.0 : 1.0) * PetscSqrtReal(d2);
  }
  }
  return PETSC_MAX_REAL;
}

PetscBool SphBodiesExclude(const SphBodies *bs, const PetscReal x[3], PetscReal margin)
{
  for (PetscInt k = 0; k < bs->n; k++) {
    const SphBody  *b = &bs->b[k];
    const PetscReal r[3] = {x[0] - b->x[0], x[1] - b->x[1], x[2] - b->x[2]}, R = bs->rbound[k] + margin;
    if (Dot3(r, r) > R * R) continue; /* cheap reject before the shape's distance */
    if (SphBodySignedDistance(b, x) < margin) return PETSC_TRUE;
  }
  return PETSC_FALSE;
}

PetscErrorCode SphBodiesPlaceParticles(const SphBodies *bs, SphFields *f)
{
  PetscFunctionBeginUser;
  if (!bs->n) PetscFunctionReturn(0);
  for (PetscInt i = 0; i < f->n; i++) {
    const PetscInt k = f->body[i];
    if (k < 0) continue;
    SphBodyToWorld(&bs->b[k], &f->xb[3 * i], &f->x[3 * i]);
    SphBodyPointVelocity(&bs->b[k], &f->x[3 * i], &f->v[3 * i]);
  }
  PetscFunctionReturn(0);
}
