#ifndef SPHDEM_CHECKPOINT_H
#define SPHDEM_CHECKPOINT_H
/* Checkpoint and restart, for runs longer than a batch job's wall-time limit.
   A checkpoint is D/checkpoint.h5 (written to checkpoint.h5.tmp, then renamed, so a job killed while
   writing leaves the previous one whole), taken at a step's end: every particle's state (position,
   velocity, density, mass, kind, id (the pressure is eq. 6 of the density), and for bodies' particles body and body offset), every
   body's state (centre, orientation, velocity, angular velocity and momentum, the last force totals),
   the contact patches' tangential springs, the time, the step and what the output has written.
   Options:
     -ts_checkpoint_interval T  every T s of simulated time, and at the end of the run (0: never)
     -ts_max_walltime S         after S s of wall time in the loop: write a checkpoint and stop cleanly
                                (exit 0, "stopped at the wall-time limit"), for a job that is resubmitted
     -ts_restart FILE           continue from FILE: the scene comes from the same options as before (its
                                particles and bodies are replaced by the file's), -ts_max_time may be
                                larger; with the same -out_dir the particle files, sphdem.xmf,
                                diagnostics.csv and bodies.csv continue the series (rows after the
                                checkpoint's time, from a run that went on, are dropped).
   The run restarted on the same ranks reproduces the uninterrupted one to round-off (the particles
   are redistributed, so sums are taken in another order). */
#include <petscsys.h>

typedef struct {
  PetscReal interval;     /* -ts_checkpoint_interval [s] */
  PetscReal max_walltime; /* -ts_max_walltime [s] */
  char      restart[PETSC_MAX_PATH_LEN]; /* -ts_restart */
  PetscBool restarting;
  PetscReal next;         /* time of the next checkpoint */
  PetscInt  nwritten;
  /* read at restart, applied once the body output is set up */
  PetscInt  nbodyrows;
  double   *bodyrows;
  PetscReal bodynext;
} SphCheckpoint;

struct _n_SphSim;
PETSC_EXTERN PetscErrorCode SphCheckpointSetFromOptions(SphCheckpoint *, MPI_Comm);
/* Write D/checkpoint.h5 now (collective). */
PETSC_EXTERN PetscErrorCode SphCheckpointWrite(SphCheckpoint *, struct _n_SphSim *);
/* Restart: replace the generated particles, the bodies' states and contact springs, set the time
   loop's time and step and the particle output's history (before SphIOSetUp). Collective. */
PETSC_EXTERN PetscErrorCode SphCheckpointRead(SphCheckpoint *, struct _n_SphSim *);
/* Restart: the body output's rows up to the checkpoint (after SphBodyIOSetUp). */
PETSC_EXTERN PetscErrorCode SphCheckpointApplyBodyOutput(SphCheckpoint *, struct _n_SphSim *);
PETSC_EXTERN PetscErrorCode SphCheckpointDestroy(SphCheckpoint *);
#endif
