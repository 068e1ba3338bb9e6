#include <sphdem/contact.h>
#include <sphdem/vec3.h>
#include <sphdem/log.h>
#include <stdlib.h>
#include <sphdem/options.h>

const char *const SphContactDampings[] = {"restitution", "eq13", "SphContactDamping", "SPH_CONTACT_DAMPING_", NULL};

/* Binary search: the slot of key, or -(insertion slot) - 1. */
static PetscInt Find(PetscInt n, const PetscInt64 key[], PetscInt64 k)
{
  PetscInt lo = 0, hi = n;
  while (lo < hi) {
    const PetscInt mid = lo + (hi - lo) / 2;
    if (key[mid] < k) lo = mid + 1;
    else hi = mid;
  }
  return lo < n && key[lo] == k ? lo : -lo - 1;
}

/* ---------------------------------------------------------------------------------------------
   Patch lists. */
PetscErrorCode SphPatchListClear(SphPatchList *l)
{
  PetscFunctionBeginUser;
  l->n    = 0;
  l->last = -1;
  PetscFunctionReturn(0);
}

static PetscErrorCode PatchListReserve(SphPatchList *l, PetscInt n)
{
  PetscFunctionBeginUser;
  if (n > l->cap) {
    const PetscInt cap = PetscMax(n, 2 * l->cap + 16);
    PetscInt64    *key;
    SphPatchSums  *s;
    PetscCall(PetscMalloc2(cap, &key, cap, &s));
    if (l->n) {
      PetscCall(PetscArraycpy(key, l->key, l->n));
      PetscCall(PetscArraycpy(s, l->s, l->n));
    }
    PetscCall(PetscFree2(l->key, l->s));
    l->key = key;
    l->s   = s;
    l->cap = cap;
  }
  PetscFunctionReturn(0);
}

/* The slot of patch key, inserted (zeroed) if new. */
static PetscErrorCode PatchListSlot(SphPatchList *l, PetscInt64 k, PetscInt *slot)
{
  PetscInt i;

  PetscFunctionBeginUser;
  if (l->last >= 0 && l->last < l->n && l->key[l->last] == k) i = l->last;
  else {
    i = Find(l->n, l->key, k);
    if (i < 0) {
      i = -i - 1;
      PetscCall(PatchListReserve(l, l->n + 1));
      if (i < l->n) {
        PetscCall(PetscArraymove(l->key + i + 1, l->key + i, l->n - i));
        PetscCall(PetscArraymove(l->s + i + 1, l->s + i, l->n - i));
      }
      l->key[i] = k;
      PetscCall(PetscMemzero(&l->s[i], sizeof(SphPatchSums)));
      l->n++;
    }
    l->last = i;
  }
  *slot = i;
  PetscFunctionReturn(0);
}

PetscErrorCode SphPatchListAdd(SphPatchList *l, PetscInt a, PetscInt b, PetscReal d, const PetscReal n[3], const PetscReal x[3])
{
  const PetscReal sg = a < b ? 1.0 : -1.0;
  PetscInt        i;

  PetscFunctionBeginUser;
  if (!(d > 0)) PetscFunctionReturn(0);
  PetscCheck(a != b && a >= 0 && b >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "A contact patch needs two different partners >= 0, got %" PetscInt_FMT " and %" PetscInt_FMT, a, b);
  PetscCall(PatchListSlot(l, a < b ? SphPatchKey(a, b) : SphPatchKey(b, a), &i));
  {
    const PetscReal ns[3] = {sg * n[0], sg * n[1], sg * n[2]};
    SphPatchSumsAdd(&l->s[i], d, ns, x);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphPatchListAddSums(SphPatchList *l, PetscInt64 key, const SphPatchSums *t)
{
  PetscInt i;

  PetscFunctionBeginUser;
  PetscCall(PatchListSlot(l, key, &i));
  SphPatchSumsMerge(&l->s[i], t);
  PetscFunctionReturn(0);
}

typedef struct {
  PetscInt64   key;
  PetscMPIInt  rank;
  SphPatchSums s;
} PatchEntry;

static int ComparePatchEntries(const void *p, const void *q)
{
  const PatchEntry *a = (const PatchEntry *)p, *b = (const PatchEntry *)q;
  if (a->key != b->key) return a->key < b->key ? -1 : 1;
  return (a->rank > b->rank) - (a->rank < b->rank);
}

PetscErrorCode SphPatchListReduce(SphPatchList *l, MPI_Comm comm)
{
  const int   nr = (int)(sizeof(SphPatchSums) / sizeof(PetscReal));
  PetscMPIInt size, n = (PetscMPIInt)l->n, *cnt, *off, *cntr, *offr;
  PetscInt64 *key;
  PetscReal  *val;
  PatchEntry *e;
  PetscInt    total = 0, m = 0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  l->last = -1;
  if (size == 1) PetscFunctionReturn(0);
  PetscCall(PetscMalloc4(size, &cnt, size, &off, size, &cntr, size, &offr));
  PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, cnt, 1, MPI_INT, comm));
  for (PetscMPIInt r = 0; r < size; r++) {
    off[r]  = (PetscMPIInt)total;
    cntr[r] = nr * cnt[r];
    offr[r] = nr * off[r];
    total += cnt[r];
  }
  PetscCheck(nr * total < PETSC_MPI_INT_MAX, comm, PETSC_ERR_SUP, "Too many contact patches (%" PetscInt_FMT ") for one exchange", total);
  PetscCall(PetscMalloc3(total, &key, nr * total, &val, total, &e));
  PetscCallMPI(MPI_Allgatherv(l->key, n, MPIU_INT64, key, cnt, off, MPIU_INT64, comm));
  PetscCallMPI(MPI_Allgatherv((PetscReal *)l->s, nr * n, MPIU_REAL, val, cntr, offr, MPIU_REAL, comm));
  for (PetscMPIInt r = 0; r < size; r++)
    for (PetscMPIInt i = 0; i < cnt[r]; i++) {
      const PetscInt j = off[r] + i;
      e[j].key         = key[j];
      e[j].rank        = r;
      PetscCall(PetscMemcpy(&e[j].s, val + nr * j, sizeof(SphPatchSums)));
    }
  /* a total order (key, rank): the same sums in the same order on every rank */
  qsort(e, (size_t)total, sizeof(PatchEntry), ComparePatchEntries);
  PetscCall(PatchListReserve(l, total));
  for (PetscInt j = 0; j < total; j++) {
    if (m == 0 || l->key[m - 1] != e[j].key) {
      l->key[m] = e[j].key;
      l->s[m++] = e[j].s;
    } else SphPatchSumsMerge(&l->s[m - 1], &e[j].s);
  }
  l->n = m;
  PetscCall(PetscFree3(key, val, e));
  PetscCall(PetscFree4(cnt, off, cntr, offr));
  PetscFunctionReturn(0);
}

PetscErrorCode SphPatchListDestroy(SphPatchList *l)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(l->key, l->s));
  l->n = l->cap = 0;
  l->last       = -1;
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------------
   Tangential history. */
void SphContactHistoryGet(const SphContactHistory *h, PetscInt64 key, PetscReal xi[3])
{
  const PetscInt i = Find(h->n, h->key, key);
  for (int d = 0; d < 3; d++) xi[d] = i >= 0 ? h->xi[3 * i + d] : 0;
}

PetscErrorCode SphContactHistoryBeginEvaluation(SphContactHistory *h)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < h->n; i++) h->seen[i] = PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactHistorySet(SphContactHistory *h, PetscInt64 key, const PetscReal next[3])
{
  PetscInt i = Find(h->n, h->key, key);

  PetscFunctionBeginUser;
  if (i < 0) {
    i = -i - 1;
    if (h->n == h->cap) {
      const PetscInt cap = 2 * h->cap + 16;
      PetscInt64    *key;
      PetscReal     *xi, *nx;
      PetscBool     *seen;
      PetscCall(PetscMalloc4(cap, &key, 3 * cap, &xi, 3 * cap, &nx, cap, &seen));
      if (h->n) {
        PetscCall(PetscArraycpy(key, h->key, h->n));
        PetscCall(PetscArraycpy(xi, h->xi, 3 * h->n));
        PetscCall(PetscArraycpy(nx, h->next, 3 * h->n));
        PetscCall(PetscArraycpy(seen, h->seen, h->n));
      }
      PetscCall(PetscFree4(h->key, h->xi, h->next, h->seen));
      h->key  = key;
      h->xi   = xi;
      h->next = nx;
      h->seen = seen;
      h->cap  = cap;
    }
    if (i < h->n) {
      PetscCall(PetscArraymove(h->key + i + 1, h->key + i, h->n - i));
      PetscCall(PetscArraymove(h->xi + 3 * (i + 1), h->xi + 3 * i, 3 * (h->n - i)));
      PetscCall(PetscArraymove(h->next + 3 * (i + 1), h->next + 3 * i, 3 * (h->n - i)));
      PetscCall(PetscArraymove(h->seen + i + 1, h->seen + i, h->n - i));
    }
    h->key[i] = key;
    for (int d = 0; d < 3; d++) h->xi[3 * i + d] = 0;
    h->n++;
  }
  for (int d = 0; d < 3; d++) h->next[3 * i + d] = next[d];
  h->seen[i] = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactHistoryCommit(SphContactHistory *h)
{
  PetscInt m = 0;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < h->n; i++) {
    if (!h->seen[i]) continue;
    h->key[m] = h->key[i];
    for (int d = 0; d < 3; d++) h->xi[3 * m + d] = h->next[3 * i + d];
    h->seen[m++] = PETSC_FALSE;
  }
  h->n = m;
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactHistoryDestroy(SphContactHistory *h)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree4(h->key, h->xi, h->next, h->seen));
  h->n = h->cap = 0;
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------------
   The law. */
/* Restitution of the clipped linear spring-dashpot of damping ratio z (Schwager & Poeschel 2007). */
static PetscReal ClippedRestitution(PetscReal z)
{
  if (z <= 0) return 1;
  if (z < 1) return PetscExpReal(-z / PetscSqrtReal(1 - z * z) * (PETSC_PI - 2 * PetscAsinReal(z)));
  if (z == 1) return PetscExpReal(-2.0);
  {
    const PetscReal q = PetscSqrtReal(z * z - 1);
    return PetscPowReal((z - q) / (z + q), z / q);
  }
}

PetscReal SphContactDampingRatio(SphContactDamping rule, PetscReal e)
{
  const PetscReal le = PetscLogReal(e);

  if (e >= 1) return 0;
  if (rule == SPH_CONTACT_DAMPING_EQ13) return -le / PetscSqrtReal(le * le + PETSC_PI * PETSC_PI); /* eq. 13 */
  {
    /* ClippedRestitution decreases from 1 (z = 0) to 0 (z -> inf): bisection */
    PetscReal lo = 0, hi = 1;
    while (ClippedRestitution(hi) > e) hi *= 2;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; it++) {
      const PetscReal mid = 0.5 * (lo + hi);
      if (ClippedRestitution(mid) > e) lo = mid;
      else hi = mid;
    }
    return 0.5 * (lo + hi);
  }
}

PetscErrorCode SphContactSetFromOptions(SphContact *c, MPI_Comm comm)
{
  PetscBool set_kn, set_e, set_mu;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(c, sizeof(*c)));
  c->damping = SPH_CONTACT_DAMPING_RESTITUTION;
  c->wall_kn = c->wall_e = c->wall_mu = -1;
  PetscOptionsBegin(comm, NULL, "Contact (DEM) options", NULL);
  PetscCall(
      PetscOptionsEnum("-contact_damping", "Normal damping: restitution (the clipped law rebounds at e) or eq13 (the paper's eq. 13 as printed)", "SphContactSetFromOptions", SphContactDampings, (PetscEnum)c->damping, (PetscEnum *)&c->damping, NULL));
  PetscCall(SphOptionsReal("-wall_kn", "Body-wall normal stiffness kn [N/m] (default: each body's own)", "SphContactSetFromOptions", c->wall_kn, &c->wall_kn, &set_kn));
  PetscCall(SphOptionsReal("-wall_restitution", "Body-wall restitution coefficient, in (0, 1] (default: each body's own)", "SphContactSetFromOptions", c->wall_e, &c->wall_e, &set_e));
  PetscCall(SphOptionsReal("-wall_friction", "Body-wall friction coefficient, >= 0 (default: each body's own)", "SphContactSetFromOptions", c->wall_mu, &c->wall_mu, &set_mu));
  PetscOptionsEnd();
  PetscCheck(!set_kn || (c->wall_kn > 0 && PetscIsNormalReal(c->wall_kn)), comm, PETSC_ERR_ARG_OUTOFRANGE, "-wall_kn must be positive [N/m], got %g", (double)c->wall_kn);
  PetscCheck(!set_e || (c->wall_e > 0 && c->wall_e <= 1), comm, PETSC_ERR_ARG_OUTOFRANGE, "-wall_restitution must be in (0, 1], got %g", (double)c->wall_e);
  PetscCheck(!set_mu || (c->wall_mu >= 0 && PetscIsNormalReal(c->wall_mu + 1)), comm, PETSC_ERR_ARG_OUTOFRANGE, "-wall_friction must be >= 0, got %g", (double)c->wall_mu);
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactSetUp(SphContact *c, PetscInt nbodies, const SphBody bodies[])
{
  PetscFunctionBeginUser;
  PetscCheck(nbodies >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Number of bodies must be >= 0, got %" PetscInt_FMT, nbodies);
  PetscCall(PetscFree(c->zeta));
  PetscCall(PetscMalloc1(nbodies + 1, &c->zeta));
  c->nbodies = nbodies;
  for (PetscInt i = 0; i < nbodies; i++) {
    PetscCheck(bodies[i].mass > 0 && bodies[i].kn > 0 && bodies[i].e > 0 && bodies[i].e <= 1 && bodies[i].mu >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
               "Body %" PetscInt_FMT " needs a mass and a contact material (kn %g > 0, e %g in (0, 1], mu %g >= 0)", i, (double)bodies[i].kn, (double)bodies[i].e, (double)bodies[i].mu);
    c->zeta[i] = SphContactDampingRatio(c->damping, bodies[i].e);
  }
  c->zeta[nbodies] = c->wall_e > 0 ? SphContactDampingRatio(c->damping, c->wall_e) : 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactView(const SphContact *c, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "Contact (multisphere DEM, eqs. 11-15, one force per patch): damping %s\n", SphContactDampings[c->damping]));
  if (c->wall_kn > 0) PetscCall(PetscViewerASCIIPrintf(viewer, "  wall kn %g N/m\n", (double)c->wall_kn));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "  wall kn: each body's own\n"));
  if (c->wall_e > 0) PetscCall(PetscViewerASCIIPrintf(viewer, "  wall restitution %g (damping ratio %g)\n", (double)c->wall_e, (double)SphContactDampingRatio(c->damping, c->wall_e)));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "  wall restitution: each body's own\n"));
  if (c->wall_mu >= 0) PetscCall(PetscViewerASCIIPrintf(viewer, "  wall friction %g\n", (double)c->wall_mu));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "  wall friction: each body's own\n"));
  PetscCall(PetscViewerASCIIPrintf(viewer, "  %" PetscInt_FMT " patch histories held\n", c->hist.n));
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactDestroy(SphContact *c)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(c->zeta));
  PetscCall(SphContactHistoryDestroy(&c->hist));
  PetscFunctionReturn(0);
}

/* Translational inverse mass: 0 if the three translations are fixed (the body is driven). */
static PetscReal InverseMass(const SphBody *b)
{
  return b->fixed[SPH_DOF_X] && b->fixed[SPH_DOF_Y] && b->fixed[SPH_DOF_Z] ? 0 : 1 / b->mass;
}

void SphContactPairMaterial(const SphContact *c, const SphBody bodies[], PetscInt a, PetscInt b, PetscReal *kn, PetscReal *mu, PetscReal *zeta, PetscReal *mstar)
{
  const SphBody *A = &bodies[a];
  PetscReal      im;

  if (b < c->nbodies) {
    const SphBody *B = &bodies[b];
    *kn              = 2 * A->kn * B->kn / (A->kn + B->kn);
    *mu              = PetscMin(A->mu, B->mu);
    *zeta            = PetscMax(c->zeta[a], c->zeta[b]); /* zeta decreases with e: the zeta of min(eA, eB) */
    im               = InverseMass(A) + InverseMass(B);
  } else {
    *kn   = c->wall_kn > 0 ? c->wall_kn : A->kn;
    *mu   = c->wall_mu >= 0 ? c->wall_mu : A->mu;
    *zeta = c->wall_e > 0 ? c->zeta[c->nbodies] : c->zeta[a];
    im    = InverseMass(A);
  }
  *mstar = im > 0 ? 1 / im : PETSC_MAX_REAL;
}

PetscErrorCode SphContactTimeScale(const SphContact *c, PetscInt nbodies, const SphBody bodies[], PetscBool walls, PetscReal *tc)
{
  PetscReal om2 = 0, kn, mu, z, ms;

  PetscFunctionBeginUser;
  PetscCheck(nbodies == c->nbodies, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "SphContactTimeScale: %" PetscInt_FMT " bodies, but SphContactSetUp had %" PetscInt_FMT, nbodies, c->nbodies);
  for (PetscInt a = 0; a < nbodies; a++) {
    for (PetscInt b = a + 1; b < nbodies; b++) {
      SphContactPairMaterial(c, bodies, a, b, &kn, &mu, &z, &ms);
      if (ms < PETSC_MAX_REAL) om2 = PetscMax(om2, kn / ms);
    }
    if (walls) {
      SphContactPairMaterial(c, bodies, a, nbodies, &kn, &mu, &z, &ms);
      if (ms < PETSC_MAX_REAL) om2 = PetscMax(om2, kn / ms);
    }
  }
  *tc = om2 > 0 ? PETSC_PI / PetscSqrtReal(om2) : PETSC_MAX_REAL;
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactPatchForce(const SphContact *c, const SphBody bodies[], PetscInt a, PetscInt b, const SphPatchSums *s, const PetscReal xi_n[3], PetscReal tau, PetscReal dt, SphContactForce *f)
{
  const SphBody *A = &bodies[a], *B = b < c->nbodies ? &bodies[b] : NULL;
  PetscReal      kn, mu, zeta, ms, kt, etan, etat, nn, vA[3], vB[3] = {0, 0, 0}, vr[3], vt[3], xi0[3], x2, p2, Ft[3], ft2;

  PetscFunctionBeginUser;
  PetscCheck(a >= 0 && a < b && a < c->nbodies, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Contact patch (%" PetscInt_FMT ", %" PetscInt_FMT "): need a body a < b", a, b);
  PetscCheck(s->w > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Contact patch (%" PetscInt_FMT ", %" PetscInt_FMT ") has no overlap", a, b);
  SphContactPairMaterial(c, bodies, a, b, &kn, &mu, &zeta, &ms);
  PetscCheck(ms < PETSC_MAX_REAL, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Contact patch (%" PetscInt_FMT ", %" PetscInt_FMT ") between two bodies with fixed translations", a, b);
  kt   = 2.0 / 7.0 * kn;
  etan = 2 * zeta * PetscSqrtReal(ms * kn);             /* eq. 13 */
  etat = 2 * zeta * PetscSqrtReal(2.0 / 7.0 * ms * kt); /* eq. 15, m = 2/7 m* */
  /* body-level geometry */
  nn = PetscSqrtReal(SphDot3(s->wn, s->wn));
  PetscCheck(nn > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "Contact patch (%" PetscInt_FMT ", %" PetscInt_FMT ") has no normal (its sphere-pair normals cancel): are the two bodies placed flush or inside each other? With -contact_bodies spheres two bodies' surface spheres touch at the spacing s "
                                                                "(-body_particle_spacing, default dp/2): start them at least s apart, or use -contact_bodies surface",
             a, b);
  f->delta = s->dmax;
  for (int d = 0; d < 3; d++) {
    f->n[d]  = s->wn[d] / nn;
    f->xc[d] = s->wx[d] / s->w;
  }
  SphBodyPointVelocity(A, f->xc, vA);
  if (B) SphBodyPointVelocity(B, f->xc, vB);
  for (int d = 0; d < 3; d++) vr[d] = vA[d] - vB[d];
  f->vn = SphDot3(vr, f->n);
  for (int d = 0; d < 3; d++) vt[d] = vr[d] - f->vn * f->n[d];
  /* normal, eq. 12, never pulling */
  f->fn = PetscMax(kn * f->delta + etan * f->vn, 0.0);
  /* tangential, eq. 14: the history turned into the tangent plane, its length kept */
  x2 = SphDot3(xi_n, xi_n);
  for (int d = 0; d < 3; d++) xi0[d] = xi_n[d] - SphDot3(xi_n, f->n) * f->n[d];
  p2 = SphDot3(xi0, xi0);
  if (p2 > 0)
    for (int d = 0; d < 3; d++) xi0[d] *= PetscSqrtReal(x2 / p2);
  f->slip = PETSC_FALSE;
  for (int k = 0; k < 2; k++) { /* k = 0: the trial at tau; k = 1: the candidate at dt */
    PetscReal      *xi = k ? f->xi_next : f->xi;
    const PetscReal h  = k ? dt : tau;
    if (mu == 0) {
      for (int d = 0; d < 3; d++) xi[d] = Ft[d] = 0;
      ft2 = 0;
    } else {
      for (int d = 0; d < 3; d++) {
        xi[d] = xi0[d] + vt[d] * h;
        Ft[d] = -kt * xi[d] - etat * vt[d];
      }
      ft2 = SphDot3(Ft, Ft);
      if (ft2 > PetscSqr(mu * f->fn)) {
        const PetscReal sc = mu * f->fn / PetscSqrtReal(ft2);
        for (int d = 0; d < 3; d++) {
          Ft[d] *= sc;
          xi[d] = -(Ft[d] + etat * vt[d]) / kt;
        }
        ft2 = SphDot3(Ft, Ft);
        if (!k) f->slip = PETSC_TRUE;
      }
    }
    if (!k) {
      f->ft = PetscSqrtReal(ft2);
      for (int d = 0; d < 3; d++) f->F[d] = -f->fn * f->n[d] + Ft[d];
    }
  }
  PetscFunctionReturn(0);
}

void SphContactForceTorques(const SphContactForce *f, const SphBody *A, const SphBody *B, PetscReal TA[3], PetscReal TB[3])
{
  PetscReal r[3], mF[3] = {-f->F[0], -f->F[1], -f->F[2]};

  for (int d = 0; d < 3; d++) r[d] = f->xc[d] - A->x[d];
  SphCross3(r, f->F, TA);
  if (B && TB) {
    for (int d = 0; d < 3; d++) r[d] = f->xc[d] - B->x[d];
    SphCross3(r, mF, TB);
  }
}

PetscErrorCode SphContactEvaluate(SphContact *c, const SphBody bodies[], const SphPatchList *l, PetscReal tau, PetscReal dt, PetscReal Fc[], PetscReal Tc[])
{
  PetscFunctionBeginUser;
  PetscCheck(c->zeta || c->nbodies == 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Call SphContactSetUp before SphContactEvaluate");
  PetscCheck(tau >= 0 && tau <= dt, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SphContactEvaluate: tau %g must be in [0, dt = %g]", (double)tau, (double)dt);
  PetscCall(PetscArrayzero(Fc, 3 * c->nbodies));
  PetscCall(PetscArrayzero(Tc, 3 * c->nbodies));
  PetscCall(SphContactHistoryBeginEvaluation(&c->hist));
  if (!l->n) PetscFunctionReturn(0); /* nothing touches: the law is not evaluated (nor logged) */
  PetscCall(PetscLogEventBegin(SPH_ContactLaw, 0, 0, 0, 0));
  for (PetscInt i = 0; i < l->n; i++) {
    PetscInt        a, b;
    PetscReal       xi[3], TA[3], TB[3];
    SphContactForce f;
    SphPatchKeyPartners(l->key[i], &a, &b);
    SphContactHistoryGet(&c->hist, l->key[i], xi);
    PetscCall(SphContactPatchForce(c, bodies, a, b, &l->s[i], xi, tau, dt, &f));
    PetscCall(SphContactHistorySet(&c->hist, l->key[i], f.xi_next));
    SphContactForceTorques(&f, &bodies[a], b < c->nbodies ? &bodies[b] : NULL, TA, TB);
    for (int d = 0; d < 3; d++) {
      Fc[3 * a + d] += f.F[d];
      Tc[3 * a + d] += TA[d];
    }
    if (b < c->nbodies)
      for (int d = 0; d < 3; d++) {
        Fc[3 * b + d] -= f.F[d];
        Tc[3 * b + d] += TB[d];
      }
  }
  c->npatch += l->n;
  PetscCall(PetscLogEventEnd(SPH_ContactLaw, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactCommit(SphContact *c)
{
  PetscFunctionBeginUser;
  PetscCall(SphContactHistoryCommit(&c->hist));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------------
   Walls. */
PetscErrorCode SphWallsSetUp(SphWalls *W, PetscBool has_tank, const PetscReal lo[3], const PetscReal hi[3], PetscInt nobst, const PetscReal obst[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(W, sizeof(*W)));
  W->tank = has_tank;
  if (has_tank) {
    for (int d = 0; d < 3; d++) {
      PetscCheck(lo[d] < hi[d], PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Tank box: lo[%d] = %g must be below hi[%d] = %g", d, (double)lo[d], d, (double)hi[d]);
      W->lo[d] = lo[d];
      W->hi[d] = hi[d];
    }
  }
  PetscCheck(nobst >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Number of obstacles must be >= 0, got %" PetscInt_FMT, nobst);
  W->nobst  = nobst;
  W->nwalls = SPH_WALL_TANK_FACES + nobst;
  PetscCall(PetscMalloc1(6 * nobst, &W->obst));
  for (PetscInt k = 0; k < nobst; k++) {
    for (int d = 0; d < 3; d++)
      PetscCheck(obst[6 * k + d] < obst[6 * k + 3 + d], PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Obstacle %" PetscInt_FMT " [x0,y0,z0,x1,y1,z1]: coordinate %d runs from %g to %g, must increase", k, d, (double)obst[6 * k + d],
                 (double)obst[6 * k + 3 + d]);
    for (int j = 0; j < 6; j++) W->obst[6 * k + j] = obst[6 * k + j];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphWallsView(const SphWalls *W, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  if (W->tank) PetscCall(PetscViewerASCIIPrintf(viewer, "Contact walls: open-top tank [%g, %g] x [%g, %g], floor z = %g (walls 0-4)\n", (double)W->lo[0], (double)W->hi[0], (double)W->lo[1], (double)W->hi[1], (double)W->lo[2]));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "Contact walls: no tank\n"));
  for (PetscInt k = 0; k < W->nobst; k++) {
    const PetscReal *o = W->obst + 6 * k;
    PetscCall(PetscViewerASCIIPrintf(viewer, "  obstacle %" PetscInt_FMT " (wall %" PetscInt_FMT "): [%g, %g] x [%g, %g] x [%g, %g]\n", k, SPH_WALL_TANK_FACES + k, (double)o[0], (double)o[3], (double)o[1], (double)o[4], (double)o[2], (double)o[5]));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphWallsDestroy(SphWalls *W)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(W->obst));
  W->nobst  = 0;
  W->nwalls = SPH_WALL_TANK_FACES;
  PetscFunctionReturn(0);
}

/* Checkpoint part: the tangential springs (replicated: rank 0 writes the rows). */
PetscErrorCode SphContactHistoryCheckpointSave(SphContactHistory *hist, SphCheckpointFile *cf)
{
  const hsize_t mine = cf->rank == 0 ? 1 : 0;

  PetscFunctionBeginUser;
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "contact_key", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, (hsize_t)hist->n, 0, mine * hist->n, hist->key, cf->fname));
  PetscCall(SphH5WriteDataset(cf->fid, cf->dxpl, "contact_xi", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, (hsize_t)hist->n, 0, mine * hist->n, hist->xi, cf->fname));
  PetscFunctionReturn(0);
}

PetscErrorCode SphContactHistoryCheckpointLoad(SphContactHistory *hist, SphCheckpointFile *cf)
{
  hsize_t     nh;
  PetscInt64 *key;
  PetscReal  *xi;

  PetscFunctionBeginUser;
  PetscCall(SphH5DatasetRows(cf->comm, cf->fid, "contact_key", 1, &nh, cf->fname));
  PetscCall(PetscMalloc2(nh + 1, &key, 3 * nh + 3, &xi));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "contact_key", H5T_NATIVE_INT64, 1, 0, nh, key, cf->fname));
  PetscCall(SphH5ReadDataset(cf->comm, cf->fid, cf->dxpl, "contact_xi", H5T_NATIVE_DOUBLE, 3, 0, nh, xi, cf->fname));
  PetscCall(SphContactHistoryBeginEvaluation(hist));
  for (hsize_t i = 0; i < nh; i++) PetscCall(SphContactHistorySet(hist, key[i], xi + 3 * i));
  PetscCall(SphContactHistoryCommit(hist));
  PetscCall(PetscFree2(key, xi));
  PetscFunctionReturn(0);
}
