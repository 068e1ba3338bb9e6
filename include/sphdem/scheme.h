/* The numerical scheme: the set of numerics choices (boundary rules, density diffusion, artificial
   viscosity, XSPH, particle shifting) that a run uses unless an option of its own says otherwise.
   -sph_scheme default is the solver's own, the same for every scene; -sph_scheme paper is
   equations 1-7 of Qiu et al. (2017) with their dynamic boundary, for comparing with the paper.
   Each module (fluid, boundary, shifting) takes its defaults from the scheme in its
   SetFromOptions; the scheme knows no module's internals. */
#ifndef SPHDEM_SCHEME_H
#define SPHDEM_SCHEME_H
#include <petscsys.h>
#include <petscviewer.h>

typedef enum { SPH_SCHEME_DEFAULT = 0, SPH_SCHEME_PAPER = 1 } SphSchemeType;
PETSC_EXTERN const char *const SphSchemeTypes[];

typedef enum { SPH_DIFFUSION_NONE = 0, SPH_DIFFUSION_MOLTENI = 1, SPH_DIFFUSION_FOURTAKAS = 2 } SphDiffusionType;
PETSC_EXTERN const char *const SphDiffusionTypes[];

typedef struct {
  SphSchemeType    type;
  const char      *walls, *bodies; /* boundary rules (-sph_boundary_walls, -sph_boundary_bodies) */
  SphDiffusionType dd;             /* -sph_density_diffusion */
  PetscReal        delta;          /* -sph_delta */
  PetscReal        alpha;          /* -sph_visc_alpha */
  PetscReal        eps;            /* -sph_xsph_eps */
  PetscBool        shifting;       /* -sph_shifting */
} SphScheme;

/* -sph_scheme: fills the scheme's choices; read before the modules' own options. */
PETSC_EXTERN PetscErrorCode SphSchemeSetFromOptions(SphScheme *, MPI_Comm);
/* The scheme's name and which of its choices the run's own options changed. */
PETSC_EXTERN PetscErrorCode SphSchemeView(const SphScheme *, PetscViewer);
#endif
