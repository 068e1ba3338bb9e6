#ifndef SPHDEM_OPTIONS_H
#define SPHDEM_OPTIONS_H
/* Checks on option values that PETSc's own parsers report without the option's name, or accept
   when they should not (inf and nan as reals, integers that wrap past 32 bits, surplus array
   entries). */
#include <petscsys.h>

/* A boolean option's value, if given, must be one PETSc reads as a logical (true/false, yes/no,
   on/off, 1/0, any case; no value means true): else an error naming the option, on every rank of
   comm (every rank holds the same options). PETSc's PetscOptionsBool would say only "Unknown logical
   value". Call it before PetscOptionsBool in a *SetFromOptions. */
PETSC_EXTERN PetscErrorCode SphOptionsCheckBool(MPI_Comm comm, const char name[]);

/* Drop-in replacements of PetscOptionsReal, PetscOptionsInt and PetscOptionsRealArray inside a
   PetscOptionsBegin/End block (same arguments, the block's prefix and communicator): the value, if
   given, is checked before PETSc reads it, and an error names the option (with its prefix) on every
   rank. A real must be a finite number (no inf, nan or trailing text); an integer a whole number
   that fits a PetscInt (read as 64 bits, so 99999999999 is refused, not wrapped); an array at most
   *n finite numbers separated by commas (PETSc would drop the surplus silently). Each module still
   checks the ranges its quantities need. */
#define SphOptionsReal(opt, text, man, cur, value, set)    SphOptionsReal_Private(PetscOptionsObject, opt, text, man, cur, value, set)
#define SphOptionsInt(opt, text, man, cur, value, set)     SphOptionsInt_Private(PetscOptionsObject, opt, text, man, cur, value, set)
#define SphOptionsRealArray(opt, text, man, value, n, set) SphOptionsRealArray_Private(PetscOptionsObject, opt, text, man, value, n, set)
PETSC_EXTERN PetscErrorCode SphOptionsReal_Private(PetscOptionItems *, const char[], const char[], const char[], PetscReal, PetscReal *, PetscBool *);
PETSC_EXTERN PetscErrorCode SphOptionsInt_Private(PetscOptionItems *, const char[], const char[], const char[], PetscInt, PetscInt *, PetscBool *);
PETSC_EXTERN PetscErrorCode SphOptionsRealArray_Private(PetscOptionItems *, const char[], const char[], const char[], PetscReal[], PetscInt *, PetscBool *);

/* A check whose outcome may differ between the ranks of comm (a file's share read by one rank, a
   library call that failed on one rank): every rank passes its own verdict, and if any rank found a
   problem, every rank raises the same error with the message of the lowest such rank, so that none
   is left waiting in a later collective. Collective; msg is only read where bad is true. */
PETSC_EXTERN PetscErrorCode SphCheckCollective(MPI_Comm comm, PetscBool bad, PetscErrorCode code, const char msg[]);
#define SPH_CHECK_MSG_LEN 1024

/* After an error in the set-up, before finishing: did every rank of errcomm (a communicator kept for
   this alone, so that it cannot meet another collective) fail too? Each failing rank enters a
   non-blocking barrier and waits at most wait_s seconds for the others: true (1) when all arrived,
   and PETSc can be finalized on every rank; false (0) when the error was one rank's own and the
   others are waiting elsewhere, which only an abort ends. Plain MPI, no PETSc error handling. */
PETSC_EXTERN int SphErrorOnAllRanks(MPI_Comm errcomm, double wait_s);
#endif
