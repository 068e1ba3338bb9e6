#ifndef SPHDEM_APP_H
#define SPHDEM_APP_H
/* The sphdem simulation: every module of one run, set up from options, run, torn down. */
#include <sphdem/log.h>
#include <sphdem/particles.h>
#include <sphdem/grid.h>
#include <sphdem/partition.h>
#include <sphdem/halo.h>
#include <sphdem/domain.h>
#include <sphdem/fluid.h>
#include <sphdem/shifting.h>
#include <sphdem/scene.h>
#include <sphdem/io.h>
#include <sphdem/ts.h>
#include <sphdem/stepper.h>
#include <sphdem/bodies.h>
#include <sphdem/coupling.h>
#include <sphdem/bodyio.h>
#include <sphdem/boundary.h>
#include <sphdem/checkpoint.h>
#include <sphdem/probes.h>

typedef struct _n_SphSim {
  MPI_Comm       comm;
  PetscMPIInt    rank, size;
  SphScene       scene;
  SphScheme      scheme;
  SphFluid       fluid;
  SphShifting    shifting;
  SphParticles   ps;
  SphGrid        grid;
  SphPartition   part;
  SphHalo        halo;
  SphDomain      dom;
  SphIO          io;
  SphTS          ts;
  SphStepper     stepper;
  SphBodies      bodies;
  SphCoupling    coupling;
  SphBodyIO      bodyio;
  SphBoundary    boundary;
  SphCheckpoint  ckpt;
  SphProbes      probes;
  PetscBool      has_fluid; /* the scene holds water: the SPH sweep runs */
  PetscBool      help;
  PetscLogDouble rss0; /* resident memory before the particles (kB), this rank */
} SphSim;

/* The exit status of sphdem (doc/usage.md, "Exit behaviour"): 0 the run reached its end or its
   -ts_max_walltime (with a checkpoint), 1 an error in the set-up; a stop signal (stopsignal.h)
   gives SPH_EXIT_SIGNAL once the checkpoint is written, SPH_EXIT_SIGNAL_NO_CHECKPOINT when the run
   writes no files (-out_none). */
#define SPH_EXIT_SIGNAL               3
#define SPH_EXIT_SIGNAL_NO_CHECKPOINT 4

PETSC_EXTERN PetscErrorCode SphSimCreate(MPI_Comm, SphSim *);
/* Read every option, reject leftovers, build the scene and the first decomposition. */
PETSC_EXTERN PetscErrorCode SphSimSetUp(SphSim *);
PETSC_EXTERN PetscErrorCode SphSimRun(SphSim *);
PETSC_EXTERN PetscErrorCode SphSimDestroy(SphSim *);
/* After SphSimRun: 0, or SPH_EXIT_SIGNAL(_NO_CHECKPOINT) when a stop signal ended the run early. */
PETSC_EXTERN int SphSimExitStatus(const SphSim *);
/* Peak resident memory of this process [kB]. */
PETSC_EXTERN PetscErrorCode SphPeakRSS(PetscLogDouble *);
#endif
