/* Checkpoint part of the bodies (bodies.h): each body's state and its last force totals. The state
   is replicated, so rank 0 writes the rows and the others take part with none. */
#include <sphdem/bodies.h>

#define SPH_BODY_STATE_NCOL 16 /* x[3] q[4] v[3] w[3] L[3] */
#define SPH_BODY_FORCE_NCOL 12 /* Ff[3] Tf[3] Fc[3] Tc[3] */

PetscErrorCode SphBodiesCheckpointSave(SphBodies *bs, SphCheckpointFile *cf)
{
  const int64_t nb   = bs->n;
  const hsize_t mine = cf->rank == 0 ? 1 : 0;
  PetscReal    *st, *fo;

  PetscFunctionBeginUser;
  PetscCall(SphH5WriteAttribute(cf->fid, "nbodies", H5T_STD_I64LE, H5T_NATIVE_INT64, &nb, cf->fname));
  if (!bs->n) PetscFunctionReturn(0);
  PetscCall(PetscMalloc2(SPH_BODY_STATE_NCOL * bs->n, &st, SPH_BODY_FORCE_NCOL * bs->n, &fo));
  for (PetscInt k = 0; k < bs->n; k++) {
    const SphBody *b = &bs->b[k];
    PetscReal     *s = st + SPH_BODY_STATE_NCOL * k, *q = fo + SPH_BODY_FORCE_NCOL * k;
    for (int d = 0; d < 3; d++) {
      s[d]      = b->x[d];
      s[7 + d]  = b->v[d];
      s[10 + d] = b->w[d];
      s[13 + d] = b->L[d];
    }
    for (int d = 0; d < 4; d++) s[3 + d] = b->q[d];
    for (int d = 0; d < 3; d++) {
      q[d]     = bs->Ff[3 * k + d];
      q[3 + d] = bs->Tf[3 * k + d];
      q[6 + d] = bs->Fc[3 * k + d];
      q[9 + d] = bs->Tc[3 * k + d];
    }
  }
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "body_state", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, SPH_BODY_STATE_NCOL, (hsize_t)bs->n, 0, mine * bs->n, st, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "body_force", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, SPH_BODY_FORCE_NCOL, (hsize_t)bs->n, 0, mine * bs->n, fo, cf->fname));
  PetscCall(PetscFree2(st, fo));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodiesCheckpointLoad(SphBodies *bs, SphCheckpointFile *cf)
{
  int64_t    nb;
  PetscReal *st, *fo;

  PetscFunctionBeginUser;
  PetscCall(SphH5ReadAttribute(cf->comm, cf->fid, "nbodies", H5T_NATIVE_INT64, &nb, cf->fname));
  PetscCheck(nb == bs->n, cf->comm, PETSC_ERR_ARG_INCOMP, "-ts_restart %s: the checkpoint has %lld bodies, the options -body_count %" PetscInt_FMT ": restart with the run's own options", cf->fname, (long long)nb, bs->n);
  if (!bs->n) PetscFunctionReturn(0);
  PetscCall(PetscMalloc2(SPH_BODY_STATE_NCOL * bs->n, &st, SPH_BODY_FORCE_NCOL * bs->n, &fo));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "body_state", H5T_NATIVE_DOUBLE, SPH_BODY_STATE_NCOL, 0, (hsize_t)bs->n, st, cf->fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "body_force", H5T_NATIVE_DOUBLE, SPH_BODY_FORCE_NCOL, 0, (hsize_t)bs->n, fo, cf->fname));
  for (PetscInt k = 0; k < bs->n; k++) {
    SphBody         *b = &bs->b[k];
    const PetscReal *s = st + SPH_BODY_STATE_NCOL * k, *q = fo + SPH_BODY_FORCE_NCOL * k;
    PetscCall(SphBodySetState(b, s, s + 3, s + 7, s + 10));
    for (int d = 0; d < 3; d++) b->L[d] = s[13 + d]; /* exactly, not recomputed from w */
    for (int d = 0; d < 3; d++) {
      bs->Ff[3 * k + d] = q[d];
      bs->Tf[3 * k + d] = q[3 + d];
      bs->Fc[3 * k + d] = q[6 + d];
      bs->Tc[3 * k + d] = q[9 + d];
      bs->F[3 * k + d]  = q[d] + q[6 + d];
      bs->T[3 * k + d]  = q[3 + d] + q[9 + d];
    }
  }
  PetscCall(PetscFree2(st, fo));
  PetscFunctionReturn(0);
}
