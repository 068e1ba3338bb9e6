/* The checkpoint file (checkpoint.h): header and parts; each part is its module's. */
#include <sphdem/checkpoint.h>
#include <sphdem/version.h>
#include <sphdem/log.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>

#define SPH_CHECKPOINT_FORMAT 1

PetscErrorCode SphCheckpointSetFromOptions(SphCheckpoint *ck, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ck, sizeof(*ck)));
  ck->comm = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &ck->rank));
  PetscCallMPI(MPI_Comm_size(comm, &ck->size));
  PetscOptionsBegin(comm, NULL, "Checkpoint and restart", NULL);
  PetscCall(PetscOptionsString("-ts_restart", "Continue from this checkpoint file (written by -ts_checkpoint_interval or -ts_max_walltime, same scene options)", "SphCheckpointSetFromOptions", ck->restart, ck->restart, sizeof(ck->restart),
                               &ck->restarting));
  PetscOptionsEnd();
  PetscCheck(!ck->restarting || ck->restart[0], comm, PETSC_ERR_ARG_WRONG, "-ts_restart needs a checkpoint file name");
  PetscFunctionReturn(0);
}

PetscErrorCode SphCheckpointAddPart(SphCheckpoint *ck, const char name[], SphCheckpointPartFn save, SphCheckpointPartFn load, void *ctx)
{
  PetscFunctionBeginUser;
  PetscCheck(ck->npart < SPH_CHECKPOINT_MAX_PARTS, ck->comm, PETSC_ERR_PLIB, "Too many checkpoint parts (at most %d)", SPH_CHECKPOINT_MAX_PARTS);
  ck->part[ck->npart].name = name;
  ck->part[ck->npart].save = save;
  ck->part[ck->npart].load = load;
  ck->part[ck->npart].ctx  = ctx;
  ck->npart++;
  PetscFunctionReturn(0);
}

PetscErrorCode SphCheckpointWrite(SphCheckpoint *ck, const char dir[], PetscReal t, PetscInt step)
{
  char              fname[PETSC_MAX_PATH_LEN], final[PETSC_MAX_PATH_LEN];
  hid_t             fapl;
  SphCheckpointFile cf;
  int               err = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_Output, 0, 0, 0, 0));
  PetscCall(PetscSNPrintf(fname, sizeof(fname), "%s/checkpoint.h5.tmp", dir));
  PetscCall(PetscSNPrintf(final, sizeof(final), "%s/checkpoint.h5", dir));
  cf.fname = fname;
  cf.comm  = ck->comm;
  cf.rank  = ck->rank;
  cf.size  = ck->size;
  SphH5Call(fapl = H5Pcreate(H5P_FILE_ACCESS), fname);
  SphH5Call(H5Pset_fapl_mpio(fapl, ck->comm, MPI_INFO_NULL), fname);
  SphH5Call(cf.fid = H5Fcreate(fname, H5F_ACC_TRUNC, H5P_DEFAULT, fapl), fname);
  SphH5Call(H5Pclose(fapl), fname);
  SphH5Call(cf.dxpl = H5Pcreate(H5P_DATASET_XFER), fname);
  SphH5Call(H5Pset_dxpl_mpio(cf.dxpl, H5FD_MPIO_COLLECTIVE), fname);
  {
    const int64_t fmt = SPH_CHECKPOINT_FORMAT, step64 = step;
    const double  t64 = t;
    PetscCall(SphH5WriteAttribute(cf.fid, "format", H5T_STD_I64LE, H5T_NATIVE_INT64, &fmt, fname));
    PetscCall(SphH5WriteStringAttribute(cf.fid, "sphdem_version", SPHDEM_VERSION, fname));
    PetscCall(SphH5WriteAttribute(cf.fid, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &t64, fname));
    PetscCall(SphH5WriteAttribute(cf.fid, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step64, fname));
  }
  for (PetscInt k = 0; k < ck->npart; k++)
    if (ck->part[k].save) PetscCall(ck->part[k].save(ck->part[k].ctx, &cf));
  SphH5Call(H5Pclose(cf.dxpl), fname);
  SphH5Call(H5Fclose(cf.fid), fname);
  /* the file is complete on disk (H5Fclose is collective) before it replaces the last checkpoint */
  if (ck->rank == 0 && rename(fname, final) != 0) err = errno;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, ck->comm));
  PetscCheck(!err, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s: %s", fname, final, strerror(err));
  ck->nwritten++;
  PetscCall(PetscStrncpy(ck->file, final, sizeof(ck->file)));
  PetscCall(PetscLogEventEnd(SPH_Output, 0, 0, 0, 0));
  PetscCall(PetscPrintf(ck->comm, "Checkpoint: %s at t = %g s, step %" PetscInt_FMT "\n", final, (double)t, step));
  PetscFunctionReturn(0);
}

PetscErrorCode SphCheckpointOpen(SphCheckpoint *ck, PetscReal *t, PetscInt *step)
{
  const char *fname = ck->restart;
  hid_t       fapl;
  int         exists = 0;
  PetscInt64  fmt, step64;
  double      t64;

  PetscFunctionBeginUser;
  if (!ck->restarting) PetscFunctionReturn(0);
  if (ck->rank == 0) {
    FILE *fp = fopen(fname, "rb");
    exists   = fp ? 1 : -errno;
    if (fp) fclose(fp);
  }
  PetscCallMPI(MPI_Bcast(&exists, 1, MPI_INT, 0, ck->comm));
  PetscCheck(exists > 0, ck->comm, PETSC_ERR_FILE_OPEN, "-ts_restart: cannot open checkpoint %s: %s", fname, strerror(-exists));
  ck->in.fname = fname;
  ck->in.comm  = ck->comm;
  ck->in.rank  = ck->rank;
  ck->in.size  = ck->size;
  SphH5CallAll(ck->comm, fapl = H5Pcreate(H5P_FILE_ACCESS), fname);
  SphH5CallAll(ck->comm, H5Pset_fapl_mpio(fapl, ck->comm, MPI_INFO_NULL), fname);
  SphH5CallAll(ck->comm, ck->in.fid = H5Fopen(fname, H5F_ACC_RDONLY, fapl), fname);
  SphH5CallAll(ck->comm, H5Pclose(fapl), fname);
  SphH5CallAll(ck->comm, ck->in.dxpl = H5Pcreate(H5P_DATASET_XFER), fname);
  SphH5CallAll(ck->comm, H5Pset_dxpl_mpio(ck->in.dxpl, H5FD_MPIO_COLLECTIVE), fname);
  ck->open = PETSC_TRUE;
  PetscCall(SphH5ReadAttribute(ck->comm, ck->in.fid, "format", H5T_NATIVE_INT64, &fmt, fname));
  PetscCheck(fmt == SPH_CHECKPOINT_FORMAT, ck->comm, PETSC_ERR_FILE_UNEXPECTED, "-ts_restart %s: checkpoint format %lld, this sphdem reads %d", fname, (long long)fmt, SPH_CHECKPOINT_FORMAT);
  PetscCall(SphH5ReadAttribute(ck->comm, ck->in.fid, "time", H5T_NATIVE_DOUBLE, &t64, fname));
  PetscCall(SphH5ReadAttribute(ck->comm, ck->in.fid, "step", H5T_NATIVE_INT64, &step64, fname));
  *t    = t64;
  *step = (PetscInt)step64;
  PetscFunctionReturn(0);
}

PetscErrorCode SphCheckpointLoadPart(SphCheckpoint *ck, const char name[])
{
  PetscBool found = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (!ck->restarting) PetscFunctionReturn(0);
  PetscCheck(ck->open, ck->comm, PETSC_ERR_ORDER, "SphCheckpointOpen() first");
  for (PetscInt k = 0; k < ck->npart && !found; k++) {
    PetscCall(PetscStrcmp(ck->part[k].name, name, &found));
    if (found && ck->part[k].load) PetscCall(ck->part[k].load(ck->part[k].ctx, &ck->in));
  }
  PetscCheck(found, ck->comm, PETSC_ERR_PLIB, "No checkpoint part named %s", name);
  PetscFunctionReturn(0);
}

PetscErrorCode SphCheckpointClose(SphCheckpoint *ck)
{
  PetscFunctionBeginUser;
  if (!ck->open) PetscFunctionReturn(0);
  SphH5Call(H5Pclose(ck->in.dxpl), ck->in.fname);
  SphH5Call(H5Fclose(ck->in.fid), ck->in.fname);
  ck->open = PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphCheckpointDestroy(SphCheckpoint *ck)
{
  PetscFunctionBeginUser;
  PetscCall(SphCheckpointClose(ck));
  PetscFunctionReturn(0);
}
