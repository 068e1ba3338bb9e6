/* Particle shifting (shifting.h). */
#include <sphdem/shifting.h>
#include <sphdem/log.h>

PetscErrorCode SphShiftingSetFromOptions(SphShifting *sh, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(sh, sizeof(*sh)));
  sh->comm    = comm;
  sh->coef    = 2.0;  /* Skillen et al. 2013 */
  sh->surface = 2.75; /* 3D; 1.5 in 2D (Lind et al. 2012) */
  PetscOptionsBegin(comm, NULL, "Particle shifting options", NULL);
  PetscCall(PetscOptionsBool("-sph_shifting", "Particle shifting (Lind et al. 2012): each step the water moves down its concentration gradient, along the free surface where it has one", "SphShiftingSetFromOptions", sh->on, &sh->on, NULL));
  PetscCall(PetscOptionsReal("-sph_shifting_coef", "Shifting coefficient A of dr = -A h |v| dt grad C [-]", "SphShiftingSetFromOptions", sh->coef, &sh->coef, NULL));
  PetscCall(PetscOptionsReal("-sph_shifting_surface", "Divergence of position below which a water particle is at the free surface (3 inside the water) [-]", "SphShiftingSetFromOptions", sh->surface, &sh->surface, NULL));
  PetscOptionsEnd();
  PetscCheck(sh->coef >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_shifting_coef %g: expected a coefficient >= 0", (double)sh->coef);
  PetscCheck(sh->surface >= 0 && sh->surface <= 3, comm, PETSC_ERR_ARG_OUTOFRANGE, "-sph_shifting_surface %g: expected a divergence of position in [0, 3]", (double)sh->surface);
  PetscFunctionReturn(0);
}

PetscErrorCode SphShiftingSetUp(SphShifting *sh, const SphFluid *fl)
{
  PetscFunctionBeginUser;
  sh->active = (PetscBool)(sh->on && fl->active);
  sh->kernel = fl->kernel;
  sh->ktype  = fl->ktype;
  sh->h      = fl->h;
  PetscFunctionReturn(0);
}

PetscErrorCode SphShiftingView(SphShifting *sh, PetscViewer v)
{
  PetscFunctionBeginUser;
  if (sh->active) PetscCall(PetscViewerASCIIPrintf(v, "Shifting: dr = -%g h |v| dt grad C, tangential where div r < %g (free surface)\n", (double)sh->coef, (double)sh->surface));
  else PetscCall(PetscViewerASCIIPrintf(v, "Shifting: none\n"));
  PetscFunctionReturn(0);
}

PetscErrorCode SphShiftingDestroy(SphShifting *sh)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(sh->dr, sh->div));
  sh->cap = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphShiftingCompute(SphShifting *sh, const SphGrid *g, const SphPairSet set[2], const SphFields *f, PetscReal dt)
{
  const SphKernel    *K  = &sh->kernel;
  const SphKernelType kt = sh->ktype;
  const PetscReal     s2 = K->support * K->support, Ahdt = sh->coef * sh->h * dt, divs = sh->surface;
  PetscLogDouble      npairs = 0;
  PetscInt            nsurf  = 0;

  PetscFunctionBeginUser;
  if (!sh->active) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_Shifting, 0, 0, 0, 0));
  if (f->n > sh->cap) {
    PetscCall(PetscFree2(sh->dr, sh->div));
    sh->cap = f->n + f->n / 50 + 64;
    PetscCall(PetscMalloc2(3 * sh->cap, &sh->dr, sh->cap, &sh->div));
  }
  PetscCall(PetscArrayzero(sh->dr, 3 * f->n));
  for (PetscInt i = 0; i < f->n; i++) sh->div[i] = 3;
  for (PetscInt a = 0; a < g->nactive_owned; a++) {
    const PetscInt c = g->active[a], i0 = g->start[c], i1 = i0 + g->count[c];
    for (PetscInt i = i0; i < i1 && f->kind[i] == SPH_KIND_FLUID; i++) { /* the fluid comes first in a cell */
      const PetscReal *xi = &f->x[3 * i], *vi = &f->v[3 * i];
      PetscReal        gc[3] = {0, 0, 0}, div = 0;
      for (int n = 0; n < 27; n++) {
        PetscInt          j0, j1;
        const SphPairSet *B = &set[SphGridNeighbour(g, c, n, &j0, &j1)];
        for (PetscInt j = j0; j < j1; j++) {
          const PetscReal r[3] = {xi[0] - B->x[3 * j], xi[1] - B->x[3 * j + 1], xi[2] - B->x[3 * j + 2]};
          const PetscReal r2   = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
          if (r2 >= s2 || r2 == 0 || B->kind[j] == SPH_KIND_SURFACE) continue;             /* i itself; a body's surface spheres are not SPH particles */
          const PetscReal VF = B->m[j] / B->rho[j] * SphKernelF(K, kt, PetscSqrtReal(r2)); /* V_j (1/r) dW/dr: grad_i W_ij = F r */
          gc[0] += VF * r[0];
          gc[1] += VF * r[1];
          gc[2] += VF * r[2];
          div -= VF * r2;
          npairs++;
        }
      }
      {
        const PetscReal s    = Ahdt * PetscSqrtReal(vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
        PetscReal       d[3] = {-s * gc[0], -s * gc[1], -s * gc[2]};
        if (div < divs) {
          /* at the free surface: along it only */
          const PetscReal g2 = gc[0] * gc[0] + gc[1] * gc[1] + gc[2] * gc[2];
          if (g2 > 0) {
            const PetscReal dn = (d[0] * gc[0] + d[1] * gc[1] + d[2] * gc[2]) / g2;
            for (int k = 0; k < 3; k++) d[k] -= dn * gc[k];
          }
          nsurf++;
        }
        for (int k = 0; k < 3; k++) sh->dr[3 * i + k] = d[k];
        sh->div[i] = div;
      }
    }
  }
  sh->nsurf = nsurf;
  PetscCall(PetscLogFlops(14.0 * npairs));
  PetscCall(PetscLogEventEnd(SPH_Shifting, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
