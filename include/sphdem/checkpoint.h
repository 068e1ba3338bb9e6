#ifndef SPHDEM_CHECKPOINT_H
#define SPHDEM_CHECKPOINT_H
/* Checkpoint and restart, for runs longer than a batch job's wall-time limit.
   A checkpoint is D/checkpoint.h5 (written to checkpoint.h5.tmp, then renamed, so a job killed while
   writing leaves the previous one whole), taken at a step's end. This module owns the file: its
   header (format, version, time, step) and the list of parts. Each module saves and loads its own
   part (the particles, the bodies, the contact springs, the output's history, ...), registered by
   the application with SphCheckpointAddPart; on restart the application loads each part when its
   module is ready for it (SphCheckpointLoadPart), between SphCheckpointOpen and SphCheckpointClose.
   Options:
     -ts_restart FILE   continue from FILE: the scene comes from the same options as before (its
                        particles and bodies are replaced by the file's), -ts_max_time may be
                        larger; with the same -out_dir the particle files, sphdem.xmf,
                        diagnostics.csv and bodies.csv continue the series (rows after the
                        checkpoint's time, from a run that went on, are dropped).
   When checkpoints are written is the time controller's business (-ts_checkpoint_interval,
   -ts_max_walltime; ts.h). The run restarted on the same ranks reproduces the uninterrupted one to
   round-off (the particles are redistributed, so sums are taken in another order). */
#include <sphdem/h5util.h>

#define SPH_CHECKPOINT_MAX_PARTS 16

typedef PetscErrorCode (*SphCheckpointPartFn)(void *ctx, SphCheckpointFile *);

typedef struct {
  MPI_Comm    comm;
  PetscMPIInt rank, size;
  char        restart[PETSC_MAX_PATH_LEN]; /* -ts_restart */
  PetscBool   restarting;
  PetscInt    nwritten;
  char        file[PETSC_MAX_PATH_LEN]; /* the last checkpoint written ("" before the first) */
  PetscInt    npart;
  struct {
    const char         *name;
    SphCheckpointPartFn save, load;
    void               *ctx;
  } part[SPH_CHECKPOINT_MAX_PARTS];
  SphCheckpointFile in; /* the restart file while it is open */
  PetscBool         open;
} SphCheckpoint;

PETSC_EXTERN PetscErrorCode SphCheckpointSetFromOptions(SphCheckpoint *, MPI_Comm);
/* Register a part: save writes it into an open file, load reads it back (either may be NULL). */
PETSC_EXTERN PetscErrorCode SphCheckpointAddPart(SphCheckpoint *, const char name[], SphCheckpointPartFn save, SphCheckpointPartFn load, void *ctx);
/* Write dir/checkpoint.h5 now: the header, then every part in the order added. Collective. */
PETSC_EXTERN PetscErrorCode SphCheckpointWrite(SphCheckpoint *, const char dir[], PetscReal t, PetscInt step);
/* Restart: open the -ts_restart file and read its header (nothing if not restarting). Collective. */
PETSC_EXTERN PetscErrorCode SphCheckpointOpen(SphCheckpoint *, PetscReal *t, PetscInt *step);
/* Restart: load the named part from the open file (nothing if not restarting). Collective. */
PETSC_EXTERN PetscErrorCode SphCheckpointLoadPart(SphCheckpoint *, const char name[]);
PETSC_EXTERN PetscErrorCode SphCheckpointClose(SphCheckpoint *);
PETSC_EXTERN PetscErrorCode SphCheckpointDestroy(SphCheckpoint *);
#endif
