#include <sphdem/halo.h>
#include <sphdem/log.h>

PetscErrorCode SphHaloCreate(MPI_Comm comm, SphHalo *h)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(h, sizeof(*h)));
  h->comm = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &h->rank));
  PetscCallMPI(MPI_Comm_size(comm, &h->size));
  PetscCallMPI(MPI_Type_contiguous(3, MPIU_REAL, &h->vec3));
  PetscCallMPI(MPI_Type_commit(&h->vec3));
  PetscCallMPI(MPI_Type_contiguous(3, MPI_INT32_T, &h->int3));
  PetscCallMPI(MPI_Type_commit(&h->int3));
  PetscFunctionReturn(0);
}

static PetscErrorCode HaloFreeTopology(SphHalo *h)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree3(h->bcell, h->boff, h->bnbr));
  PetscCall(PetscFree3(h->nbr, h->scount, h->rcount));
  h->nbcell = h->nnbr = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphHaloDestroy(SphHalo *h)
{
  PetscFunctionBeginUser;
  PetscCall(HaloFreeTopology(h));
  PetscCall(PetscFree3(h->x, h->v, h->rho));
  PetscCall(PetscFree4(h->m, h->kind, h->cell, h->id));
  PetscCall(PetscFree(h->body));
  PetscCall(PetscFree(h->sendbuf));
  PetscCall(PetscFree(h->recvbuf));
  PetscCall(PetscSFDestroy(&h->sf));
  if (h->vec3 != MPI_DATATYPE_NULL && h->vec3) PetscCallMPI(MPI_Type_free(&h->vec3));
  if (h->int3 != MPI_DATATYPE_NULL && h->int3) PetscCallMPI(MPI_Type_free(&h->int3));
  PetscFunctionReturn(0);
}

PetscErrorCode SphHaloSetUpTopology(SphHalo *h, const SphGrid *g)
{
  PetscInt  *slot, nb = 0, ne = 0;
  PetscBool *isnbr;

  PetscFunctionBeginUser;
  PetscCall(HaloFreeTopology(h));
  PetscCall(PetscCalloc1(h->size, &isnbr));
  /* first pass: count boundary cells and their (cell, rank) edges; mark neighbour ranks */
  for (PetscInt c = 0; c < g->ncells; c++) {
    if (g->owner[c] != h->rank) continue;
    PetscInt e = 0;
    for (PetscInt s = 0; s < 27; s++) {
      PetscInt o = g->owner[c + g->full[s]];
      if (o >= 0 && o != h->rank && !isnbr[o]) { isnbr[o] = PETSC_TRUE; }
      if (o >= 0 && o != h->rank) e++;
    }
    if (e) {
      nb++;
      ne += e;
    }
  }
  PetscCall(PetscMalloc1(h->size, &slot));
  h->nnbr = 0;
  for (PetscMPIInt r = 0; r < h->size; r++)
    if (isnbr[r]) h->nnbr++;
  PetscCall(PetscMalloc3(h->nnbr, &h->nbr, h->nnbr, &h->scount, h->nnbr, &h->rcount));
  h->nnbr = 0;
  for (PetscMPIInt r = 0; r < h->size; r++) {
    slot[r] = -1;
    if (isnbr[r]) {
      slot[r]           = h->nnbr;
      h->nbr[h->nnbr++] = r;
    }
  }
  PetscCall(PetscMalloc3(nb, &h->bcell, nb + 1, &h->boff, PetscMax(ne, 1), &h->bnbr));
  /* second pass: each boundary cell with its distinct destination slots */
  h->nbcell  = 0;
  h->boff[0] = 0;
  for (PetscInt c = 0; c < g->ncells; c++) {
    if (g->owner[c] != h->rank) continue;
    PetscInt b0 = h->boff[h->nbcell], e = b0;
    for (PetscInt s = 0; s < 27; s++) {
      PetscInt o = g->owner[c + g->full[s]], dup = 0;
      if (o < 0 || o == h->rank) continue;
      for (PetscInt q = b0; q < e; q++)
        if (h->bnbr[q] == slot[o]) dup = 1;
      if (!dup) h->bnbr[e++] = slot[o];
    }
    if (e > b0) {
      h->bcell[h->nbcell++] = c;
      h->boff[h->nbcell]    = e;
    }
  }
  PetscCall(PetscFree(slot));
  PetscCall(PetscFree(isnbr));
  PetscFunctionReturn(0);
}

static PetscErrorCode HaloReserve(SphHalo *h, PetscInt ng, PetscBool bodies)
{
  PetscFunctionBeginUser;
  if (ng <= h->cap && (!bodies || h->body)) PetscFunctionReturn(0);
  PetscCall(PetscFree3(h->x, h->v, h->rho));
  PetscCall(PetscFree4(h->m, h->kind, h->cell, h->id));
  PetscCall(PetscFree(h->body));
  h->cap = ng + ng / 10 + 64;
  PetscCall(PetscMalloc3(3 * h->cap, &h->x, 3 * h->cap, &h->v, h->cap, &h->rho));
  PetscCall(PetscMalloc4(h->cap, &h->m, h->cap, &h->kind, h->cap, &h->cell, h->cap, &h->id));
  if (bodies) PetscCall(PetscMalloc1(h->cap, &h->body));
  PetscFunctionReturn(0);
}

PetscErrorCode SphHaloBuild(SphHalo *h, SphGrid *g, const SphFields *f)
{
  PetscInt          nsend = 0, nrecv = 0, *soff, *roff;
  MPI_Request      *req;
  PetscSFNode      *remote;
  const PetscMPIInt tag = 7301;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_HaloBuild, 0, 0, 0, 0));
  PetscCall(PetscSFDestroy(&h->sf));
  /* what goes to each neighbour: every particle of each boundary cell, cells in ascending order */
  for (PetscInt q = 0; q < h->nnbr; q++) h->scount[q] = 0;
  for (PetscInt b = 0; b < h->nbcell; b++) {
    PetscInt cnt = g->count[h->bcell[b]];
    for (PetscInt e = h->boff[b]; e < h->boff[b + 1]; e++) h->scount[h->bnbr[e]] += cnt;
  }
  PetscCall(PetscMalloc3(h->nnbr + 1, &soff, h->nnbr + 1, &roff, 2 * h->nnbr + 1, &req));
  soff[0] = 0;
  for (PetscInt q = 0; q < h->nnbr; q++) soff[q + 1] = soff[q] + h->scount[q];
  nsend = soff[h->nnbr];
  /* counts first: the neighbour relation is symmetric, so both sides know whom to talk to */
  for (PetscInt q = 0; q < h->nnbr; q++) PetscCallMPI(MPI_Irecv(&h->rcount[q], 1, MPIU_INT, h->nbr[q], tag, h->comm, &req[q]));
  for (PetscInt q = 0; q < h->nnbr; q++) PetscCallMPI(MPI_Isend(&h->scount[q], 1, MPIU_INT, h->nbr[q], tag, h->comm, &req[h->nnbr + q]));
  /* pack (index, cell) while the counts travel */
  if (2 * nsend > h->sendcap || !h->sendbuf) {
    PetscCall(PetscFree(h->sendbuf));
    h->sendcap = 2 * nsend + nsend / 5 + 64;
    PetscCall(PetscMalloc1(h->sendcap, &h->sendbuf));
  }
  {
    PetscInt *fill;
    PetscCall(PetscMalloc1(h->nnbr + 1, &fill));
    for (PetscInt q = 0; q < h->nnbr; q++) fill[q] = soff[q];
    for (PetscInt b = 0; b < h->nbcell; b++) {
      PetscInt c = h->bcell[b], s0 = g->start[c], cnt = g->count[c];
      for (PetscInt e = h->boff[b]; e < h->boff[b + 1]; e++) {
        PetscInt q = h->bnbr[e];
        for (PetscInt i = 0; i < cnt; i++) {
          h->sendbuf[2 * fill[q]]     = s0 + i;
          h->sendbuf[2 * fill[q] + 1] = c;
          fill[q]++;
        }
      }
    }
    PetscCall(PetscFree(fill));
  }
  PetscCallMPI(MPI_Waitall(2 * h->nnbr, req, MPI_STATUSES_IGNORE));
  roff[0] = 0;
  for (PetscInt q = 0; q < h->nnbr; q++) roff[q + 1] = roff[q] + h->rcount[q];
  nrecv = roff[h->nnbr];
  if (2 * nrecv > h->recvcap || !h->recvbuf) {
    PetscCall(PetscFree(h->recvbuf));
    h->recvcap = 2 * nrecv + nrecv / 5 + 64;
    PetscCall(PetscMalloc1(h->recvcap, &h->recvbuf));
  }
  for (PetscInt q = 0; q < h->nnbr; q++) PetscCallMPI(MPI_Irecv(h->recvbuf + 2 * roff[q], (PetscMPIInt)(2 * h->rcount[q]), MPIU_INT, h->nbr[q], tag + 1, h->comm, &req[q]));
  for (PetscInt q = 0; q < h->nnbr; q++) PetscCallMPI(MPI_Isend(h->sendbuf + 2 * soff[q], (PetscMPIInt)(2 * h->scount[q]), MPIU_INT, h->nbr[q], tag + 1, h->comm, &req[h->nnbr + q]));
  PetscCallMPI(MPI_Waitall(2 * h->nnbr, req, MPI_STATUSES_IGNORE));

  /* Ghosts in arrival order: each sender's stream is sorted by cell and a cell has one owner, so
     every ghost cell is one contiguous run. */
  PetscCall(HaloReserve(h, nrecv, f->body ? PETSC_TRUE : PETSC_FALSE));
  h->ng = nrecv;
  PetscCall(PetscMalloc1(nrecv, &remote));
  for (PetscInt q = 0; q < h->nnbr; q++)
    for (PetscInt k = roff[q]; k < roff[q + 1]; k++) {
      remote[k].rank  = h->nbr[q];
      remote[k].index = h->recvbuf[2 * k];
      h->cell[k]      = h->recvbuf[2 * k + 1];
    }
  PetscCall(PetscSFCreate(h->comm, &h->sf));
  PetscCall(PetscSFSetGraph(h->sf, f->n, nrecv, NULL, PETSC_COPY_VALUES, remote, PETSC_OWN_POINTER));
  PetscCall(PetscSFSetUp(h->sf));
  PetscCall(PetscFree3(soff, roff, req));
  h->nsent = (PetscLogDouble)nsend;

  PetscCall(PetscSFBcastBegin(h->sf, MPIU_REAL, f->m, h->m, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(h->sf, MPIU_INT, f->kind, h->kind, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(h->sf, MPIU_INT64, f->id, h->id, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(h->sf, MPIU_REAL, f->m, h->m, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(h->sf, MPIU_INT, f->kind, h->kind, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(h->sf, MPIU_INT64, f->id, h->id, MPI_REPLACE));
  if (f->body) {
    PetscCall(PetscSFBcastBegin(h->sf, MPIU_INT, f->body, h->body, MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(h->sf, MPIU_INT, f->body, h->body, MPI_REPLACE));
  }
  PetscCall(SphGridAddSortedSet(g, h->ng, h->cell, PETSC_FALSE));
  PetscCall(PetscLogEventEnd(SPH_HaloBuild, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

static PetscErrorCode BcastVec3(SphHalo *h, const PetscReal *owned, PetscReal *ghosts)
{
  PetscFunctionBeginUser;
  PetscCall(PetscSFBcastBegin(h->sf, h->vec3, owned, ghosts, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(h->sf, h->vec3, owned, ghosts, MPI_REPLACE));
  PetscFunctionReturn(0);
}

static PetscErrorCode BcastDensity(SphHalo *h, const SphFields *f)
{
  PetscFunctionBeginUser;
  PetscCall(PetscSFBcastBegin(h->sf, MPIU_REAL, f->rho, h->rho, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(h->sf, MPIU_REAL, f->rho, h->rho, MPI_REPLACE));
  PetscFunctionReturn(0);
}

PetscErrorCode SphHaloUpdate(SphHalo *h, const SphFields *f)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_HaloUpdate, 0, 0, 0, 0));
  /* One field at a time: PetscSF keeps a pair of pack buffers per operation in flight, so four
     overlapping broadcasts would hold four times the ghost data in buffers. */
  PetscCall(BcastVec3(h, f->x, h->x));
  PetscCall(BcastVec3(h, f->v, h->v));
  PetscCall(BcastDensity(h, f));
  PetscCall(PetscLogEventEnd(SPH_HaloUpdate, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SphHaloUpdateDensity(SphHalo *h, const SphFields *f)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_HaloUpdate, 0, 0, 0, 0));
  PetscCall(BcastDensity(h, f));
  PetscCall(PetscLogEventEnd(SPH_HaloUpdate, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* Owned values (one unit of type t per particle) to the ghosts of the last build. */
static PetscErrorCode HaloBcast(SphHalo *h, MPI_Datatype t, const void *owned, void *ghosts)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_HaloUpdate, 0, 0, 0, 0));
  PetscCall(PetscSFBcastBegin(h->sf, t, owned, ghosts, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(h->sf, t, owned, ghosts, MPI_REPLACE));
  PetscCall(PetscLogEventEnd(SPH_HaloUpdate, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SphHaloBcastReal(SphHalo *h, const PetscReal *owned, PetscReal *ghosts)
{
  return HaloBcast(h, MPIU_REAL, owned, ghosts);
}

PetscErrorCode SphHaloBcastReal3(SphHalo *h, const PetscReal *owned, PetscReal *ghosts)
{
  return HaloBcast(h, h->vec3, owned, ghosts);
}

PetscErrorCode SphHaloBcastInt3(SphHalo *h, const int32_t *owned, int32_t *ghosts)
{
  return HaloBcast(h, h->int3, owned, ghosts);
}
