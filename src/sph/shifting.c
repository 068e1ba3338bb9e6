/* Particle shifting (shifting.h). */
#include <sphdem/shifting.h>
#include <sphdem/log.h>
#include <sphdem/options.h>

PetscErrorCode SphShiftingSetFromOptions(SphShifting *sh, const SphScheme *sc, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(sh, sizeof(*sh)));
  sh->comm    = comm;
  sh->on      = sc->shifting;
  sh->coef    = 2.0;  /* Skillen et al. 2013 */
  sh->surface = 2.75; /* 3D; 1.5 in 2D (Lind et al. 2012) */
  PetscCall(SphOptionsCheckBool(comm, "-sph_shifting"));
  PetscOptionsBegin(comm, NULL, "Particle shifting options", NULL);
  PetscCall(PetscOptionsBool("-sph_shifting", "Particle shifting (Lind et al. 2012): each step the water moves down its concentration gradient, along the free surface where it has one", "SphShiftingSetFromOptions", sh->on, &sh->on, NULL));
  PetscCall(SphOptionsReal("-sph_shifting_coef", "Shifting coefficient A of dr = -A h |v| dt grad C [-]", "SphShiftingSetFromOptions", sh->coef, &sh->coef, NULL));
  PetscCall(SphOptionsReal("-sph_shifting_surface", "Divergence of position below which a water particle is at the free surface (3 inside the water) [-]", "SphShiftingSetFromOptions", sh->surface, &sh->surface, NULL));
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

PetscErrorCode SphShiftingCompute(SphShifting *sh, const SphFields *f, const PetscReal *sums, PetscReal dt)
{
  const PetscReal Ahdt = sh->coef * sh->h * dt, divs = sh->surface;
  PetscInt        nsurf = 0;

  PetscFunctionBeginUser;
  if (!sh->active) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_Shifting, 0, 0, 0, 0));
  if (f->n > sh->cap) {
    PetscCall(PetscFree2(sh->dr, sh->div));
    sh->cap = f->n + f->n / 50 + 64;
    PetscCall(PetscMalloc2(3 * sh->cap, &sh->dr, sh->cap, &sh->div));
  }
  for (PetscInt i = 0; i < f->n; i++) {
    const PetscReal *gc = &sums[4 * i], *vi = &f->v[3 * i], div = sums[4 * i + 3];
    const PetscReal  s    = Ahdt * PetscSqrtReal(vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
    PetscReal        d[3] = {-s * gc[0], -s * gc[1], -s * gc[2]};

    if (f->kind[i] != SPH_KIND_FLUID) {
      sh->dr[3 * i] = sh->dr[3 * i + 1] = sh->dr[3 * i + 2] = 0;
      sh->div[i]                                            = 3;
      continue;
    }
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
  sh->nsurf = nsurf;
  PetscCall(PetscLogFlops(20.0 * f->n));
  PetscCall(PetscLogEventEnd(SPH_Shifting, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
