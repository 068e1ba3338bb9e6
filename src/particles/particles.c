#include <sphdem/particles.h>
#include <string.h>
#include <sphdem/options.h>

const char *const SphKindNames[] = {"fluid", "fixed", "moving", "surface"};

/* Spare slots DMSwarm keeps beyond the local size: small, because in 3.18 every point removal
   zeroes the whole spare buffer. */
#define SPH_SWARM_BUFFER 64

typedef struct {
  const char   *name;
  PetscInt      bs;
  PetscDataType type;
} SphFieldSpec;

static const SphFieldSpec sph_fields[] = {
    {SPH_FIELD_POSITION, 3, PETSC_REAL},
    {SPH_FIELD_VELOCITY, 3, PETSC_REAL},
    {SPH_FIELD_DENSITY, 1, PETSC_REAL},
    {SPH_FIELD_MASS, 1, PETSC_REAL},
    {SPH_FIELD_KIND, 1, PETSC_INT},
    /* registered only in scenes with rigid bodies (a scene without them carries no body fields) */
    {SPH_FIELD_BODY, 1, PETSC_INT},
    {SPH_FIELD_BODYOFF, 3, PETSC_REAL},
};
#define SPH_NFIELDS_ALL ((PetscInt)(sizeof(sph_fields) / sizeof(sph_fields[0])))
#define SPH_NFIELDS(ps) ((ps)->with_bodies ? SPH_NFIELDS_ALL : SPH_NFIELDS_ALL - 2)

PetscErrorCode SphParticlesCreate(MPI_Comm comm, PetscBool with_bodies, SphParticles *ps)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ps, sizeof(*ps)));
  ps->comm        = comm;
  ps->with_bodies = with_bodies;
  PetscCallMPI(MPI_Comm_rank(comm, &ps->rank));
  PetscCallMPI(MPI_Comm_size(comm, &ps->size));
  PetscCall(DMCreate(comm, &ps->sw));
  PetscCall(PetscObjectSetName((PetscObject)ps->sw, "particles"));
  PetscCall(DMSetType(ps->sw, DMSWARM));
  PetscCall(DMSetDimension(ps->sw, 3));
  PetscCall(DMSwarmSetType(ps->sw, DMSWARM_BASIC));
  PetscCall(DMSwarmInitializeFieldRegister(ps->sw));
  for (PetscInt f = 0; f < SPH_NFIELDS(ps); f++) PetscCall(DMSwarmRegisterPetscDatatypeField(ps->sw, sph_fields[f].name, sph_fields[f].bs, sph_fields[f].type));
  PetscCall(DMSwarmFinalizeFieldRegister(ps->sw));
  PetscCall(DMSwarmSetLocalSizes(ps->sw, 0, SPH_SWARM_BUFFER));
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesDestroy(SphParticles *ps)
{
  PetscFunctionBeginUser;
  PetscCall(DMDestroy(&ps->sw));
  PetscCall(PetscFree(ps->perm_buf));
  ps->perm_buf_size = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesGetLocalSize(SphParticles *ps, PetscInt *n)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetLocalSize(ps->sw, n));
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesGetGlobalSize(SphParticles *ps, PetscInt *n)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetSize(ps->sw, n));
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesSetLocalSize(SphParticles *ps, PetscInt n)
{
  PetscFunctionBeginUser;
  PetscCheck(!ps->fields_out, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Restore the particle fields before resizing");
  PetscCall(DMSwarmSetLocalSizes(ps->sw, n, SPH_SWARM_BUFFER));
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesGetFields(SphParticles *ps, SphFields *f)
{
  DM            sw = ps->sw;
  PetscDataType t;
  PetscInt      bs;

  PetscFunctionBeginUser;
  PetscCheck(!ps->fields_out, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Particle fields are already checked out");
  PetscCall(DMSwarmGetLocalSize(sw, &f->n));
  PetscCall(DMSwarmGetField(sw, SPH_FIELD_POSITION, NULL, NULL, (void **)&f->x));
  PetscCall(DMSwarmGetField(sw, SPH_FIELD_VELOCITY, NULL, NULL, (void **)&f->v));
  PetscCall(DMSwarmGetField(sw, SPH_FIELD_DENSITY, NULL, NULL, (void **)&f->rho));
  PetscCall(DMSwarmGetField(sw, SPH_FIELD_MASS, NULL, NULL, (void **)&f->m));
  PetscCall(DMSwarmGetField(sw, SPH_FIELD_KIND, NULL, NULL, (void **)&f->kind));
  if (ps->with_bodies) {
    PetscCall(DMSwarmGetField(sw, SPH_FIELD_BODY, NULL, NULL, (void **)&f->body));
    PetscCall(DMSwarmGetField(sw, SPH_FIELD_BODYOFF, NULL, NULL, (void **)&f->xb));
  } else {
    f->body = NULL;
    f->xb   = NULL;
  }
  PetscCall(DMSwarmGetField(sw, DMSwarmField_pid, &bs, &t, (void **)&f->id));
  PetscCheck(t == PETSC_INT64 && bs == 1, PETSC_COMM_SELF, PETSC_ERR_LIB, "DMSwarm_pid is not a PetscInt64 field in this PETSc");
  PetscCall(DMSwarmGetField(sw, DMSwarmField_rank, &bs, &t, (void **)&f->rank));
  PetscCheck(t == PETSC_INT && bs == 1, PETSC_COMM_SELF, PETSC_ERR_LIB, "DMSwarm_rank is not a PetscInt field in this PETSc");
  ps->fields_out = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesRestoreFields(SphParticles *ps, SphFields *f)
{
  DM sw = ps->sw;

  PetscFunctionBeginUser;
  PetscCheck(ps->fields_out, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Particle fields are not checked out");
  PetscCall(DMSwarmRestoreField(sw, SPH_FIELD_POSITION, NULL, NULL, (void **)&f->x));
  PetscCall(DMSwarmRestoreField(sw, SPH_FIELD_VELOCITY, NULL, NULL, (void **)&f->v));
  PetscCall(DMSwarmRestoreField(sw, SPH_FIELD_DENSITY, NULL, NULL, (void **)&f->rho));
  PetscCall(DMSwarmRestoreField(sw, SPH_FIELD_MASS, NULL, NULL, (void **)&f->m));
  PetscCall(DMSwarmRestoreField(sw, SPH_FIELD_KIND, NULL, NULL, (void **)&f->kind));
  if (ps->with_bodies) {
    PetscCall(DMSwarmRestoreField(sw, SPH_FIELD_BODY, NULL, NULL, (void **)&f->body));
    PetscCall(DMSwarmRestoreField(sw, SPH_FIELD_BODYOFF, NULL, NULL, (void **)&f->xb));
  }
  PetscCall(DMSwarmRestoreField(sw, DMSwarmField_pid, NULL, NULL, (void **)&f->id));
  PetscCall(DMSwarmRestoreField(sw, DMSwarmField_rank, NULL, NULL, (void **)&f->rank));
  PetscCall(PetscMemzero(f, sizeof(*f)));
  ps->fields_out = PETSC_FALSE;
  PetscFunctionReturn(0);
}

/* In-place gather data[i] = old data[perm[i]] by following the permutation's cycles, so that a
   reorder needs no second copy of any field (only one bit per particle). */
static PetscErrorCode PermuteField(SphParticles *ps, const char *name, PetscInt n, const PetscInt perm[], unsigned char *seen)
{
  PetscInt      bs;
  PetscDataType t;
  size_t        sz, rec;
  char         *data, tmp[64];

  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetField(ps->sw, name, &bs, &t, (void **)&data));
  PetscCall(PetscDataTypeGetSize(t, &sz));
  rec = sz * (size_t)bs;
  PetscCheck(rec <= sizeof(tmp), PETSC_COMM_SELF, PETSC_ERR_SUP, "Field %s too wide to reorder", name);
  PetscCall(PetscArrayzero(seen, (n + 7) / 8));
  for (PetscInt s = 0; s < n; s++) {
    if ((seen[s >> 3] >> (s & 7)) & 1) continue;
    if (perm[s] == s) continue;
    /* cycle s <- perm[s] <- perm[perm[s]] ... */
    memcpy(tmp, data + rec * (size_t)s, rec);
    PetscInt i = s;
    for (;;) {
      const PetscInt j = perm[i];
      seen[i >> 3] |= (unsigned char)(1u << (i & 7));
      if (j == s) {
        memcpy(data + rec * (size_t)i, tmp, rec);
        break;
      }
      memcpy(data + rec * (size_t)i, data + rec * (size_t)j, rec);
      i = j;
    }
  }
  PetscCall(DMSwarmRestoreField(ps->sw, name, &bs, &t, (void **)&data));
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesPermute(SphParticles *ps, const PetscInt perm[])
{
  PetscInt n;

  PetscFunctionBeginUser;
  PetscCheck(!ps->fields_out, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Restore the particle fields before reordering");
  PetscCall(DMSwarmGetLocalSize(ps->sw, &n));
  if ((size_t)(n + 7) / 8 > ps->perm_buf_size) {
    PetscCall(PetscFree(ps->perm_buf));
    ps->perm_buf_size = (size_t)(1.2 * n + 64) / 8;
    PetscCall(PetscMalloc(ps->perm_buf_size, &ps->perm_buf));
  }
  for (PetscInt f = 0; f < SPH_NFIELDS(ps); f++) PetscCall(PermuteField(ps, sph_fields[f].name, n, perm, ps->perm_buf));
  PetscCall(PermuteField(ps, DMSwarmField_pid, n, perm, ps->perm_buf));
  /* the rank field is the same for every owned particle: nothing to move */
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesMigrate(SphParticles *ps, const PetscInt dest[])
{
  PetscInt n, nremove = 0, *rank, *rm;

  PetscFunctionBeginUser;
  PetscCheck(!ps->fields_out, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Restore the particle fields before migrating");
  PetscCall(DMSwarmGetLocalSize(ps->sw, &n));
  PetscCall(DMSwarmGetField(ps->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  for (PetscInt i = 0; i < n; i++) {
    rank[i] = dest[i];
    if (dest[i] < 0) nremove++;
  }
  PetscCall(DMSwarmRestoreField(ps->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  if (nremove) {
    /* Remove from the highest index down: each removal moves the last (kept) point into the slot. */
    PetscCall(PetscMalloc1(nremove, &rm));
    nremove = 0;
    for (PetscInt i = 0; i < n; i++)
      if (dest[i] < 0) rm[nremove++] = i;
    for (PetscInt r = nremove - 1; r >= 0; r--) PetscCall(DMSwarmRemovePointAtIndex(ps->sw, rm[r]));
    PetscCall(PetscFree(rm));
  }
  PetscCall(DMSwarmMigrate(ps->sw, PETSC_TRUE));
  PetscFunctionReturn(0);
}

/* This rank's block [off, off + n) of N rows spread evenly. */
static void Block(PetscInt64 N, PetscMPIInt rank, PetscMPIInt size, PetscInt64 *off, PetscInt64 *n)
{
  const PetscInt64 q = N / size, r = N % size;
  *n   = q + (rank < r ? 1 : 0);
  *off = rank * q + PetscMin((PetscInt64)rank, r);
}

PetscErrorCode SphParticlesCheckpointSave(SphParticles *ps, SphCheckpointFile *cf)
{
  const hid_t F64 = H5T_IEEE_F64LE, D = H5T_NATIVE_DOUBLE, I64 = H5T_STD_I64LE, NI64 = H5T_NATIVE_INT64, I32 = H5T_STD_I32LE, NI32 = H5T_NATIVE_INT32;
  const char *fname = cf->fname;
  SphFields   f;
  PetscInt64  nloc, off = 0, N;
  int32_t    *ibuf;

  PetscFunctionBeginUser;
  PetscCall(SphParticlesGetFields(ps, &f));
  nloc = f.n;
  PetscCallMPI(MPI_Exscan(&nloc, &off, 1, MPIU_INT64, MPI_SUM, cf->comm));
  if (cf->rank == 0) off = 0;
  PetscCallMPI(MPI_Allreduce(&nloc, &N, 1, MPIU_INT64, MPI_SUM, cf->comm));
  PetscCall(PetscMalloc1(f.n + 1, &ibuf));
  {
    const hsize_t Nh = (hsize_t)N, o = (hsize_t)off, n = (hsize_t)f.n;
    PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "position", F64, D, 3, Nh, o, n, f.x, fname));
    PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "velocity", F64, D, 3, Nh, o, n, f.v, fname));
    PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "density", F64, D, 1, Nh, o, n, f.rho, fname));
    PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "mass", F64, D, 1, Nh, o, n, f.m, fname));
    for (PetscInt i = 0; i < f.n; i++) ibuf[i] = (int32_t)f.kind[i];
    PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "kind", I32, NI32, 1, Nh, o, n, ibuf, fname));
    PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "id", I64, NI64, 1, Nh, o, n, f.id, fname));
    if (f.body) {
      for (PetscInt i = 0; i < f.n; i++) ibuf[i] = (int32_t)f.body[i];
      PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "body", I32, NI32, 1, Nh, o, n, ibuf, fname));
      PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "body_offset", F64, D, 3, Nh, o, n, f.xb, fname));
    }
  }
  PetscCall(PetscFree(ibuf));
  PetscCall(SphParticlesRestoreFields(ps, &f));
  PetscFunctionReturn(0);
}

PetscErrorCode SphParticlesCheckpointLoad(SphParticles *ps, SphCheckpointFile *cf, PetscInt nbodies)
{
  const char *fname = cf->fname;
  hsize_t     N     = 0;
  PetscInt64  off, n;
  int32_t    *ibuf;
  SphFields   f;

  PetscFunctionBeginUser;
  /* an even block per rank; the first domain update sends each particle to its owner */
  PetscCall(SphH5DatasetRows(cf->comm, cf->fid, "position", 3, &N, fname));
  Block((PetscInt64)N, cf->rank, cf->size, &off, &n);
  PetscCall(SphParticlesSetLocalSize(ps, (PetscInt)n));
  PetscCall(SphParticlesGetFields(ps, &f));
  PetscCall(PetscMalloc1(n + 1, &ibuf));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "position", H5T_NATIVE_DOUBLE, 3, (hsize_t)off, (hsize_t)n, f.x, fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "velocity", H5T_NATIVE_DOUBLE, 3, (hsize_t)off, (hsize_t)n, f.v, fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "density", H5T_NATIVE_DOUBLE, 1, (hsize_t)off, (hsize_t)n, f.rho, fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "mass", H5T_NATIVE_DOUBLE, 1, (hsize_t)off, (hsize_t)n, f.m, fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "kind", H5T_NATIVE_INT32, 1, (hsize_t)off, (hsize_t)n, ibuf, fname));
  for (PetscInt64 i = 0; i < n; i++) f.kind[i] = ibuf[i];
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "id", H5T_NATIVE_INT64, 1, (hsize_t)off, (hsize_t)n, f.id, fname));
  if (f.body) {
    PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "body", H5T_NATIVE_INT32, 1, (hsize_t)off, (hsize_t)n, ibuf, fname));
    /* a bad index lies in one rank's share only: every rank raises it, before the next collective read */
    char      msg[SPH_CHECK_MSG_LEN] = "";
    PetscBool bad                    = PETSC_FALSE;
    for (PetscInt64 i = 0; i < n && !bad; i++) {
      bad = (PetscBool)(ibuf[i] < -1 || ibuf[i] >= nbodies);
      if (bad) PetscCall(PetscSNPrintf(msg, sizeof(msg), "-ts_restart %s: particle %lld of body %d, the scene has %" PetscInt_FMT " bodies", fname, (long long)f.id[i], (int)ibuf[i], nbodies));
      f.body[i] = ibuf[i];
    }
    PetscCall(SphCheckCollective(cf->comm, bad, PETSC_ERR_FILE_UNEXPECTED, msg));
    PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "body_offset", H5T_NATIVE_DOUBLE, 3, (hsize_t)off, (hsize_t)n, f.xb, fname));
  }
  for (PetscInt64 i = 0; i < n; i++) f.rank[i] = cf->rank;
  PetscCall(PetscFree(ibuf));
  PetscCall(SphParticlesRestoreFields(ps, &f));
  PetscFunctionReturn(0);
}
