/* Unit test of the equation of state and the hydrostatic start (include/sphdem/fluid.h, src/fluid.c),
   1 rank. With SphFluidSetFromOptions + SphFluidSetUp(dp, H, g, PETSC_TRUE), defaults rho0 = 1000, gamma = 7:
   - c0 = c0_factor * 2 sqrt(g H) = 10 * 2 sqrt(g H) and B = c0^2 rho0 / gamma;
   - Tait (eq. 6): p(rho0) = 0 and p(rho) = B ((rho/rho0)^7 - 1) against pow() within 1e-12 relative;
   - hydrostatic (eq. 16): p(rho_h(d)) = rho0 g d within 1e-9 relative for d in (0, 0.5] m, and
     rho_h(d) = rho0 for d <= 0;
   the same with gamma = 1.4 (the generic pow() branch of SphFluidPressure) and an explicit -sph_c0. */
#include <sphdem/fluid.h>
#include <sphdem/log.h>
#include <math.h>

static PetscErrorCode Check(const char *what, PetscReal c0_expect)
{
  SphFluid        fl;
  const PetscReal g[3] = {0, 0, -9.81}, H = 0.5, dp = 0.01;
  PetscReal       c0, B, maxp = 0, maxh = 0, p0;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&fl, sizeof(fl)));
  {
    SphScheme sc;
    PetscCall(SphSchemeSetFromOptions(&sc, PETSC_COMM_WORLD));
    PetscCall(SphFluidSetFromOptions(&fl, &sc, PETSC_COMM_WORLD));
  }
  PetscCall(SphFluidSetUp(&fl, dp, H, g, PETSC_TRUE));
  c0 = c0_expect > 0 ? c0_expect : 10.0 * 2.0 * sqrt(9.81 * H);
  B  = c0 * c0 * fl.rho0 / fl.gamma;
  PetscCheck(PetscAbsReal(fl.c0 - c0) <= 1e-14 * c0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: c0 = %.15g m/s, expected %.15g (10 * 2 sqrt(g H), H = %g m, or -sph_c0) within 1e-14 relative", what, (double)fl.c0, (double)c0, (double)H);
  PetscCheck(PetscAbsReal(fl.B - B) <= 1e-14 * B, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: B = %.15g Pa, expected c0^2 rho0 / gamma = %.15g within 1e-14 relative", what, (double)fl.B, (double)B);
  PetscCheck(PetscAbsReal(fl.h - 1.2 * sqrt(3.0) * dp) <= 1e-14 * fl.h && fl.kernel.h == fl.h, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: h = %g (kernel %g), expected 1.2 sqrt(3) dp = %g", what, (double)fl.h, (double)fl.kernel.h, 1.2 * sqrt(3.0) * dp);
  p0 = SphFluidPressure(&fl, fl.rho0);
  PetscCheck(p0 == 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: p(rho0) = %g Pa, expected 0", what, (double)p0);
  /* Tait against pow() over rho/rho0 in [0.9, 1.1]; the error is relative to B, the scale of p */
  for (PetscInt i = 0; i <= 200; i++) {
    const PetscReal rho = fl.rho0 * (0.9 + 0.001 * i), ref = B * (pow(rho / fl.rho0, fl.gamma) - 1.0);
    const PetscReal p = SphFluidPressure(&fl, rho), err = PetscAbsReal(p - ref) / PetscMax(PetscAbsReal(ref), 1e-300);
    if (i == 100) continue; /* rho0: p = 0 exactly, checked above */
    PetscCheck(err <= 1e-12, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: p(%.4f) = %.15g Pa, B((rho/rho0)^gamma - 1) = %.15g: relative error %.3e > 1e-12", what, (double)rho, (double)p, (double)ref, (double)err);
    maxp = PetscMax(maxp, err);
  }
  /* hydrostatic density: the pressure it gives is rho0 g d */
  for (PetscInt i = 1; i <= 100; i++) {
    const PetscReal d = 0.005 * i, rho = SphFluidHydrostaticDensity(&fl, d), p = SphFluidPressure(&fl, rho), ref = fl.rho0 * 9.81 * d;
    const PetscReal err = PetscAbsReal(p - ref) / ref;
    PetscCheck(rho > fl.rho0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: rho_h(%g m) = %.15g is not above rho0", what, (double)d, (double)rho);
    PetscCheck(err <= 1e-9, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: p(rho_h(%g m)) = %.12g Pa, expected rho0 g d = %.12g: relative error %.3e > 1e-9", what, (double)d, (double)p, (double)ref, (double)err);
    maxh = PetscMax(maxh, err);
  }
  for (PetscInt i = 0; i < 4; i++) {
    const PetscReal d = -0.1 * i, rho = SphFluidHydrostaticDensity(&fl, d);
    PetscCheck(rho == fl.rho0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: rho_h(%g m) = %.15g, expected rho0 = %g above the surface", what, (double)d, (double)rho, (double)fl.rho0);
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  %s: gamma %g, c0 = %.6f m/s, B = %.6g Pa; Tait vs pow max rel. error %.2e; p(rho_h(d)) vs rho0 g d max rel. error %.2e for d in (0, 0.5] m; rho_h = rho0 for d <= 0\n", what, (double)fl.gamma,
                        (double)fl.c0, (double)fl.B, (double)maxp, (double)maxh));
  PetscCall(SphFluidDestroy(&fl));
  PetscFunctionReturn(0);
}

/* No depth and no gravity: the sound speed cannot be derived and SphFluidSetUp must say so. */
static PetscErrorCode CheckNoSoundSpeed(void)
{
  SphFluid        fl;
  const PetscReal g[3] = {0, 0, 0};
  PetscErrorCode  ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&fl, sizeof(fl)));
  {
    SphScheme sc;
    PetscCall(SphSchemeSetFromOptions(&sc, PETSC_COMM_WORLD));
    PetscCall(SphFluidSetFromOptions(&fl, &sc, PETSC_COMM_WORLD));
  }
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = SphFluidSetUp(&fl, 0.01, 0.0, g, PETSC_TRUE);
  PetscCall(PetscPopErrorHandler());
  PetscCheck(ierr, PETSC_COMM_SELF, PETSC_ERR_PLIB, "SphFluidSetUp derived a sound speed c0 = %g without depth or gravity", (double)fl.c0);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, NULL, "Unit test of the Tait EOS and the hydrostatic density"));
  PetscCall(SphLogRegister());
  PetscCall(Check("defaults", -1));
  PetscCall(PetscOptionsSetValue(NULL, "-sph_gamma", "1.4"));
  PetscCall(Check("-sph_gamma 1.4", -1));
  PetscCall(PetscOptionsSetValue(NULL, "-sph_c0", "30"));
  PetscCall(Check("-sph_gamma 1.4 -sph_c0 30", 30.0));
  PetscCall(PetscOptionsClearValue(NULL, "-sph_gamma"));
  PetscCall(PetscOptionsClearValue(NULL, "-sph_c0"));
  PetscCall(CheckNoSoundSpeed());
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "test_eos: all checks passed\n"));
  PetscCall(PetscFinalize());
  return 0;
}
