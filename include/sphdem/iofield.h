#ifndef SPHDEM_IOFIELD_H
#define SPHDEM_IOFIELD_H
/* Output fields as registered variants (registry.h): each is one dataset of every particle file
   (particles_NNNNN.h5, one row per particle, the same row in every dataset) and one attribute of the XDMF
   time series that ParaView reads. The position is the files' geometry, not a field. The fixed
   boundary particles (kind SPH_KIND_FIXED) are written apart (io.h): a field whose value on them
   never changes during a run (fixed_constant) once, into walls.h5, the others into each particle
   file's group /walls.

   Adding a field: a table of SphIOFieldOps (a file src/io/fields/<name>.c defining
   SphIOFieldOps_<name>, and one line SPH_REGISTER_BUILTIN(SphIOFieldOps, SphIOFieldRegister, <name>) in SphIOFieldRegisterAll,
   src/io/iofield.c), or, from outside the library, SphIOFieldRegister(name, &ops) before the run.
   Fields are written in registration order; SPH_REGISTRY_MAX at most (a file's fields are a bit mask of them). */
#include <sphdem/particles.h>
#include <sphdem/fluid.h>
#include <sphdem/boundary.h>

/* What a field may read besides the particles: any of these may be NULL (no water, no walls or
   bodies known to the writer). */
typedef struct {
  const SphFluid    *fluid;
  const SphBoundary *boundary;
  const SphBodies   *bodies;
  PetscMPIInt        rank;
} SphIOFieldContext;

/* SPH_IO_REAL: PetscReal values, written as float32 or float64 (-out_precision, io.h); the integers
   as int32 or int64, whatever the precision. */
typedef enum { SPH_IO_REAL = 0, SPH_IO_I32 = 1, SPH_IO_I64 = 2 } SphIOFieldType;

typedef struct {
  const char    *name;  /* the dataset and the XDMF attribute (SphIOFieldRegister sets it) */
  int            ncol;  /* values per particle: 1 (XDMF Scalar) or 3 (Vector) */
  SphIOFieldType type;  /* in memory: PetscReal, int32 or int64; written little-endian */
  const char    *units; /* the dataset's "units" attribute, SI ("m/s", "kg/m^3", "Pa", "1" if dimensionless); required */
  /* Its value on a fixed boundary particle never changes during a run (a wall's velocity, mass,
     normal; not its density, which the boundary rules update every step). */
  PetscBool fixed_constant;
  /* Whether this run's files hold it (f: this rank's particles; the answer must be the same on
     every rank). NULL: always. */
  PetscBool (*Present)(const SphFields *f, const SphIOFieldContext *ctx);
  /* The values of the owned particles of f: either point *data at an array of f that holds them as
     written, or fill buf (room for ncol f->n values of the field's type) and point *data at it.
     Not collective. */
  void (*Get)(const SphFields *f, const SphIOFieldContext *ctx, void *buf, const void **data);
} SphIOFieldOps;

/* Register (or replace) the field `name` (not position, connectivity or walls, the files' own
   datasets and group); registers the built-in ones first. */
PETSC_EXTERN PetscErrorCode SphIOFieldRegister(const char name[], const SphIOFieldOps *);
/* The built-in fields: velocity, density, pressure, mass, kind, rank, id, body, normal,
   surface_distance. Once. */
PETSC_EXTERN PetscErrorCode SphIOFieldRegisterAll(void);
/* The registered fields, in order (valid until the next registration). */
PETSC_EXTERN PetscErrorCode SphIOFieldList(PetscInt *n, const SphIOFieldOps *const **fields);
#endif
