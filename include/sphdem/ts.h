#ifndef SPHDEM_TS_H
#define SPHDEM_TS_H
/* The explicit time loop, in the manner of PETSc TS: -ts_max_time, -ts_max_steps, -ts_dt (a fixed
   step) or an adaptive step from the acoustic, viscous and force limits with -ts_cfl, and a monitor.
   Scheme: symplectic midpoint (two force evaluations per step, as DualSPHysics' Symplectic):
     predictor  x' = x + dt/2 (v + xsph), v' = v + dt/2 a, rho' = rho + dt/2 drho
     corrector  v1 = v + dt a', x1 = x' + dt/2 (v1 + xsph'), rho1 = rho (2 - e)/(2 + e), e = -drho'/rho' dt
   The corrector needs v and rho of the step's start. They are not kept: the predictor's increments
   are, in single precision, and the predictor applies them as rounded, so v = v' - dv and
   rho = rho' - drho hold to the double's rounding (16 B per particle where the start state took 32). */
#include <petscsys.h>

typedef struct {
  PetscReal max_time;       /* -ts_max_time [s] */
  PetscInt  max_steps;      /* -ts_max_steps */
  PetscReal dt_fixed;       /* -ts_dt [s], 0: adaptive */
  PetscReal cfl;            /* -ts_cfl */
  PetscInt  monitor;        /* -ts_monitor_interval [steps] (0: none) */
  PetscReal contact_steps;  /* -ts_contact_steps: steps per contact duration */
  PetscReal guard_density;  /* -ts_guard_density: allowed |rho / rho0 - 1| of a fluid particle */
  PetscReal guard_speed;    /* -ts_guard_speed: allowed speed over c0 */
  /* Relaxed start (-ts_relax_time): before t = 0 the water settles for this much simulated time with
     its velocity damped over relax_damping and every body held still, then its velocities are
     zeroed and the clock starts. The hydrostatic start (eq. 16) is exact for water in full contact
     with a wall; next to dynamic boundary particles, and under the dry wall above a free surface,
     SPH's equilibrium lies slightly off it, and without this the run starts by moving there. */
  PetscReal relax_time;     /* [s], 0: none */
  PetscReal relax_damping;  /* [s], the e-folding time of the velocity */
  PetscBool relaxing;       /* in the relaxation (no output, bodies held) */
  /* state */
  PetscReal t, dt, dt_stable;
  PetscInt  step;
  PetscReal t0;    /* time and step the loop started from (0, or a restart's) */
  PetscInt  step0;
  PetscBool warned_dt;
  PetscBool stopped_walltime; /* the loop stopped at -ts_max_walltime (checkpoint.h) */
  PetscLogDouble wall0, wall_run;
  PetscLogDouble particle_steps, pairs;
  /* the predictor's increments, owned particles, live from the predictor to the corrector only
     (never migrated, so not DMSwarm fields) */
  float    *dv;  /* [n][3] dt/2 (a + g) of fluid particles */
  float    *drho; /* rho' - rho of particles that integrate their density */
  PetscInt  inc_cap;
} SphTS;

struct _n_SphSim;
PETSC_EXTERN PetscErrorCode SphTSSetFromOptions(SphTS *, MPI_Comm);
PETSC_EXTERN PetscErrorCode SphTSView(SphTS *, PetscViewer);
/* Run the loop until max_time or max_steps; outputs and monitors on the way. */
PETSC_EXTERN PetscErrorCode SphTSSolve(SphTS *, struct _n_SphSim *);
PETSC_EXTERN PetscErrorCode SphTSDestroy(SphTS *);
#endif
