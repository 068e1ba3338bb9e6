/* Body shape "mesh": a closed, consistently oriented triangle mesh (an STL file), kept in the body
   frame (about its centre of mass, outward) in SphBody.tri. Its fast distance reads a sampled grid
   (bodydistance.h), since the exact one costs a pass over every triangle. */
#include <sphdem/bodydistance.h>
#include <sphdem/stl.h>
#include <sphdem/vec3.h>
#include <sphdem/options.h>

PetscErrorCode SphBodySetMesh(SphBody *b, PetscInt ntri, const PetscReal xyz[])
{
  PetscBool closed;
  char      why[512];

  PetscFunctionBeginUser;
  PetscCall(SphMeshCheckClosed(ntri, xyz, &closed, why, sizeof(why)));
  PetscCheck(closed, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Body mesh of %" PetscInt_FMT " triangles is not a closed, consistently oriented surface: %s", ntri, why);
  PetscCall(SphBodySetShape(b, "mesh"));
  b->ntri = ntri;
  PetscCall(PetscMalloc1(9 * (size_t)ntri, &b->tri));
  PetscCall(PetscArraycpy(b->tri, xyz, 9 * (size_t)ntri));
  PetscCall(SphBodySetUpShape(b));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetSTL(SphBody *b, MPI_Comm comm, const char path[], PetscReal scale)
{
  PetscInt   ntri;
  PetscReal *xyz;

  PetscFunctionBeginUser;
  PetscCall(SphSTLRead(comm, path, &ntri, &xyz));
  for (PetscInt k = 0; k < 9 * ntri; k++) xyz[k] *= scale; /* CAD files are often in mm */
  PetscCall(SphBodySetMesh(b, ntri, xyz));
  PetscCall(PetscFree(xyz));
  PetscFunctionReturn(0);
}

static PetscErrorCode MeshSetFromOptions(SphBody *b, MPI_Comm comm, const char prefix[])
{
  char        path[PETSC_MAX_PATH_LEN] = "";
  PetscReal   stl_scale                = 1.0;
  const char *pre                      = prefix ? prefix : "";

  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, prefix, "Rigid body: mesh", NULL);
  PetscCall(PetscOptionsString("-stl", "Closed triangle mesh of a mesh body (ASCII or binary STL)", "SphBodySetFromOptions", path, path, sizeof(path), NULL));
  PetscCall(SphOptionsReal("-stl_scale", "Factor from the STL file's units to m (0.001 for a file in mm) [-]", "SphBodySetFromOptions", stl_scale, &stl_scale, NULL));
  PetscOptionsEnd();
  PetscCheck(path[0], comm, PETSC_ERR_ARG_WRONG, "A mesh body needs -%sstl <file>", pre);
  PetscCheck(stl_scale > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sstl_scale must be positive, got %g", pre, (double)stl_scale);
  PetscCall(SphBodySetSTL(b, comm, path, stl_scale));
  PetscFunctionReturn(0);
}

/* From the triangles in the file's coordinates: volume, centre of mass and inertia; then the
   triangles moved to the body frame and turned outward. */
static PetscErrorCode MeshMassProperties(SphBody *b)
{
  const PetscInt ntri = b->ntri;
  PetscReal     *xyz  = b->tri;
  PetscBool      flip;
  PetscReal      p0[3] = {0, 0, 0}, lo[3], hi[3], V = 0, S1[3] = {0, 0, 0}, S2[9] = {0}, c[3], C[9], tr, diam2 = 0;

  PetscFunctionBeginUser;
  /* integrate about the mean corner, not the file's origin, so that a mesh far from its origin
     keeps its digits */
  for (int d = 0; d < 3; d++) {
    lo[d] = PETSC_MAX_REAL;
    hi[d] = -PETSC_MAX_REAL;
  }
  for (PetscInt i = 0; i < 3 * ntri; i++)
    for (int d = 0; d < 3; d++) {
      p0[d] += xyz[3 * i + d];
      lo[d] = PetscMin(lo[d], xyz[3 * i + d]);
      hi[d] = PetscMax(hi[d], xyz[3 * i + d]);
    }
  for (int d = 0; d < 3; d++) {
    p0[d] /= 3 * ntri;
    diam2 += (hi[d] - lo[d]) * (hi[d] - lo[d]);
  }
  /* Divergence theorem over the tetrahedra (p0, a, b, c), signed by orientation (Tonon 2004, J. Math.
     Stat. 1: the moments of a tetrahedron from its corners): with corners a, b, c relative to p0 and
     D = a . (b x c) = 6 V_tet,
       V = sum D/6,  int x dV = sum D/24 (a + b + c),
       int x x^T dV = sum D/120 (a a^T + b b^T + c c^T + s s^T),  s = a + b + c. */
  for (PetscInt t = 0; t < ntri; t++) {
    PetscReal a[3], e[3], f[3], s[3], D;
    for (int d = 0; d < 3; d++) {
      a[d] = xyz[9 * t + d] - p0[d];
      e[d] = xyz[9 * t + 3 + d] - p0[d];
      f[d] = xyz[9 * t + 6 + d] - p0[d];
      s[d] = a[d] + e[d] + f[d];
    }
    D = a[0] * (e[1] * f[2] - e[2] * f[1]) - a[1] * (e[0] * f[2] - e[2] * f[0]) + a[2] * (e[0] * f[1] - e[1] * f[0]);
    V += D / 6.0;
    for (int i = 0; i < 3; i++) {
      S1[i] += D / 24.0 * s[i];
      for (int j = 0; j < 3; j++) S2[3 * i + j] += D / 120.0 * (a[i] * a[j] + e[i] * e[j] + f[i] * f[j] + s[i] * s[j]);
    }
  }
  PetscCheck(PetscAbsReal(V) > 1e-12 * diam2 * PetscSqrtReal(diam2), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Body mesh of %" PetscInt_FMT " triangles encloses no volume (%g m^3 in a bounding box of diagonal %g m)", ntri, (double)V,
             (double)PetscSqrtReal(diam2));
  flip = V < 0;
  if (flip) { /* inward normals: every integral changes sign with the orientation */
    PetscCall(PetscInfo(NULL, "Body mesh has inward normals (signed volume %g m^3): turned outward\n", (double)V));
    V = -V;
    for (int i = 0; i < 3; i++) S1[i] = -S1[i];
    for (int k = 0; k < 9; k++) S2[k] = -S2[k];
  }
  for (int i = 0; i < 3; i++) c[i] = S1[i] / V;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) C[3 * i + j] = S2[3 * i + j] - V * c[i] * c[j]; /* about the centre of mass */
  tr = C[0] + C[4] + C[8];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) b->J[3 * i + j] = (i == j ? tr : 0) - C[3 * i + j];
  for (int i = 0; i < 3; i++)
    for (int j = i + 1; j < 3; j++) b->J[3 * i + j] = b->J[3 * j + i] = 0.5 * (b->J[3 * i + j] + b->J[3 * j + i]);
  b->volume = V;
  for (int d = 0; d < 3; d++) b->origin[d] = p0[d] + c[d];
  /* the surface in the body frame, outward */
  for (PetscInt t = 0; t < ntri; t++) {
    PetscReal T[9];
    for (int k = 0; k < 3; k++) {
      const int src = flip ? (3 - k) % 3 : k;
      for (int d = 0; d < 3; d++) T[3 * k + d] = xyz[9 * t + 3 * src + d] - b->origin[d];
    }
    for (int k = 0; k < 9; k++) xyz[9 * t + k] = T[k];
  }
  PetscFunctionReturn(0);
}

/* Squared distance from p to triangle abc (closest point by Voronoi regions, Ericson 5.1.5). */
static PetscReal TriangleDistance2(const PetscReal p[3], const PetscReal *a, const PetscReal *b, const PetscReal *c)
{
  PetscReal ab[3], ac[3], ap[3], bp[3], cp[3], q[3], d;
  for (int i = 0; i < 3; i++) {
    ab[i] = b[i] - a[i];
    ac[i] = c[i] - a[i];
    ap[i] = p[i] - a[i];
    bp[i] = p[i] - b[i];
    cp[i] = p[i] - c[i];
  }
  const PetscReal d1 = SphDot3(ab, ap), d2 = SphDot3(ac, ap), d3 = SphDot3(ab, bp), d4 = SphDot3(ac, bp), d5 = SphDot3(ab, cp), d6 = SphDot3(ac, cp);
  if (d1 <= 0 && d2 <= 0) {
    for (int i = 0; i < 3; i++) q[i] = a[i];
  } else if (d3 >= 0 && d4 <= d3) {
    for (int i = 0; i < 3; i++) q[i] = b[i];
  } else if (d6 >= 0 && d5 <= d6) {
    for (int i = 0; i < 3; i++) q[i] = c[i];
  } else {
    const PetscReal vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      const PetscReal t = d1 / (d1 - d3);
      for (int i = 0; i < 3; i++) q[i] = a[i] + t * ab[i];
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      const PetscReal t = d2 / (d2 - d6);
      for (int i = 0; i < 3; i++) q[i] = a[i] + t * ac[i];
    } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
      const PetscReal t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      for (int i = 0; i < 3; i++) q[i] = b[i] + t * (c[i] - b[i]);
    } else {
      const PetscReal den = 1.0 / (va + vb + vc), v = vb * den, w = vc * den;
      for (int i = 0; i < 3; i++) q[i] = a[i] + v * ab[i] + w * ac[i];
    }
  }
  d = 0;
  for (int i = 0; i < 3; i++) d += (p[i] - q[i]) * (p[i] - q[i]);
  return d;
}

/* Solid angle of triangle abc seen from p (Van Oosterom and Strackee): the winding number of a
   closed outward mesh is sum / (4 pi), 1 inside and 0 outside, robust to a ray grazing an edge. */
static PetscReal SolidAngle(const PetscReal p[3], const PetscReal *a, const PetscReal *b, const PetscReal *c)
{
  PetscReal r1[3], r2[3], r3[3], x[3];
  for (int i = 0; i < 3; i++) {
    r1[i] = a[i] - p[i];
    r2[i] = b[i] - p[i];
    r3[i] = c[i] - p[i];
  }
  const PetscReal l1 = PetscSqrtReal(SphDot3(r1, r1)), l2 = PetscSqrtReal(SphDot3(r2, r2)), l3 = PetscSqrtReal(SphDot3(r3, r3));
  x[0]                = r2[1] * r3[2] - r2[2] * r3[1];
  x[1]                = r2[2] * r3[0] - r2[0] * r3[2];
  x[2]                = r2[0] * r3[1] - r2[1] * r3[0];
  const PetscReal num = SphDot3(r1, x), den = l1 * l2 * l3 + SphDot3(r1, r2) * l3 + SphDot3(r1, r3) * l2 + SphDot3(r2, r3) * l1;
  return 2.0 * PetscAtan2Real(num, den);
}

static PetscReal MeshDistance(const SphBody *b, const PetscReal p[3])
{
  PetscReal d2 = PETSC_MAX_REAL, omega = 0;
  for (PetscInt t = 0; t < b->ntri; t++) {
    const PetscReal *T = &b->tri[9 * t];
    d2                 = PetscMin(d2, TriangleDistance2(p, T, T + 3, T + 6));
    omega += SolidAngle(p, T, T + 3, T + 6);
  }
  return (omega > 2.0 * PETSC_PI ? -1.0 : 1.0) * PetscSqrtReal(d2);
}

static PetscReal MeshDistanceNormal(const SphBody *b, const SphDistanceGrid *G, const PetscReal p[3], PetscReal n[3])
{
  const PetscReal phi = SphDistanceGridSample(G, p, n);
  (void)b;
  if (phi == PETSC_MAX_REAL) return phi;
  const PetscReal l = PetscSqrtReal(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (l > 0)
    for (int d = 0; d < 3; d++) n[d] /= l;
  else {
    n[0] = n[1] = 0;
    n[2]        = 1;
  }
  return phi;
}

static void MeshBounds(const SphBody *b, PetscReal lo[3], PetscReal hi[3])
{
  for (int d = 0; d < 3; d++) {
    lo[d] = PETSC_MAX_REAL;
    hi[d] = -PETSC_MAX_REAL;
  }
  for (PetscInt i = 0; i < 3 * b->ntri; i++)
    for (int d = 0; d < 3; d++) {
      lo[d] = PetscMin(lo[d], b->tri[3 * i + d]);
      hi[d] = PetscMax(hi[d], b->tri[3 * i + d]);
    }
}

/* ---------------------------------------------------------------------------------------------
   Surface samples: candidates in priority order (vertices, edges, interiors), then a greedy thinning
   that keeps a candidate only if no kept point lies within rmin. Cells of side rmin in a hash table. */
typedef struct {
  PetscReal lo[3], h;
  PetscInt  mask, *head, *next;
} PointHash;

static PetscInt64 HashKey(const PointHash *H, const PetscInt64 c[3])
{
  const uint64_t k = (uint64_t)c[0] * 73856093ULL ^ (uint64_t)c[1] * 19349663ULL ^ (uint64_t)c[2] * 83492791ULL;
  return (PetscInt64)(k & (uint64_t)H->mask);
}

static void HashCell(const PointHash *H, const PetscReal x[3], PetscInt64 c[3])
{
  for (int d = 0; d < 3; d++) c[d] = (PetscInt64)PetscFloorReal((x[d] - H->lo[d]) / H->h);
}

static PetscErrorCode ThinPoints(SphPointList *cand, PetscReal rmin, SphPointList *out)
{
  PointHash H;
  PetscInt  size = 1;

  PetscFunctionBeginUser;
  if (!cand->n) PetscFunctionReturn(0);
  for (int d = 0; d < 3; d++) H.lo[d] = PETSC_MAX_REAL;
  for (PetscInt i = 0; i < cand->n; i++)
    for (int d = 0; d < 3; d++) H.lo[d] = PetscMin(H.lo[d], cand->x[3 * i + d]);
  H.h = rmin;
  while (size < 2 * cand->n) size *= 2;
  H.mask = size - 1;
  PetscCall(PetscMalloc2(size, &H.head, cand->n, &H.next));
  for (PetscInt k = 0; k < size; k++) H.head[k] = -1;
  for (PetscInt i = 0; i < cand->n; i++) {
    const PetscReal *x = &cand->x[3 * i];
    PetscInt64       c[3], key;
    PetscBool        close = PETSC_FALSE;

    HashCell(&H, x, c);
    for (int a = -1; a <= 1 && !close; a++)
      for (int b = -1; b <= 1 && !close; b++)
        for (int e = -1; e <= 1 && !close; e++) {
          const PetscInt64 cc[3] = {c[0] + a, c[1] + b, c[2] + e};
          /* keys may collide: the distance decides */
          for (PetscInt q = H.head[HashKey(&H, cc)]; q >= 0 && !close; q = H.next[q]) {
            const PetscReal *y  = &out->x[3 * q];
            const PetscReal  dx = x[0] - y[0], dy = x[1] - y[1], dz = x[2] - y[2];
            if (dx * dx + dy * dy + dz * dz < rmin * rmin) close = PETSC_TRUE;
          }
        }
    if (close) continue;
    key            = HashKey(&H, c);
    H.next[out->n] = H.head[key];
    H.head[key]    = out->n;
    PetscCall(SphPointListPush(out, x[0], x[1], x[2]));
  }
  PetscCall(PetscFree2(H.head, H.next));
  PetscFunctionReturn(0);
}

static PetscReal Dist(const PetscReal a[3], const PetscReal b[3])
{
  return PetscSqrtReal((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* Lexicographic order of points, so that an edge shared by two triangles is subdivided from the same
   end in both and gives the same points bit for bit. */
static PetscBool Before(const PetscReal a[3], const PetscReal b[3])
{
  for (int d = 0; d < 3; d++)
    if (a[d] != b[d]) return (PetscBool)(a[d] < b[d]);
  return PETSC_FALSE;
}

static PetscErrorCode MeshSample(const SphBody *b, PetscReal s, PetscInt *n, PetscReal **xb)
{
  const PetscInt   ntri = b->ntri;
  const PetscReal *tri  = b->tri; /* already in the body frame */
  SphPointList     cand = {0, 0, NULL}, p = {0, 0, NULL};
  PetscReal        lo[3], hi[3], smallest;

  PetscFunctionBeginUser;
  PetscCheck(ntri > 0 && tri, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's mesh before sampling its surface");
  MeshBounds(b, lo, hi);
  smallest = PetscMin(hi[0] - lo[0], PetscMin(hi[1] - lo[1], hi[2] - lo[2]));
  PetscCheck(s <= smallest, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Surface particle spacing %g m exceeds the mesh's smallest extent %g m (bounding box %g x %g x %g m)", (double)s, (double)smallest, (double)(hi[0] - lo[0]),
             (double)(hi[1] - lo[1]), (double)(hi[2] - lo[2]));
  for (PetscInt i = 0; i < 3 * ntri; i++) PetscCall(SphPointListPush(&cand, tri[3 * i], tri[3 * i + 1], tri[3 * i + 2]));
  for (PetscInt t = 0; t < ntri; t++)
    for (int k = 0; k < 3; k++) {
      const PetscReal *a = &tri[9 * t + 3 * k], *e = &tri[9 * t + 3 * ((k + 1) % 3)], *u, *v;
      PetscInt         m;
      if (Before(a, e)) {
        u = a;
        v = e;
      } else {
        u = e;
        v = a;
      }
      m = SphSurfaceIntervals(Dist(u, v), s);
      for (PetscInt i = 1; i < m; i++) {
        const PetscReal f = (PetscReal)i / (PetscReal)m;
        PetscCall(SphPointListPush(&cand, u[0] + (v[0] - u[0]) * f, u[1] + (v[1] - u[1]) * f, u[2] + (v[2] - u[2]) * f));
      }
    }
  /* interiors in rows parallel to the longest edge AB, from AB towards the opposite corner C: rows
     nrow = ceil(h / s) apart in height h, each subdivided as an edge; the rows' ends lie on the
     other edges, which already have their points */
  for (PetscInt t = 0; t < ntri; t++) {
    const PetscReal *P = &tri[9 * t], *A, *B, *C;
    PetscReal        len[3], AB[3], AC[3], cr[3], lab, h;
    PetscInt         kl = 0, nrow;

    for (int k = 0; k < 3; k++) len[k] = Dist(&P[3 * k], &P[3 * ((k + 1) % 3)]);
    if (len[1] > len[kl]) kl = 1;
    if (len[2] > len[kl]) kl = 2;
    A   = &P[3 * kl];
    B   = &P[3 * ((kl + 1) % 3)];
    C   = &P[3 * ((kl + 2) % 3)];
    lab = len[kl];
    if (lab == 0) continue;
    for (int d = 0; d < 3; d++) {
      AB[d] = B[d] - A[d];
      AC[d] = C[d] - A[d];
    }
    cr[0] = AB[1] * AC[2] - AB[2] * AC[1];
    cr[1] = AB[2] * AC[0] - AB[0] * AC[2];
    cr[2] = AB[0] * AC[1] - AB[1] * AC[0];
    h     = PetscSqrtReal(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) / lab;
    nrow  = SphSurfaceIntervals(h, s);
    for (PetscInt j = 1; j < nrow; j++) {
      const PetscReal tj = (PetscReal)j / (PetscReal)nrow;
      const PetscInt  m  = SphSurfaceIntervals((1 - tj) * lab, s);
      PetscReal       xa[3], xe[3];
      for (int d = 0; d < 3; d++) {
        xa[d] = A[d] + (C[d] - A[d]) * tj;
        xe[d] = B[d] + (C[d] - B[d]) * tj;
      }
      for (PetscInt i = 1; i < m; i++) {
        const PetscReal f = (PetscReal)i / (PetscReal)m;
        PetscCall(SphPointListPush(&cand, xa[0] + (xe[0] - xa[0]) * f, xa[1] + (xe[1] - xa[1]) * f, xa[2] + (xe[2] - xa[2]) * f));
      }
    }
  }
  /* 0.3 s, a hair over, so that kept points are at least 0.3 s apart after rounding too */
  PetscCall(ThinPoints(&cand, 0.3 * s * (1 + 1e-12), &p));
  PetscCall(PetscFree(cand.x));
  *n  = p.n;
  *xb = p.x;
  PetscFunctionReturn(0);
}

static PetscErrorCode MeshView(const SphBody *b, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "Rigid body: mesh of %" PetscInt_FMT " triangles, centre of mass at (%g, %g, %g) in its coordinates", b->ntri, (double)b->origin[0], (double)b->origin[1], (double)b->origin[2]));
  PetscFunctionReturn(0);
}

static PetscErrorCode MeshDestroy(SphBody *b)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(b->tri));
  b->ntri = 0;
  PetscFunctionReturn(0);
}

static const char *const MeshOptions[] = {"stl", "stl_scale", NULL};

const SphBodyShapeOps SphBodyShapeOps_mesh = {
    .options        = MeshOptions,
    .SetFromOptions = MeshSetFromOptions,
    .MassProperties = MeshMassProperties,
    .Distance       = MeshDistance,
    .DistanceNormal = MeshDistanceNormal,
    .distance_grid  = PETSC_TRUE,
    .Bounds         = MeshBounds,
    .Sample         = MeshSample,
    .View           = MeshView,
    .Destroy        = MeshDestroy,
};
