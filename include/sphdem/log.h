#ifndef SPHDEM_LOG_H
#define SPHDEM_LOG_H
/* Every log event of sphdem, registered in one place so that -log_view reads as a map of a step. */
#include <petscsys.h>

PETSC_EXTERN PetscClassId  SPH_CLASSID;
PETSC_EXTERN PetscLogEvent SPH_Setup;            /* scene construction, initial decomposition */
PETSC_EXTERN PetscLogEvent SPH_Partition;        /* METIS partition and relabelling */
PETSC_EXTERN PetscLogEvent SPH_Migrate;          /* cell binning, DMSwarmMigrate, removal */
PETSC_EXTERN PetscLogEvent SPH_Sort;             /* cell sort of owned particles */
PETSC_EXTERN PetscLogEvent SPH_HaloBuild;        /* ghost lists and PetscSF */
PETSC_EXTERN PetscLogEvent SPH_HaloUpdate;       /* ghost refresh each substep */
PETSC_EXTERN PetscLogEvent SPH_CellList;         /* cell lists over owned + ghost particles */
PETSC_EXTERN PetscLogEvent SPH_FluidPairs;       /* WCSPH pair sweep (eqs. 4, 5, 7, diffusion) */
PETSC_EXTERN PetscLogEvent SPH_BodyRepulsion;    /* water kept out of bodies (boundary.h) */
PETSC_EXTERN PetscLogEvent SPH_WallRepulsion;    /* water kept out of the fixed walls (boundary.h) */
PETSC_EXTERN PetscLogEvent SPH_BoundaryPressure; /* boundary pressure extrapolated from the water (boundary.h) */
PETSC_EXTERN PetscLogEvent SPH_Shifting;         /* particle shifting displacements (shifting.h) */
PETSC_EXTERN PetscLogEvent SPH_Integrate;        /* predictor and corrector updates, EOS, boundary rules */
PETSC_EXTERN PetscLogEvent SPH_TimeStep;         /* adaptive time step and its reduction */
PETSC_EXTERN PetscLogEvent SPH_Diagnostics;      /* energies, extrema, monitor line */
PETSC_EXTERN PetscLogEvent SPH_Output;           /* HDF5, XDMF and CSV output */
PETSC_EXTERN PetscLogEvent SPH_ContactLaw;       /* contact patch forces (eqs. 12-15) and their history */
PETSC_EXTERN PetscLogEvent SPH_BodyFluidForce;   /* fluid force and torque on each body (eq. 10) */
PETSC_EXTERN PetscLogEvent SPH_ContactSearch;    /* surface-sphere pairs in contact, patch sums */
PETSC_EXTERN PetscLogEvent SPH_BodyReduce;       /* the one reduction of body totals per evaluation */
PETSC_EXTERN PetscLogEvent SPH_BodyMotion;       /* Newton-Euler and placing the surface particles */
PETSC_EXTERN PetscLogEvent SPH_Probes;           /* gauges, probes and wall forces: sums, reduction, rows (probes.h) */

PETSC_EXTERN PetscErrorCode SphLogRegister(void);
#endif
