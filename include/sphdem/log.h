#ifndef SPHDEM_LOG_H
#define SPHDEM_LOG_H
/* Every log event of sphdem, registered in one place so that -log_view reads as a map of a step. */
#include <petscsys.h>

PETSC_EXTERN PetscClassId  SPH_CLASSID;
PETSC_EXTERN PetscLogEvent SPH_Setup;        /* scene construction, initial decomposition */
PETSC_EXTERN PetscLogEvent SPH_Partition;    /* METIS partition and relabelling */
PETSC_EXTERN PetscLogEvent SPH_Migrate;      /* cell binning, DMSwarmMigrate, removal */
PETSC_EXTERN PetscLogEvent SPH_Sort;         /* cell sort of owned particles */
PETSC_EXTERN PetscLogEvent SPH_HaloBuild;    /* ghost lists and PetscSF */
PETSC_EXTERN PetscLogEvent SPH_HaloUpdate;   /* ghost refresh each substep */
PETSC_EXTERN PetscLogEvent SPH_CellList;     /* cell lists over owned + ghost particles */
PETSC_EXTERN PetscLogEvent SPH_FluidPairs;   /* WCSPH pair sweep (eqs. 4, 5, 7, diffusion) */
PETSC_EXTERN PetscLogEvent SPH_Integrate;    /* predictor and corrector updates, EOS, boundary rules */
PETSC_EXTERN PetscLogEvent SPH_TimeStep;     /* adaptive time step and its reduction */
PETSC_EXTERN PetscLogEvent SPH_Diagnostics;  /* energies, extrema, monitor line */
PETSC_EXTERN PetscLogEvent SPH_Output;       /* HDF5, XDMF and CSV output */

PETSC_EXTERN PetscErrorCode SphLogRegister(void);
#endif
