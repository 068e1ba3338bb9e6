/* The numerical schemes (scheme.h). */
#include <string.h>
#include <sphdem/scheme.h>

const char *const SphSchemeTypes[]    = {"default", "paper", "SphSchemeType", "SPH_SCHEME_", NULL};
const char *const SphDiffusionTypes[] = {"none", "molteni", "fourtakas", "SphDiffusionType", "SPH_DIFFUSION_", NULL};

/* The options a scheme sets, for SphSchemeView. */
static const char *const SchemeOptions[] = {"-sph_boundary_walls", "-sph_boundary_bodies", "-sph_density_diffusion", "-sph_delta", "-sph_visc_alpha", "-sph_xsph_eps", "-sph_shifting"};

/* The schemes' choices, in the order of SphSchemeType. */
static const SphScheme Schemes[] = {
    /* English et al. 2022 walls and bodies, Fourtakas et al. 2019 diffusion, Lind et al. 2012 shifting
       (doc/equations.md; doc/validation.md for the measurements that chose them) */
    {SPH_SCHEME_DEFAULT, "mdbc", "mdbc", SPH_DIFFUSION_FOURTAKAS, 0.1, 0.03, 0.5, PETSC_TRUE},
    /* eqs. 1-7: continuity, laminar viscosity, XSPH; dynamic boundary particles (section 2.1) */
    {SPH_SCHEME_PAPER, "dynamic", "dynamic", SPH_DIFFUSION_NONE, 0.1, 0.0, 0.5, PETSC_FALSE},
};

PetscErrorCode SphSchemeSetFromOptions(SphScheme *sc, MPI_Comm comm)
{
  SphSchemeType type = SPH_SCHEME_DEFAULT;

  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Numerical scheme options", NULL);
  PetscCall(PetscOptionsEnum("-sph_scheme",
                             "Numerical scheme: default (modified dynamic boundary on walls and bodies, Fourtakas density diffusion, artificial viscosity 0.03, XSPH, particle shifting) or paper (Qiu et al. 2017, eqs. 1-7, dynamic boundary); "
                             "each of its choices can be changed by its own option",
                             "SphSchemeSetFromOptions", SphSchemeTypes, (PetscEnum)type, (PetscEnum *)&type, NULL));
  PetscOptionsEnd();
  *sc = Schemes[type];
  PetscFunctionReturn(0);
}

PetscErrorCode SphSchemeView(const SphScheme *sc, PetscViewer v)
{
  char   changed[256] = "";
  size_t len          = 0;

  PetscFunctionBeginUser;
  for (size_t k = 0; k < sizeof(SchemeOptions) / sizeof(SchemeOptions[0]); k++) {
    PetscBool set;
    PetscCall(PetscOptionsHasName(NULL, NULL, SchemeOptions[k], &set));
    if (set && len + strlen(SchemeOptions[k]) + 2 < sizeof(changed)) {
      PetscCall(PetscSNPrintf(changed + len, sizeof(changed) - len, " %s", SchemeOptions[k]));
      len += strlen(SchemeOptions[k]) + 1;
    }
  }
  PetscCall(PetscViewerASCIIPrintf(v, "Scheme: %s%s%s\n", SphSchemeTypes[sc->type], len ? ", changed by" : "", changed));
  PetscFunctionReturn(0);
}
