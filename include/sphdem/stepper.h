#ifndef SPHDEM_STEPPER_H
#define SPHDEM_STEPPER_H
/* The coupled stepper: one explicit step of water, boundary particles and rigid bodies, called by
   the time controller (ts.h) through SphTSOps.
   Scheme: symplectic midpoint (two force evaluations per step, as DualSPHysics' Symplectic):
     predictor  x' = x + dt/2 (v + xsph), v' = v + dt/2 a, rho' = rho + dt/2 drho
     corrector  v1 = v + dt a', x1 = x' + dt/2 (v1 + xsph'), rho1 = rho (2 - e)/(2 + e), e = -drho'/rho' dt
   and Newton-Euler for the bodies in the same pattern (body.h). The corrector needs v and rho of the
   step's start. They are not kept: the predictor's increments are, in single precision, and the
   predictor applies them as rounded, so v = v' - dv and rho = rho' - drho hold to the double's
   rounding (16 B per particle where the start state took 32).
   The guard: a fluid particle with a non-finite state, a density outside rho0 (1 +- -ts_guard_density)
   or a speed above -ts_guard_speed c0 stops the run at the next step on every rank, after writing
   the failed state as a particle file. */
#include <sphdem/shifting.h>
#include <sphdem/ts.h>
#include <sphdem/particles.h>
#include <sphdem/grid.h>
#include <sphdem/partition.h>
#include <sphdem/halo.h>
#include <sphdem/domain.h>
#include <sphdem/fluid.h>
#include <sphdem/boundary.h>
#include <sphdem/scene.h>
#include <sphdem/bodies.h>
#include <sphdem/coupling.h>
#include <sphdem/io.h>
#include <sphdem/bodyio.h>

typedef struct {
  /* options */
  PetscReal contact_steps; /* -ts_contact_steps: steps per contact duration */
  PetscReal guard_density; /* -ts_guard_density: allowed |rho / rho0 - 1| of a fluid particle */
  PetscReal guard_speed;   /* -ts_guard_speed: allowed speed over c0 */
  /* the modules it advances (set by the application before SphStepperSetUp) */
  MPI_Comm      comm;
  PetscMPIInt   rank;
  PetscBool     has_fluid;
  SphParticles *ps;
  SphDomain    *dom;
  SphGrid      *grid;
  SphPartition *part;
  SphHalo      *halo;
  SphFluid     *fluid;
  SphShifting  *shifting;
  SphBoundary  *boundary;
  SphScene     *scene;
  SphBodies    *bodies;
  SphCoupling  *coupling;
  SphIO         io;
  SphBodyIO    *bodyio;
  /* state */
  SphFields      f;    /* the fields, checked out from begin to the end of advance */
  PetscInt       nbad; /* fluid particles that failed the guard in the last corrector */
  PetscInt64     badid;
  char           why[256];
  PetscLogDouble particle_steps, pairs;
  /* the predictor's increments, owned particles, live from the predictor to the corrector only
     (never migrated, so not DMSwarm fields) */
  float   *dv;   /* [n][3] dt/2 (a + g) of fluid particles */
  float   *drho; /* rho' - rho of particles that integrate their density */
  PetscInt inc_cap;
} SphStepper;

PETSC_EXTERN PetscErrorCode SphStepperSetFromOptions(SphStepper *, MPI_Comm);
PETSC_EXTERN PetscErrorCode SphStepperView(SphStepper *, PetscViewer);
/* The controller's callbacks (ts.h, SphTSOps): the start of a step (decomposition, first
   evaluation, the stable step at ts->cfl), the step itself, the per-step body rows, the monitor
   line, whether the last step failed the guard, and the particle output (with the body rows). */
PETSC_EXTERN PetscErrorCode SphStepperBegin(SphStepper *, SphTS *, PetscReal *dt_stable);
PETSC_EXTERN PetscErrorCode SphStepperAdvance(SphStepper *, SphTS *, PetscReal dt);
PETSC_EXTERN PetscErrorCode SphStepperPostStep(SphStepper *, SphTS *);
PETSC_EXTERN PetscErrorCode SphStepperMonitor(SphStepper *, SphTS *);
PETSC_EXTERN PetscErrorCode SphStepperFailed(SphStepper *, PetscBool *);
PETSC_EXTERN PetscErrorCode SphStepperWriteOutput(SphStepper *, SphTS *);
/* What bounds the stable step, for the controller's messages. */
PETSC_EXTERN const char *SphStepperLimits(const SphStepper *);
/* The run's totals over all ranks: particle-steps and pair interactions. */
PETSC_EXTERN PetscErrorCode SphStepperGetTotals(SphStepper *, PetscLogDouble *particle_steps, PetscLogDouble *pairs);
PETSC_EXTERN PetscErrorCode SphStepperDestroy(SphStepper *);
#endif
