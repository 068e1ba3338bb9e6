#ifndef SPHDEM_OPTIONS_H
#define SPHDEM_OPTIONS_H
/* Checks on option values that PETSc's own parsers report without the option's name. */
#include <petscsys.h>

/* A boolean option's value, if given, must be one PETSc reads as a logical (true/false, yes/no,
   on/off, 1/0, any case; no value means true): else an error naming the option, on every rank of
   comm (every rank holds the same options). PETSc's PetscOptionsBool would say only "Unknown logical
   value". Call it before PetscOptionsBool in a *SetFromOptions. */
PETSC_EXTERN PetscErrorCode SphOptionsCheckBool(MPI_Comm comm, const char name[]);
#endif
