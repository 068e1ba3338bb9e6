#include <sphdem/bodies.h>
#include <sphdem/vec3.h>
#include <sphdem/bodysurface.h>
#include <sphdem/bodyshape.h>
#include <sphdem/log.h>
#include <sphdem/options.h>

#define SPH_MAX_BODIES 100000

const char *const SphBodyFluidBoundaries[] = {"layers", "shell", "SphBodyFluidBoundary", "SPH_BODY_FLUID_", NULL};

PetscErrorCode SphBodiesSetFromOptions(SphBodies *bs, MPI_Comm comm)
{
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(bs, sizeof(*bs)));
  bs->spacing     = -1;
  bs->mass_factor = -1; /* calibrated at set-up */
  PetscOptionsBegin(comm, NULL, "Rigid bodies", NULL);
  PetscCall(SphOptionsInt("-body_count", "Number of rigid bodies, configured by -body0_*, -body1_*, ... [-]", "SphBodiesSetFromOptions", bs->n, &bs->n, NULL));
  PetscCall(SphOptionsReal("-body_out_interval", "Simulated time between rows of bodies.csv [s] (0: every step)", "SphBodiesSetFromOptions", bs->out_interval, &bs->out_interval, NULL));
  PetscCall(SphOptionsReal("-body_particle_spacing", "Spacing of the surface particles of the bodies [m] (default dp/2, as in the paper)", "SphBodiesSetFromOptions", bs->spacing, &bs->spacing, &set));
  PetscCall(PetscOptionsEnum("-body_fluid_boundary", "What the water sees of a body: layers (boundary layers at dp inside the surface, as the tank walls) or shell (the surface particles, the paper's single layer)", "SphBodiesSetFromOptions",
                             SphBodyFluidBoundaries, (PetscEnum)bs->fluid_boundary, (PetscEnum *)&bs->fluid_boundary, NULL));
  PetscCall(SphOptionsReal("-body_particle_mass", "With -body_fluid_boundary shell: mass of a surface particle over rho0 dp^3 [-] (default: calibrated so that a flat face feels the water's pressure)", "SphBodiesSetFromOptions", bs->mass_factor,
                           &bs->mass_factor, NULL));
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

/* Lattice points, particles and their coordinates are indexed by PetscInt: a body may hold at most
   this many of each (3 coordinates per point must still be indexable). */
#define SPH_BODY_MAX_POINTS (PETSC_MAX_INT / 3)

/* Body-frame points of body k's boundary layers: the shape's own lattice where it has one (a box:
   the first layer dp/2 under each face, as the tank walls under theirs), else a lattice of spacing
   dp about the centre of mass over the shape's bounding box, the points between dp/4 and `layers`
   dp deep. *vol: the lattice cell volume. The lattice is sized in 64 bits first: a body too large
   for dp is refused before anything is allocated. */
static PetscErrorCode FillSample(const SphBody *b, PetscInt k, PetscReal dp, PetscInt layers, MPI_Comm comm, PetscInt *n, PetscReal **xb, PetscReal *vol)
{
  PetscReal    lo[3], hi[3], ext[3], o[3], total = 1;
  PetscInt     N[3];
  SphPointList p = {0, 0, NULL};

  PetscFunctionBeginUser;
  b->ops->Bounds(b, lo, hi);
  for (int d = 0; d < 3; d++) {
    ext[d] = PetscMax(PetscAbsReal(lo[d]), PetscAbsReal(hi[d]));
    total *= 2 * PetscCeilReal(ext[d] / dp);
  }
  PetscCheck(total <= SPH_BODY_MAX_POINTS, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "body %" PetscInt_FMT " needs a lattice of %.4g points at dp = %g m for its boundary layers (its bounding box is %g x %g x %g m), more than the %d a body can hold: use a larger -dp or a smaller body", k, (double)total, (double)dp,
             (double)(hi[0] - lo[0]), (double)(hi[1] - lo[1]), (double)(hi[2] - lo[2]), SPH_BODY_MAX_POINTS);
  if (b->ops->Fill) {
    PetscCall(b->ops->Fill(b, dp, layers, n, xb, vol));
    PetscFunctionReturn(0);
  }
  for (int d = 0; d < 3; d++) {
    N[d] = 2 * (PetscInt)PetscCeilReal(ext[d] / dp);
    o[d] = -0.5 * N[d] * dp;
  }
  /* a growing list: only the layers under the surface are kept, far fewer than the lattice */
  for (PetscInt k = 0; k < N[2]; k++)
    for (PetscInt j = 0; j < N[1]; j++)
      for (PetscInt i = 0; i < N[0]; i++) {
        const PetscReal q[3]  = {o[0] + (i + 0.5) * dp, o[1] + (j + 0.5) * dp, o[2] + (k + 0.5) * dp};
        const PetscReal depth = -SphBodySignedDistanceBody(b, q);
        if (depth < 0.25 * dp || depth > layers * dp) continue;
        PetscCall(SphPointListPush(&p, q[0], q[1], q[2]));
      }
  *n   = p.n;
  *xb  = p.x;
  *vol = dp * dp * dp;
  if (!*xb) PetscCall(PetscMalloc1(3, xb)); /* a body thinner than a layer: none, but a buffer to free */
  PetscFunctionReturn(0);
}

/* Refuse a body whose surface sample cannot be stored: the sample's size is about the bounding box's
   area over spacing^2 (an upper estimate), known before any point is made. */
static PetscErrorCode CheckSurfaceSize(const SphBody *b, PetscInt k, PetscReal s, MPI_Comm comm)
{
  PetscReal lo[3], hi[3], e[3], area;

  PetscFunctionBeginUser;
  b->ops->Bounds(b, lo, hi);
  for (int d = 0; d < 3; d++) e[d] = hi[d] - lo[d];
  area = 2 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]);
  PetscCheck(area / (s * s) <= SPH_BODY_MAX_POINTS, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "body %" PetscInt_FMT " needs about %.4g surface particles at spacing %g m (its bounding box is %g x %g x %g m), more than the %d a body can hold: use a larger -body_particle_spacing or -dp, or a smaller body", k,
             (double)(area / (s * s)), (double)s, (double)e[0], (double)e[1], (double)e[2], SPH_BODY_MAX_POINTS);
  PetscFunctionReturn(0);
}

/* Deepest point of a's surface sample inside b, at the bodies' start [m] (0 if none). */
static PetscReal StartDepth(const SphBodies *bs, PetscInt a, PetscInt b)
{
  const SphBody *A = &bs->b[a], *B = &bs->b[b];
  PetscReal      depth = 0;
  for (PetscInt j = bs->xoff[a]; j < bs->xoff[a + 1]; j++) {
    PetscReal x[3], r[3];
    SphBodyToWorld(A, &bs->xb[3 * j], x);
    for (int d = 0; d < 3; d++) r[d] = x[d] - B->x[d];
    if (SphDot3(r, r) > bs->rbound[b] * bs->rbound[b]) continue; /* outside b's bounding sphere */
    depth = PetscMax(depth, -SphBodySignedDistance(B, x));
  }
  return depth;
}

/* Two bodies placed inside each other would start with a contact force of kn times the overlap and
   fly apart: refused, unless they merely touch (flush faces: within half a surface spacing, the
   sample's own resolution). Bodies are replicated, so every rank finds the same. */
static PetscErrorCode CheckStartOverlap(const SphBodies *bs, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  for (PetscInt a = 0; a < bs->n; a++)
    for (PetscInt b = a + 1; b < bs->n; b++) {
      PetscReal r[3], depth;
      for (int d = 0; d < 3; d++) r[d] = bs->b[a].x[d] - bs->b[b].x[d];
      if (SphDot3(r, r) >= PetscSqr(bs->rbound[a] + bs->rbound[b])) continue;
      depth = PetscMax(StartDepth(bs, a, b), StartDepth(bs, b, a));
      PetscCheck(depth <= 0.5 * bs->spacing, comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "bodies %" PetscInt_FMT " and %" PetscInt_FMT " overlap by %g m at the start (more than half the surface spacing %g m): place them apart or touching (-body%" PetscInt_FMT "_position, -body%" PetscInt_FMT "_position)", a, b,
                 (double)depth, (double)bs->spacing, a, b);
    }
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
      PetscCall(FillSample(&bs->b[k], k, dp, layers, comm, &bs->nfill[k], &xs[k], &vol));
      PetscCheck((PetscInt64)bs->nfill_total + bs->nfill[k] <= SPH_BODY_MAX_POINTS, comm, PETSC_ERR_ARG_OUTOFRANGE, "bodies 0 to %" PetscInt_FMT " need %lld boundary particles, more than the %d the bodies can hold: use a larger -dp", k,
                 (long long)((PetscInt64)bs->nfill_total + bs->nfill[k]), SPH_BODY_MAX_POINTS);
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
      PetscCall(CheckSurfaceSize(&bs->b[k], k, bs->spacing, comm));
      PetscCall(SphBodySurfaceSample(&bs->b[k], bs->spacing, &bs->nsurf[k], &xs[k]));
      PetscCheck((PetscInt64)bs->nsurf_total + bs->nsurf[k] <= SPH_BODY_MAX_POINTS, comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "bodies 0 to %" PetscInt_FMT " need %lld surface particles, more than the %d the bodies can hold: use a larger -body_particle_spacing", k, (long long)((PetscInt64)bs->nsurf_total + bs->nsurf[k]), SPH_BODY_MAX_POINTS);
      bs->rbound[k] = SphBodySurfaceBoundingRadius(bs->nsurf[k], xs[k]);
      for (PetscInt j = 0; j < bs->nsurf[k]; j++)
        for (int d = 0; d < 3; d++) bs->ext[3 * k + d] = PetscMax(bs->ext[3 * k + d], PetscAbsReal(xs[k][3 * j + d]));
      bs->xoff[k] = bs->nsurf_total;
      bs->nsurf_total += bs->nsurf[k];
    }
    bs->xoff[bs->n] = bs->nsurf_total;
    /* mesh bodies: a distance grid at half the surface spacing, reaching the water-body repulsion's
       range (dp/2) and a spacing beyond the surface */
    PetscCall(PetscCalloc1(bs->n, &bs->dist));
    for (PetscInt k = 0; k < bs->n; k++) PetscCall(SphDistanceGridBuild(&bs->b[k], 0.5 * bs->spacing, 0.5 * dp + bs->spacing, SPH_DISTANCE_GRID_MAX_NODES, &bs->dist[k], &bs->dist_grew));
    PetscCall(PetscMalloc1(3 * bs->nsurf_total, &bs->xb));
    for (PetscInt k = 0; k < bs->n; k++) {
      PetscCall(PetscArraycpy(bs->xb + 3 * bs->xoff[k], xs[k], 3 * bs->nsurf[k]));
      PetscCall(PetscFree(xs[k]));
    }
    PetscCall(PetscFree(xs));
  }
  PetscCall(CheckStartOverlap(bs, comm));
  PetscFunctionReturn(0);
}

/* The surface particle mass for which a flat face of surface particles (spacing s) in water at rest
   at pressure p feels exactly p per unit area from the fluid lattice (spacing dp, first layer dp/2
   away): eq. 10 on one layer sums m_s m_a (p_s/rho^2 + p_a/rho^2) grad W over the fluid side, which
   with the fluid particle's mass overstates the pressure force about fivefold (Wendland, h = 1.2
   sqrt(3) dp). Averaged over the four positions of a surface particle in a lattice cell. */
PetscReal SphBodiesSurfaceMassFactor(const SphKernel *k, SphKernelType type, PetscReal dp, PetscReal s)
{
  const PetscInt  nr        = (PetscInt)PetscCeilReal(k->support / dp) + 1;
  const PetscReal off[4][2] = {{0, 0}, {0.5, 0}, {0, 0.5}, {0.5, 0.5}};
  PetscReal       sum       = 0;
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
    if (bs->dist && bs->dist[k].phi)
      PetscCall(PetscViewerASCIIPrintf(v, "    signed-distance grid %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " at %g m (%g MB)%s\n", bs->dist[k].n[0], bs->dist[k].n[1], bs->dist[k].n[2], (double)bs->dist[k].h,
                                       (double)(bs->dist[k].n[0] * bs->dist[k].n[1] * bs->dist[k].n[2] * sizeof(PetscReal)) / 1048576.0, bs->dist_grew ? ", coarser than half the surface spacing to fit the node limit" : ""));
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
  if (bs->dist)
    for (PetscInt k = 0; k < bs->n; k++) PetscCall(SphDistanceGridDestroy(&bs->dist[k]));
  PetscCall(PetscFree(bs->dist));
  PetscCall(PetscFree(bs->b));
  PetscCall(PetscFree4(bs->rbound, bs->ext, bs->nsurf, bs->xoff));
  PetscCall(PetscFree6(bs->Ff, bs->Tf, bs->Fc, bs->Tc, bs->F, bs->T));
  PetscCall(PetscFree(bs->xb));
  PetscCall(PetscFree(bs->xfill));
  PetscCall(PetscFree3(bs->nfill, bs->foff, bs->mfill));
  bs->n = 0;
  PetscFunctionReturn(0);
}

PetscBool SphBodiesExclude(const SphBodies *bs, const PetscReal x[3], PetscReal margin)
{
  for (PetscInt k = 0; k < bs->n; k++) {
    const SphBody  *b    = &bs->b[k];
    const PetscReal r[3] = {x[0] - b->x[0], x[1] - b->x[1], x[2] - b->x[2]}, R = bs->rbound[k] + margin;
    if (SphDot3(r, r) > R * R) continue; /* cheap reject before the shape's distance */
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
