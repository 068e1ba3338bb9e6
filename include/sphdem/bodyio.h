#ifndef SPHDEM_BODYIO_H
#define SPHDEM_BODYIO_H
/* Body trajectories and forces as a time series: D/bodies.csv, one row per body and output time,
   columns t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,fx,fy,fz,mx,my,mz,cfx,cfy,cfz (SI: centre of
   mass, orientation quaternion, velocity, angular velocity, fluid force and torque about the centre
   of mass, contact force), and the same table in D/bodies.h5 (/bodies [rows][24], its column names
   in the attribute "columns", their units in "units", and the run's attributes of the particle
   output, io.h). Rank 0 writes; body states are replicated, so nothing is gathered. */
#include <sphdem/bodies.h>
#include <sphdem/io.h>

#define SPH_BODYIO_NCOL 24

typedef struct {
  MPI_Comm    comm;
  PetscMPIInt rank;
  PetscBool   active; /* bodies exist and output is on */
  char        dir[PETSC_MAX_PATH_LEN];
  SphIO       out; /* the particle output: its directory and run attributes */
  void       *csv; /* FILE*, rank 0 */
  PetscReal   interval, next;
  PetscInt    nrows, cap;
  double     *rows;   /* [nrows][SPH_BODYIO_NCOL], rank 0, for bodies.h5 */
  PetscBool   failed; /* a CSV write failed on rank 0 (reported at the next flush) */
} SphBodyIO;

/* out: the particle output (set up: its directory exists), which outlives this; interval:
   -body_out_interval (0: every step). */
PETSC_EXTERN PetscErrorCode SphBodyIOSetUp(SphBodyIO *, MPI_Comm, SphIO out, PetscReal interval, PetscBool active);
/* Append the rows of time t when due (or when force is true). */
PETSC_EXTERN PetscErrorCode SphBodyIOWrite(SphBodyIO *, PetscReal t, const SphBodies *, PetscBool force);
/* After SphBodyIOSetUp, to continue a run from a checkpoint (rank 0's rows up to the restart,
   NULL elsewhere): bodies.csv gets them back after its header, bodies.h5 at the next flush. */
PETSC_EXTERN PetscErrorCode SphBodyIOSetHistory(SphBodyIO *, PetscInt nrows, const double rows[], PetscReal next);
/* Rewrite bodies.h5 from every row so far and report a failed write on every rank. Collective. */
PETSC_EXTERN PetscErrorCode SphBodyIOFlush(SphBodyIO *);
PETSC_EXTERN PetscErrorCode SphBodyIODestroy(SphBodyIO *);
/* Checkpoint part: the rows so far (body_rows) and the next output time; load after SphBodyIOSetUp. */
PETSC_EXTERN PetscErrorCode SphBodyIOCheckpointSave(SphBodyIO *, SphCheckpointFile *);
PETSC_EXTERN PetscErrorCode SphBodyIOCheckpointLoad(SphBodyIO *, SphCheckpointFile *);
#endif
