#ifndef SPHDEM_TS_H
#define SPHDEM_TS_H
/* The time controller, in the manner of PETSc TS: it knows no physics. It owns the clock (t, step,
   dt), the step-size control (-ts_dt for a fixed step, else -ts_cfl times the stepper's stable step),
   the cadence of monitors, output and checkpoints, and the wall-time stop. The physics comes in
   through a SphTSOps table: the stepper (stepper.h) evaluates and advances, the output and
   checkpoint modules write. Options:
     -ts_max_time T, -ts_max_steps N     where the run ends
     -ts_dt DT, -ts_cfl C                fixed or adaptive step
     -ts_monitor_interval N              steps between monitor lines (0: none)
     -ts_checkpoint_interval T           a checkpoint every T s of simulated time and at the end (0: none)
     -ts_max_walltime S                  after S s of wall time in the loop, a checkpoint and a clean stop
   A stop signal (stopsignal.h) caught on any rank stops every rank at the end of the same step,
   through the checkpoint and final output of the wall-time stop. */
#include <petscsys.h>

typedef struct _n_SphTS SphTS;

typedef struct {
  void *ctx;
  /* Start of a step at ts->t: prepare it and return the largest stable step at CFL 1 (the same on
     every rank). It raises the error itself, on every rank, if the last step left a broken state.
     It may carry ts->stop_request in the reduction it does anyway and set ts->stop_signal to its
     largest value over the ranks; if it leaves ts->stop_signal at -1, the controller reduces it. */
  PetscErrorCode (*begin)(void *ctx, SphTS *ts, PetscReal *dt_stable);
  /* What bounds the stable step, for the messages (e.g. "acoustic, force and viscous limits"). */
  const char *limits;
  /* Advance from ts->t by dt (the controller then moves the clock). */
  PetscErrorCode (*advance)(void *ctx, SphTS *ts, PetscReal dt);
  /* After each step (the clock at its end): per-step records; may be NULL. */
  PetscErrorCode (*post_step)(void *ctx, SphTS *ts);
  /* A monitor line every -ts_monitor_interval steps and at the end; may be NULL. */
  PetscErrorCode (*monitor)(void *ctx, SphTS *ts);
  /* Output: is one due at ts->t, and write it; output_due NULL means never. */
  PetscErrorCode (*output_due)(void *ctx, SphTS *ts, PetscBool *due);
  PetscErrorCode (*output)(void *ctx, SphTS *ts);
  /* Write a checkpoint of the whole state at ts->t; may be NULL when none can be written. */
  PetscErrorCode (*checkpoint)(void *ctx, SphTS *ts);
  /* The file checkpoint wrote, for the messages (read after a checkpoint only). */
  const char *checkpoint_file;
  /* Did the last step leave a state that must not be written (the next begin() raises)? */
  PetscErrorCode (*failed)(void *ctx, PetscBool *bad);
} SphTSOps;

struct _n_SphTS {
  /* options */
  PetscReal max_time;      /* -ts_max_time [s] */
  PetscInt  max_steps;     /* -ts_max_steps */
  PetscReal dt_fixed;      /* -ts_dt [s], 0: adaptive */
  PetscReal cfl;           /* -ts_cfl */
  PetscInt  monitor;       /* -ts_monitor_interval [steps] (0: none) */
  PetscReal ckpt_interval; /* -ts_checkpoint_interval [s] (0: none) */
  PetscReal max_walltime;  /* -ts_max_walltime [s] (0: none) */
  /* state */
  PetscReal      t, dt, dt_stable;
  PetscInt       step;
  PetscReal      t0; /* time and step the loop started from (0, or a restart's) */
  PetscInt       step0;
  PetscReal      ckpt_next; /* time of the next checkpoint */
  PetscBool      warned_dt;
  PetscBool      stopped_walltime;   /* the loop stopped at -ts_max_walltime */
  int            stop_request;       /* this rank's stop signal at the start of the step (0: none) */
  int            stop_signal;        /* the largest stop_request over the ranks, agreed in the step */
  int            stopped_signal;     /* the loop stopped for this signal before its end (0: it did not) */
  PetscBool      stopped_checkpoint; /* ... and wrote a checkpoint (not with -out_none) */
  PetscLogDouble wall0, wall_run;
  SphTSOps       ops;
};

PETSC_EXTERN PetscErrorCode SphTSSetFromOptions(SphTS *, MPI_Comm);
PETSC_EXTERN PetscErrorCode SphTSView(SphTS *, PetscViewer);
PETSC_EXTERN PetscErrorCode SphTSSetOps(SphTS *, const SphTSOps *);
/* Start the clock at (t, step): 0, 0 for a new run, a checkpoint's for a restart. */
PETSC_EXTERN PetscErrorCode SphTSSetTime(SphTS *, PetscReal t, PetscInt step);
/* One step, to at most tend: begin, the step size, advance, the clock. */
PETSC_EXTERN PetscErrorCode SphTSStep(SphTS *, MPI_Comm, PetscReal tend);
/* Run to max_time or max_steps, with monitors, output and checkpoints on the way. */
PETSC_EXTERN PetscErrorCode SphTSSolve(SphTS *, MPI_Comm);
#endif
