#include <sphdem/bodies.h>
#include <sphdem/bodysurface.h>
#include <sphdem/log.h>

#define SPH_MAX_BODIES 100000

const char *const SphBodyFluidBoundaries[] = {"layers", "shell", "SphBodyFluidBoundary", "SPH_BODY_FLUID_", NULL};

PetscErrorCode SphBodiesSetFromOptions(SphBodies *bs, MPI_Comm comm)
{
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(bs, sizeof(*bs)));
  bs->spacing = -1;
  bs->mass_factor = -1; /* calibrated at set-up */
  PetscOptionsBegin(comm, NULL, "Rigid bodies", NULL);
  PetscCall(PetscOptionsInt("-body_count", "Number of rigid bodies, configured by -body0_*, -body1_*, ... [-]", "SphBodiesSetFromOptions", bs->n, &bs->n, NULL));
  PetscCall(PetscOptionsReal("-body_out_interval", "Simulated time between rows of bodies.csv [s] (0: every step)", "SphBodiesSetFromOptions", bs->out_interval, &bs->out_interval, NULL));
  PetscCall(PetscOptionsReal("-body_particle_spacing", "Spacing of the surface particles of the bodies [m] (default dp/2, as in the paper)", "SphBodiesSetFromOptions", bs->spacing, &bs->spacing, &set));
  PetscCall(PetscOptionsEnum("-body_fluid_boundary", "What the water sees of a body: layers (boundary layers at dp inside the surface, as the tank walls) or shell (the surface particles, the paper's single layer)", "SphBodiesSetFromOptions", SphBodyFluidBoundaries, (PetscEnum)bs->fluid_boundary, (PetscEnum *)&bs->fluid_boundary, NULL));
  PetscCall(PetscOptionsReal("-body_particle_mass", "With -body_fluid_boundary shell: mass of a surface particle over rho0 dp^3 [-] (default: calibrated so that a flat face feels the water's pressure)", "SphBodiesSetFromOptions", bs->mass_factor, &bs->mass_factor, NULL));
  PetscOptionsEnd();
  PetscCheck(bs->mass_factor == -1 || (bs->mass_factor > 0 && bs->mass_factor <= 10), comm, PETSC_ERR_ARG_OUTOFRANGE, "-body_particle_mass must be in (0, 10], got %g", (double)bs->mass_factor);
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

/* Body-frame points of body b's boundary layers: a lattice of spacing about dp inside the body, the
   points between dp/4 and `layers` dp deep (a box: its own lattice, the first layer dp/2 under each
   face, as the tank walls under theirs). *vol: the lattice cell volume. */
static PetscErrorCode FillSample(const SphBody *b, PetscReal dp, PetscInt layers, PetscInt *n, PetscReal **xb, PetscReal *vol)
{
  PetscReal h[3], lo[3], ext[3];
  PetscInt  N[3], cap, m = 0;

  PetscFunctionBeginUser;
  if (b->shape == SPH_BODY_BOX) {
    for (int d = 0; d < 3; d++) {
      N[d]  = PetscMax(1, (PetscInt)PetscFloorReal(b->size[d] / dp + 0.5));
      h[d]  = b->size[d] / N[d];
      lo[d] = -0.5 * b->size[d];
    }
  } else {
    /* a lattice about the centre of mass over the bounding box of the shape */
    PetscReal R = b->shape == SPH_BODY_SPHERE ? b->radius : 0;
    if (b->shape == SPH_BODY_CYLINDER) { ext[0] = ext[1] = b->radius; ext[2] = 0.5 * b->length; }
    else if (b->shape == SPH_BODY_SPHERE) ext[0] = ext[1] = ext[2] = R;
    else {
      ext[0] = ext[1] = ext[2] = 0;
      for (PetscInt t = 0; t < 9 * b->ntri; t += 3)
        for (int d = 0; d < 3; d++) ext[d] = PetscMax(ext[d], PetscAbsReal(b->tri[t + d]));
    }
    for (int d = 0; d < 3; d++) {
      N[d]  = 2 * (PetscInt)PetscCeilReal(ext[d] / dp);
      h[d]  = dp;
      lo[d] = -0.5 * N[d] * dp;
    }
  }
  cap = N[0] * N[1] * N[2];
  PetscCall(PetscMalloc1(3 * (size_t)cap + 3, xb));
  for (PetscInt k = 0; k < N[2]; k++)
    for (PetscInt j = 0; j < N[1]; j++)
      for (PetscInt i = 0; i < N[0]; i++) {
        const PetscReal p[3] = {lo[0] + (i + 0.5) * h[0], lo[1] + (j + 0.5) * h[1], lo[2] + (k + 0.5) * h[2]};
        PetscReal       depth;
        if (b->shape == SPH_BODY_BOX) {
          /* lattice layers counted from each face: layer l is at depth (l + 1/2) h */
          PetscInt l = PETSC_MAX_INT;
          l = PetscMin(l, PetscMin(i, N[0] - 1 - i));
          l = PetscMin(l, PetscMin(j, N[1] - 1 - j));
          l = PetscMin(l, PetscMin(k, N[2] - 1 - k));
          if (l >= layers) continue;
        } else {
          depth = -SphBodySignedDistanceBody(b, p);
          if (depth < 0.25 * dp || depth > layers * dp) continue;
        }
        for (int d = 0; d < 3; d++) (*xb)[3 * m + d] = p[d];
        m++;
      }
  *n   = m;
  *vol = h[0] * h[1] * h[2];
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodiesSetUp(SphBodies *bs, const SphFluid *fl, PetscReal dp, PetscInt layers, PetscBool has_fluid, const PetscReal g[3], MPI_Comm comm)
{
  PetscFunctionBeginUser;
  if (!bs->n) PetscFunctionReturn(0);
  bs->layers = layers;
  PetscCall(PetscCalloc3(bs->n, &bs->nfill, bs->n + 1, &bs->foff, bs->n, &bs->mfill));
  if (has_fluid && bs->fluid_boundary == SPH_BODY_FLUID_LAYERS) {
    PetscReal **xs;
    PetscCall(PetscMalloc1(bs->n, &xs));
    bs->nfill_total = 0;
    for (PetscInt k = 0; k < bs->n; k++) {
      PetscReal vol = 0;
      PetscCall(FillSample(&bs->b[k], dp, layers, &bs->nfill[k], &xs[k], &vol));
      bs->mfill[k] = fl->rho0 * vol;
      bs->foff[k]  = bs->nfill_total;
      bs->nfill_total += bs->nfill[k];
    }
    bs->foff[bs->n] = bs->nfill_total;
    PetscCall(PetscMalloc1(3 * bs->nfill_total + 3, &bs->xfill));
    for (PetscInt k = 0; k < bs->n; k++) {
      PetscCall(PetscArraycpy(bs->xfill + 3 * bs->foff[k], xs[k], 3 * bs->nfill[k]));
      PetscCall(PetscFree(xs[k]));
    }
    PetscCall(PetscFree(xs));
  }
  if (bs->spacing <= 0) bs->spacing = 0.5 * dp;
  if (bs->fluid_boundary == SPH_BODY_FLUID_LAYERS || !has_fluid) bs->mass_factor = 0; /* the surface spheres do not act on the water */
  else if (bs->mass_factor < 0) bs->mass_factor = SphBodiesSurfaceMassFactor(&fl->kernel, fl->ktype, dp, bs->spacing);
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

/* The surface particle mass for which a flat face of surface particles (spacing s) in water at rest
   at pressure p feels exactly p per unit area from the fluid lattice (spacing dp, first layer dp/2
   away): eq. 10 on one layer sums m_s m_a (p_s/rho^2 + p_a/rho^2) grad W over the fluid side, which
   with the fluid particle's mass overstates the pressure force about fivefold (Wendland, h = 1.2
   sqrt(3) dp). Averaged over the four positions of a surface particle in a lattice cell. */
PetscReal SphBodiesSurfaceMassFactor(const SphKernel *k, SphKernelType type, PetscReal dp, PetscReal s)
{
  const PetscInt  nr = (PetscInt)PetscCeilReal(k->support / dp) + 1;
  const PetscReal off[4][2] = {{0, 0}, {0.5, 0}, {0, 0.5}, {0.5, 0.5}};
  PetscReal       sum = 0;
  for (int o = 0; o < 4; o++) {
    const PetscReal x0 = off[o][0] * dp, y0 = off[o][1] * dp;
    for (PetscInt i = -nr; i <= nr; i++)
      for (PetscInt j = -nr; j <= nr; j++)
        for (PetscInt kk = 0; kk <= nr; kk++) {
          const PetscReal x = (i + 0.5) * dp - x0, y = (j + 0.5) * dp - y0, z = (kk + 0.5) * dp, r = PetscSqrtReal(x * x + y * y + z * z);
          if (r < k->support && r > 0) sum += -SphKernelF(k, type, r) * z;
        }
  }
  sum *= 0.25;
  /* force per area (f rho0 dp^3 / s^2) (2 p / rho0^2) rho0 dp^3 sum = p */
  return s * s / (2.0 * PetscPowRealInt(dp, 6) * sum);
}

PetscErrorCode SphBodiesFreeSamples(SphBodies *bs)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(bs->xb));
  PetscCall(PetscFree(bs->xfill));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodiesView(const SphBodies *bs, PetscViewer v)
{
  PetscFunctionBeginUser;
  if (!bs->n) PetscFunctionReturn(0);
  PetscCall(PetscViewerASCIIPrintf(v, "Rigid bodies: %" PetscInt_FMT ", %" PetscInt_FMT " surface spheres at spacing %g m", bs->n, bs->nsurf_total, (double)bs->spacing));
  if (bs->nfill_total) PetscCall(PetscViewerASCIIPrintf(v, "; the water sees %" PetscInt_FMT " boundary particles in %" PetscInt_FMT " layers inside the surfaces\n", bs->nfill_total, bs->layers));
  else if (bs->mass_factor > 0) PetscCall(PetscViewerASCIIPrintf(v, "; the water sees the surface particles (shell), each of mass %.4g rho0 dp^3\n", (double)bs->mass_factor));
  else PetscCall(PetscViewerASCIIPrintf(v, "\n"));
  for (PetscInt k = 0; k < bs->n; k++) {
    PetscCall(PetscViewerASCIIPrintf(v, "  body %" PetscInt_FMT ": %" PetscInt_FMT " surface spheres, %" PetscInt_FMT " boundary particles, bounding radius %g m\n", k, bs->nsurf[k], bs->nfill[k], (double)bs->rbound[k]));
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
  PetscCall(PetscFree(bs->xfill));
  PetscCall(PetscFree3(bs->nfill, bs->foff, bs->mfill));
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
  return SphBodySignedDistanceBody(b, p);
}

PetscReal SphBodySignedDistanceBody(const SphBody *b, const PetscReal p[3])
{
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
