#ifndef SPHDEM_IO_H
#define SPHDEM_IO_H
/* Output: one HDF5 file per output step written collectively by all ranks, one XDMF file that
   ParaView opens as a time series, and the diagnostics CSV (rank 0). The fixed boundary particles
   (tank walls, obstacles: kind SPH_KIND_FIXED) do not move: what of them does not change (position,
   and the fields marked fixed_constant, iofield.h) is written once into D/walls.h5, in the order of
   their ids, and each particle file holds the other particles and, in its group /walls, the walls'
   changing fields (density, pressure, rank) in walls.h5's order. Every dataset has a "units"
   attribute; every file the run's attributes (SphIOWriteRunAttributes). */
#include <sphdem/particles.h>
#include <sphdem/fluid.h>
#include <sphdem/boundary.h>
#include <hdf5.h>

typedef struct {
  PetscReal time, dt;
  PetscReal ekin, epot;     /* J; epot = -sum m g.x over fluid particles */
  PetscReal mass;           /* kg, fluid (not in the CSV) */
  PetscReal vmax;           /* m/s, fluid */
  PetscReal rhomin, rhomax; /* kg/m^3, fluid; nan when there is no water (nfluid = 0) */
  PetscInt  nparticles;     /* global */
  PetscInt  nfluid;         /* global fluid particles (not in the CSV) */
  PetscInt  step;
} SphDiagnostics;

typedef struct _n_SphIO *SphIO;

PETSC_EXTERN PetscErrorCode SphIOCreate(MPI_Comm, SphIO *);
/* Options: -out_dir (directory, default "output"), -out_interval (s of simulated time, default 0.01;
   0: the first state and the final one, which the time loop always writes), -out_none (write
   nothing), -out_precision single|double (the particle files' reals, default single; checkpoints
   are always double), -out_compress 0-9 (deflate level of the particle datasets, with shuffle;
   default 0, none) */
PETSC_EXTERN PetscErrorCode SphIOSetFromOptions(SphIO);
/* Creates the directory (rank 0, error on every rank if that fails), opens diagnostics.csv, and
   takes the run's attributes: from fl (set up) dp, h, rho0, c0 and the kernel, from bd (set up, its
   walls known) the boundary rules in force, and the options database. fl, bd: NULL if none. */
PETSC_EXTERN PetscErrorCode SphIOSetUp(SphIO, const SphFluid *fl, const SphBoundary *bd);
PETSC_EXTERN PetscErrorCode SphIOView(SphIO, PetscViewer);
/* Is an output due at time t? Sets *due. */
PETSC_EXTERN PetscErrorCode SphIOOutputDue(SphIO, PetscReal t, PetscBool *due);
/* Write D/particles_NNNNN.h5 from the owned particles in f (collective), with the position and
   every registered field that this run has (iofield.h), and rewrite D/sphdem.xmf. The first call
   also writes D/walls.h5 if the fixed boundary particles' ids are one range (the scene's canonical
   numbering makes them 0 .. walls + obstacles - 1); else they stay in the particle files. A later
   call checks that they are still the same particles.
   Advances the next output time. The pressure written is fl's equation of state of the density
   (SphFluidPressure; 0 where fl is NULL or holds no water): particles do not store it. */
PETSC_EXTERN PetscErrorCode SphIOWriteParticles(SphIO, PetscReal t, PetscInt step, const SphFields *f, const SphFluid *fl, const SphBoundary *bd, const SphBodies *bs);
/* Append one row to D/diagnostics.csv (rank 0 writes; values must already be global). */
PETSC_EXTERN PetscErrorCode SphIOWriteDiagnostics(SphIO, const SphDiagnostics *);
/* Checkpoints (checkpoint.h): the steps written so far (time, the file's particle count without
   the walls written apart, the fields the file holds as a bit mask of the registered ones,
   iofield.h, the bytes of its reals, 4 or 8, and the walls written apart, 0 if none; arrays
   allocated with PetscMalloc5, freed with PetscFree5) and the next output time; and, before
   SphIOSetUp, the same given back to continue a run from time t_restart: the next file is
   particles_<n>.h5, sphdem.xmf lists all, and diagnostics.csv keeps its rows up to t_restart. */
PETSC_EXTERN PetscErrorCode SphIOGetHistory(SphIO, PetscInt *n, PetscReal **t, PetscInt64 **np, PetscInt **fields, PetscInt **prec, PetscInt64 **nwall, PetscReal *next);
PETSC_EXTERN PetscErrorCode SphIOSetHistory(SphIO, PetscInt n, const PetscReal t[], const PetscInt64 np[], const PetscInt fields[], const PetscInt prec[], const PetscInt64 nwall[], PetscReal next, PetscReal t_restart);
/* The run's attributes, on the root group loc of an output file (particle files, walls.h5,
   bodies.h5): sphdem_version, dp [m], h [m], kernel, and with water rho0 [kg/m^3], c0 [m/s];
   boundary_walls and boundary_bodies (the rules in force, "none" where the scene has no such
   boundary); options (every option of the run, as one string). Not collective by itself (in a
   parallel file every rank calls it); returns 0, or -1 if an HDF5 call failed, and raises no PETSc
   error, so that a writer on rank 0 alone can report the failure on every rank. */
PETSC_EXTERN int            SphIOWriteRunAttributes(SphIO, hid_t loc);
PETSC_EXTERN PetscErrorCode SphIOGetDirectory(SphIO, const char **);
/* -out_none was given: nothing is written. */
PETSC_EXTERN PetscErrorCode SphIOIsOff(SphIO, PetscBool *);
PETSC_EXTERN PetscErrorCode SphIODestroy(SphIO *);
/* Checkpoint part: the output's history (out_time, out_n, out_fields, out_prec, out_nwall, out_next);
   load before SphIOSetUp. */
PETSC_EXTERN PetscErrorCode SphIOCheckpointSave(SphIO, SphCheckpointFile *);
PETSC_EXTERN PetscErrorCode SphIOCheckpointLoad(SphIO, SphCheckpointFile *);
#endif
