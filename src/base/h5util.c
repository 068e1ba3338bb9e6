#include <sphdem/h5util.h>
#include <string.h>

/* Select this rank's rows [off, off + n) of the file space and the whole memory space; a rank with
   no rows selects nothing (it still takes part in the collective) and gets a dummy buffer, since
   HDF5 rejects a NULL one even for an empty selection in some versions. */
static PetscErrorCode SelectRows(hid_t fspace, hid_t mspace, const hsize_t start[2], const hsize_t count[2], void **buf, void *dummy, const char *fname)
{
  PetscFunctionBeginUser;
  if (count[0] > 0) {
    SphH5Call(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, NULL, count, NULL), fname);
  } else {
    SphH5Call(H5Sselect_none(fspace), fname);
    SphH5Call(H5Sselect_none(mspace), fname);
    *buf = dummy;
  }
  PetscFunctionReturn(0);
}

/* Write one dataset of ncol columns (ncol = 1: rank-1 dataset) collectively; this rank's block is
   rows [off, off+n). A rank with no rows selects nothing but still takes part in the collective. */
PetscErrorCode SphH5WriteDataset(hid_t fid, hid_t dxpl, const char *name, hid_t ftype, hid_t mtype, hsize_t ncol, hsize_t nglobal, hsize_t off, hsize_t n, const void *buf, const char *fname)
{
  PetscFunctionBeginUser;
  PetscCall(SphH5WriteDatasetFiltered(fid, dxpl, name, ftype, mtype, ncol, nglobal, off, n, buf, 0, NULL, fname));
  PetscFunctionReturn(0);
}

PetscErrorCode SphH5WriteDatasetFiltered(hid_t loc, hid_t dxpl, const char *name, hid_t ftype, hid_t mtype, hsize_t ncol, hsize_t nglobal, hsize_t off, hsize_t n, const void *buf, int deflate, const char *units, const char *fname)
{
  const int rnk      = ncol > 1 ? 2 : 1;
  hsize_t   fdims[2] = {nglobal, ncol}, mdims[2] = {n, ncol}, start[2] = {off, 0};
  hid_t     fspace, mspace, dset, dcpl = H5P_DEFAULT;
  double    dummy = 0;
  void     *b     = (void *)buf;

  PetscFunctionBeginUser;
  SphH5Call(fspace = H5Screate_simple(rnk, fdims, NULL), fname);
  SphH5Call(mspace = H5Screate_simple(rnk, mdims, NULL), fname);
  PetscCall(SelectRows(fspace, mspace, start, mdims, &b, &dummy, fname));
  /* filters need chunks, and a chunk no larger than the (fixed-size) dataset; an empty dataset
     stays contiguous */
  if (deflate > 0 && nglobal > 0) {
    const hsize_t chunk[2] = {PetscMin(nglobal, (hsize_t)SPH_H5_CHUNK_ROWS), ncol};
    SphH5Call(dcpl = H5Pcreate(H5P_DATASET_CREATE), fname);
    SphH5Call(H5Pset_chunk(dcpl, rnk, chunk), fname);
    SphH5Call(H5Pset_shuffle(dcpl), fname);
    SphH5Call(H5Pset_deflate(dcpl, (unsigned)deflate), fname);
    SphH5Call(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), fname); /* every row is written */
  }
  SphH5Call(dset = H5Dcreate2(loc, name, ftype, fspace, H5P_DEFAULT, dcpl, H5P_DEFAULT), fname);
  if (dcpl != H5P_DEFAULT) SphH5Call(H5Pclose(dcpl), fname);
  /* an empty dataset has no storage address and a collective write to it fails; every rank knows
     nglobal, so all skip together */
  if (nglobal > 0) SphH5Call(H5Dwrite(dset, mtype, mspace, fspace, dxpl, b), fname);
  if (units) PetscCall(SphH5WriteStringAttribute(dset, "units", units, fname));
  SphH5Call(H5Dclose(dset), fname);
  SphH5Call(H5Sclose(mspace), fname);
  SphH5Call(H5Sclose(fspace), fname);
  PetscFunctionReturn(0);
}

/* Root-group scalar attribute; every rank writes the same value (HDF5 metadata is collective). */
PetscErrorCode SphH5WriteAttribute(hid_t fid, const char *name, hid_t ftype, hid_t mtype, const void *val, const char *fname)
{
  hid_t space, attr;

  PetscFunctionBeginUser;
  SphH5Call(space = H5Screate(H5S_SCALAR), fname);
  SphH5Call(attr = H5Acreate2(fid, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT), fname);
  SphH5Call(H5Awrite(attr, mtype, val), fname);
  SphH5Call(H5Aclose(attr), fname);
  SphH5Call(H5Sclose(space), fname);
  PetscFunctionReturn(0);
}

/* String attribute (fixed length, NUL-terminated) of a file's root group or of a dataset; the same
   on every rank. */
PetscErrorCode SphH5WriteStringAttribute(hid_t fid, const char *name, const char *val, const char *fname)
{
  hid_t space, attr, type;

  PetscFunctionBeginUser;
  SphH5Call(type = H5Tcopy(H5T_C_S1), fname);
  SphH5Call(H5Tset_size(type, strlen(val) + 1), fname);
  SphH5Call(H5Tset_strpad(type, H5T_STR_NULLTERM), fname);
  SphH5Call(space = H5Screate(H5S_SCALAR), fname);
  SphH5Call(attr = H5Acreate2(fid, name, type, space, H5P_DEFAULT, H5P_DEFAULT), fname);
  SphH5Call(H5Awrite(attr, type, val), fname);
  SphH5Call(H5Aclose(attr), fname);
  SphH5Call(H5Sclose(space), fname);
  SphH5Call(H5Tclose(type), fname);
  PetscFunctionReturn(0);
}

PetscErrorCode SphH5DatasetRows(MPI_Comm comm, hid_t fid, const char *name, hsize_t ncol, hsize_t *nrows, const char *fname)
{
  hid_t   dset, space;
  hsize_t dims[2] = {0, 1};
  int     rnk;

  PetscFunctionBeginUser;
  SphH5CallAll(comm, dset = H5Dopen2(fid, name, H5P_DEFAULT), fname);
  SphH5CallAll(comm, space = H5Dget_space(dset), fname);
  SphH5CallAll(comm, rnk = H5Sget_simple_extent_ndims(space), fname);
  PetscCheck(rnk == (ncol > 1 ? 2 : 1), comm, PETSC_ERR_FILE_UNEXPECTED, "%s: dataset /%s has rank %d, expected %d", fname, name, rnk, ncol > 1 ? 2 : 1);
  SphH5CallAll(comm, H5Sget_simple_extent_dims(space, dims, NULL), fname);
  PetscCheck(rnk == 1 || dims[1] == ncol, comm, PETSC_ERR_FILE_UNEXPECTED, "%s: dataset /%s has %llu columns, expected %llu", fname, name, (unsigned long long)dims[1], (unsigned long long)ncol);
  *nrows = dims[0];
  SphH5CallAll(comm, H5Sclose(space), fname);
  SphH5CallAll(comm, H5Dclose(dset), fname);
  PetscFunctionReturn(0);
}

PetscErrorCode SphH5ReadDataset(MPI_Comm comm, hid_t fid, hid_t dxpl, const char *name, hid_t mtype, hsize_t ncol, hsize_t off, hsize_t n, void *buf, const char *fname)
{
  const int rnk      = ncol > 1 ? 2 : 1;
  hsize_t   mdims[2] = {n, ncol}, start[2] = {off, 0}, nrows;
  hid_t     fspace, mspace, dset;
  double    dummy[3];
  char      msg[SPH_CHECK_MSG_LEN] = "";

  PetscFunctionBeginUser;
  PetscCall(SphH5DatasetRows(comm, fid, name, ncol, &nrows, fname));
  /* each rank reads its own rows: a short dataset fails on the last ranks only */
  if (off + n > nrows) PetscCall(PetscSNPrintf(msg, sizeof(msg), "%s: dataset /%s has %llu rows, reading [%llu, %llu)", fname, name, (unsigned long long)nrows, (unsigned long long)off, (unsigned long long)(off + n)));
  PetscCall(SphCheckCollective(comm, (PetscBool)(off + n > nrows), PETSC_ERR_FILE_UNEXPECTED, msg));
  SphH5CallAll(comm, dset = H5Dopen2(fid, name, H5P_DEFAULT), fname);
  SphH5CallAll(comm, fspace = H5Dget_space(dset), fname);
  SphH5CallAll(comm, mspace = H5Screate_simple(rnk, mdims, NULL), fname);
  PetscCall(SelectRows(fspace, mspace, start, mdims, &buf, dummy, fname));
  if (nrows > 0) SphH5CallAll(comm, H5Dread(dset, mtype, mspace, fspace, dxpl, buf), fname);
  SphH5CallAll(comm, H5Sclose(mspace), fname);
  SphH5CallAll(comm, H5Sclose(fspace), fname);
  SphH5CallAll(comm, H5Dclose(dset), fname);
  PetscFunctionReturn(0);
}

PetscErrorCode SphH5ReadAttribute(MPI_Comm comm, hid_t fid, const char *name, hid_t mtype, void *val, const char *fname)
{
  hid_t attr;

  PetscFunctionBeginUser;
  SphH5CallAll(comm, attr = H5Aopen(fid, name, H5P_DEFAULT), fname);
  SphH5CallAll(comm, H5Aread(attr, mtype, val), fname);
  SphH5CallAll(comm, H5Aclose(attr), fname);
  PetscFunctionReturn(0);
}
