#ifndef SPHDEM_H5UTIL_H
#define SPHDEM_H5UTIL_H
/* Collective parallel-HDF5 helpers shared by the particle output (io.c) and the checkpoints
   (checkpoint.c): a table of ncol columns whose rows are spread over the ranks, and root-group
   scalar attributes. */
#include <petscsys.h>
#include <hdf5.h>
#include <sphdem/options.h>

/* Evaluate an HDF5 call (herr_t or hid_t); negative means failure. The HDF5 error stack has
   already been printed by the library's default handler. */
#define SphH5Call(expr, fname)                                                                                          \
  do {                                                                                                                  \
    if (PetscUnlikely((expr) < 0)) SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5 call %s failed for %s", #expr, fname); \
  } while (0)

/* The same, for the calls of a restart's set-up, where a failure on one rank (its share of rows, its
   access to the file) must not leave the others in the next collective: the outcome is agreed on
   comm (SphCheckCollective) and every rank raises it. Every rank of comm must make the call. */
#define SphH5CallAll(comm, expr, fname)                                                                 \
  do {                                                                                                  \
    char            _msg[SPH_CHECK_MSG_LEN] = "";                                                       \
    const PetscBool _bad                    = (PetscBool)((expr) < 0);                                  \
    if (_bad) PetscCall(PetscSNPrintf(_msg, sizeof(_msg), "HDF5 call %s failed for %s", #expr, fname)); \
    PetscCall(SphCheckCollective(comm, _bad, PETSC_ERR_LIB, _msg));                                     \
  } while (0)

/* An open checkpoint file as the modules see it when they save or load their part (checkpoint.h):
   the file, its collective transfer property, its name for messages, and the communicator. */
typedef struct {
  hid_t       fid, dxpl;
  const char *fname;
  MPI_Comm    comm;
  PetscMPIInt rank, size;
} SphCheckpointFile;

/* Create dataset `name` of nglobal rows and ncol columns (ncol = 1: rank 1) and write this rank's
   rows [off, off + n) collectively; a rank with no rows takes part with an empty selection. */
PETSC_EXTERN PetscErrorCode SphH5WriteDataset(hid_t fid, hid_t dxpl, const char *name, hid_t ftype, hid_t mtype, hsize_t ncol, hsize_t nglobal, hsize_t off, hsize_t n, const void *buf, const char *fname);
/* The same into group or file loc, with the particle output's storage: deflate > 0 (1-9) makes it
   chunked (SPH_H5_CHUNK_ROWS rows) with the shuffle and deflate filters, which parallel HDF5 applies
   only in collective writes (dxpl must be collective; HDF5 >= 1.10.2); units (if not NULL) becomes
   its string attribute "units". */
#define SPH_H5_CHUNK_ROWS 65536
PETSC_EXTERN PetscErrorCode SphH5WriteDatasetFiltered(hid_t loc, hid_t dxpl, const char *name, hid_t ftype, hid_t mtype, hsize_t ncol, hsize_t nglobal, hsize_t off, hsize_t n, const void *buf, int deflate, const char *units, const char *fname);
/* Read rows [off, off + n) of dataset `name` (ncol columns) collectively on comm, every failure
   (a short dataset, an HDF5 call) raised on every rank of comm. */
PETSC_EXTERN PetscErrorCode SphH5ReadDataset(MPI_Comm comm, hid_t fid, hid_t dxpl, const char *name, hid_t mtype, hsize_t ncol, hsize_t off, hsize_t n, void *buf, const char *fname);
/* Rows of dataset `name` (0 if it has none), checking that it has ncol columns. */
PETSC_EXTERN PetscErrorCode SphH5DatasetRows(MPI_Comm comm, hid_t fid, const char *name, hsize_t ncol, hsize_t *nrows, const char *fname);
/* Root-group scalar attribute; every rank writes the same value (HDF5 metadata is collective). */
PETSC_EXTERN PetscErrorCode SphH5WriteAttribute(hid_t fid, const char *name, hid_t ftype, hid_t mtype, const void *val, const char *fname);
/* String attribute of the root group fid or of a dataset (the sphdem version in every file:
   SPHDEM_VERSION, sphdem/version.h; a dataset's units). */
PETSC_EXTERN PetscErrorCode SphH5WriteStringAttribute(hid_t fid, const char *name, const char *val, const char *fname);
PETSC_EXTERN PetscErrorCode SphH5ReadAttribute(MPI_Comm comm, hid_t fid, const char *name, hid_t mtype, void *val, const char *fname);
#endif
