#include <sphdem/bodyshape.h>
#include <sphdem/options.h>

static const char *const DofNames[6] = {"x", "y", "z", "rx", "ry", "rz"};

/* ---------------------------------------------------------------------------------------------
   3x3 (row-major) and quaternion (w, x, y, z) helpers. */
static void MatMul(const PetscReal A[9], const PetscReal B[9], PetscReal C[9])
{
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* R A R^T */
static void Rotate(const PetscReal R[9], const PetscReal A[9], PetscReal C[9])
{
  PetscReal RA[9], Rt[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) Rt[3 * i + j] = R[3 * j + i];
  MatMul(R, A, RA);
  MatMul(RA, Rt, C);
  /* exactly symmetric, so that the reduced solve and the energies see one tensor */
  for (int i = 0; i < 3; i++)
    for (int j = i + 1; j < 3; j++) C[3 * i + j] = C[3 * j + i] = 0.5 * (C[3 * i + j] + C[3 * j + i]);
}

static void MatVec(const PetscReal A[9], const PetscReal x[3], PetscReal y[3])
{
  for (int i = 0; i < 3; i++) y[i] = A[3 * i] * x[0] + A[3 * i + 1] * x[1] + A[3 * i + 2] * x[2];
}

static PetscReal Det3(const PetscReal A[9])
{
  return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
}

static PetscErrorCode Inverse3(const PetscReal A[9], PetscReal B[9])
{
  const PetscReal det = Det3(A);

  PetscFunctionBeginUser;
  PetscCheck(det > 0 && PetscIsNormalReal(det), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "The inertia tensor is singular or not positive definite (determinant %g)", (double)det);
  B[0] = (A[4] * A[8] - A[5] * A[7]) / det;
  B[1] = (A[2] * A[7] - A[1] * A[8]) / det;
  B[2] = (A[1] * A[5] - A[2] * A[4]) / det;
  B[3] = (A[5] * A[6] - A[3] * A[8]) / det;
  B[4] = (A[0] * A[8] - A[2] * A[6]) / det;
  B[5] = (A[2] * A[3] - A[0] * A[5]) / det;
  B[6] = (A[3] * A[7] - A[4] * A[6]) / det;
  B[7] = (A[1] * A[6] - A[0] * A[7]) / det;
  B[8] = (A[0] * A[4] - A[1] * A[3]) / det;
  PetscFunctionReturn(0);
}

/* Eigenvalues (ascending) and eigenvectors (columns, right-handed) of a symmetric 3x3 matrix by
   cyclic Jacobi rotations. */
static void SymEigen(const PetscReal A0[9], PetscReal lam[3], PetscReal V[9])
{
  PetscReal A[9];
  for (int k = 0; k < 9; k++) {
    A[k] = A0[k];
    V[k] = (k % 4 == 0);
  }
  for (int sweep = 0; sweep < 50; sweep++) {
    const PetscReal off = A[1] * A[1] + A[2] * A[2] + A[5] * A[5], diag = A[0] * A[0] + A[4] * A[4] + A[8] * A[8];
    if (off <= 1e-32 * diag || off == 0) break;
    for (int p = 0; p < 2; p++)
      for (int r = p + 1; r < 3; r++) {
        const PetscReal apr = A[3 * p + r];
        PetscReal       th, t, c, s;
        if (apr == 0) continue;
        th = (A[3 * r + r] - A[3 * p + p]) / (2 * apr);
        t  = (th >= 0 ? 1.0 : -1.0) / (PetscAbsReal(th) + PetscSqrtReal(th * th + 1));
        c  = 1 / PetscSqrtReal(t * t + 1);
        s  = t * c;
        /* A <- G^T A G with G the rotation in the (p, r) plane; V <- V G */
        for (int k = 0; k < 3; k++) {
          const PetscReal akp = A[3 * k + p], akr = A[3 * k + r];
          A[3 * k + p] = c * akp - s * akr;
          A[3 * k + r] = s * akp + c * akr;
        }
        for (int k = 0; k < 3; k++) {
          const PetscReal apk = A[3 * p + k], ark = A[3 * r + k];
          A[3 * p + k] = c * apk - s * ark;
          A[3 * r + k] = s * apk + c * ark;
        }
        for (int k = 0; k < 3; k++) {
          const PetscReal vkp = V[3 * k + p], vkr = V[3 * k + r];
          V[3 * k + p] = c * vkp - s * vkr;
          V[3 * k + r] = s * vkp + c * vkr;
        }
      }
  }
  for (int k = 0; k < 3; k++) lam[k] = A[4 * k];
  for (int i = 0; i < 2; i++) /* sort ascending, columns along */
    for (int j = 0; j < 2 - i; j++)
      if (lam[j] > lam[j + 1]) {
        const PetscReal tl = lam[j];
        lam[j]             = lam[j + 1];
        lam[j + 1]         = tl;
        for (int k = 0; k < 3; k++) {
          const PetscReal tv = V[3 * k + j];
          V[3 * k + j]       = V[3 * k + j + 1];
          V[3 * k + j + 1]   = tv;
        }
      }
  if (Det3(V) < 0)
    for (int k = 0; k < 3; k++) V[3 * k + 2] = -V[3 * k + 2];
}

static void QuatToR(const PetscReal q[4], PetscReal R[9])
{
  const PetscReal w = q[0], x = q[1], y = q[2], z = q[3];
  R[0] = 1 - 2 * (y * y + z * z);
  R[1] = 2 * (x * y - w * z);
  R[2] = 2 * (x * z + w * y);
  R[3] = 2 * (x * y + w * z);
  R[4] = 1 - 2 * (x * x + z * z);
  R[5] = 2 * (y * z - w * x);
  R[6] = 2 * (x * z - w * y);
  R[7] = 2 * (y * z + w * x);
  R[8] = 1 - 2 * (x * x + y * y);
}

static void QuatNormalise(PetscReal q[4])
{
  const PetscReal n = PetscSqrtReal(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; k++) q[k] /= n;
}

/* p = exp(h w) q: q turned by the angle h |w| about the world axis w / |w| (left product, since w is
   world frame), normalised. */
static void QuatExp(const PetscReal w[3], PetscReal h, const PetscReal q[4], PetscReal p[4])
{
  const PetscReal wn = PetscSqrtReal(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  PetscReal       a[4];

  if (wn == 0) {
    for (int k = 0; k < 4; k++) p[k] = q[k];
    return;
  }
  a[0] = PetscCosReal(0.5 * h * wn);
  {
    const PetscReal s = PetscSinReal(0.5 * h * wn) / wn;
    for (int d = 0; d < 3; d++) a[1 + d] = s * w[d];
  }
  p[0] = a[0] * q[0] - a[1] * q[1] - a[2] * q[2] - a[3] * q[3];
  p[1] = a[0] * q[1] + a[1] * q[0] + a[2] * q[3] - a[3] * q[2];
  p[2] = a[0] * q[2] - a[1] * q[3] + a[2] * q[0] + a[3] * q[1];
  p[3] = a[0] * q[3] + a[1] * q[2] - a[2] * q[1] + a[3] * q[0];
  QuatNormalise(p);
}

void SphBodyWorldInertia(const SphBody *b, PetscReal Iw[9])
{
  Rotate(b->R, b->Ib, Iw);
}

/* w from L at the current orientation: w = I_w^-1 L with I_w = R Ib R^T. Advancing L in the world
   frame (dL/dt = T) and recovering w this way is eq. 9 with Euler's equations implied: in the body
   frame d(Ib wb)/dt + wb x Ib wb = R^T T is the same law, so no gyroscopic term is integrated.
   With fixed rotations the constraint torque lies along the fixed world axes c: w_c = wfix_c is
   imposed, the free rows f of I_w w = L are solved for w_f, and L_c takes what the constraint
   gives, L_c = (I_w w)_c. */
static void SolveOmega(SphBody *b)
{
  PetscReal Iw[9];
  PetscInt  f[3], nf = 0;

  for (int d = 0; d < 3; d++)
    if (!b->fixed[3 + d]) f[nf++] = d;
  if (nf == 3) {
    PetscReal Iinv[9];
    Rotate(b->R, b->Ibinv, Iinv);
    MatVec(Iinv, b->L, b->w);
    return;
  }
  Rotate(b->R, b->Ib, Iw);
  for (int d = 0; d < 3; d++)
    if (b->fixed[3 + d]) b->w[d] = b->wfix[d];
  if (nf) {
    PetscReal A[9], r[3];
    for (PetscInt i = 0; i < nf; i++) {
      r[i] = b->L[f[i]];
      for (int c = 0; c < 3; c++)
        if (b->fixed[3 + c]) r[i] -= Iw[3 * f[i] + c] * b->wfix[c];
      for (PetscInt j = 0; j < nf; j++) A[3 * i + j] = Iw[3 * f[i] + f[j]];
    }
    if (nf == 1) b->w[f[0]] = r[0] / A[0];
    else { /* 2x2, positive definite */ const PetscReal det = A[0] * A[4] - A[1] * A[3];
      b->w[f[0]]                                            = (A[4] * r[0] - A[1] * r[1]) / det;
      b->w[f[1]]                                            = (A[0] * r[1] - A[3] * r[0]) / det;
    }
  }
  for (int c = 0; c < 3; c++)
    if (b->fixed[3 + c]) b->L[c] = Iw[3 * c] * b->w[0] + Iw[3 * c + 1] * b->w[1] + Iw[3 * c + 2] * b->w[2];
}

/* L from w (setting the state): L = I_w w, and the fixed dofs take their kept values. */
static void SetMomentum(SphBody *b)
{
  PetscReal Iw[9];

  for (int d = 0; d < 3; d++) {
    if (b->fixed[d]) b->v[d] = b->vfix[d];
    if (b->fixed[3 + d]) b->w[d] = b->wfix[d];
  }
  Rotate(b->R, b->Ib, Iw);
  MatVec(Iw, b->w, b->L);
}

/* ---------------------------------------------------------------------------------------------
   Shapes (bodyshape.h; each in src/dem/shapes/). */
static PetscErrorCode Reset(SphBody *b, const SphBodyShapeOps *ops)
{
  PetscFunctionBeginUser;
  PetscCall(SphBodyDestroy(b));
  PetscCall(PetscMemzero(b, sizeof(*b)));
  b->ops  = ops;
  b->q[0] = 1;
  b->kn   = SPH_BODY_KN;
  b->e    = SPH_BODY_RESTITUTION;
  b->mu   = SPH_BODY_FRICTION;
  QuatToR(b->q, b->R);
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetShape(SphBody *b, const char name[])
{
  const SphBodyShapeOps *ops;

  PetscFunctionBeginUser;
  PetscCall(SphBodyShapeFind(name, &ops));
  if (!ops) {
    char list[1024];
    PetscCall(SphBodyShapeNames(list, sizeof(list)));
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_UNKNOWN_TYPE, "Unknown body shape \"%s\"; the registered shapes are %s", name ? name : "(null)", list);
  }
  PetscCall(Reset(b, ops));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetUpShape(SphBody *b)
{
  PetscFunctionBeginUser;
  PetscCheck(b->ops, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's shape (SphBodySetShape) before setting it up");
  PetscCall(b->ops->MassProperties(b));
  PetscCheck(b->volume > 0 && PetscIsNormalReal(b->volume), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Body shape %s gives no volume (%g m^3): are its sizes set?", b->ops->name, (double)b->volume);
  for (int d = 0; d < 3; d++) b->x[d] = b->origin[d]; /* the body starts where its shape lies */
  PetscFunctionReturn(0);
}

static PetscErrorCode SetMassProperties(SphBody *b, PetscReal density)
{
  PetscFunctionBeginUser;
  b->density = density;
  b->mass    = density * b->volume;
  for (int k = 0; k < 9; k++) b->Ib[k] = density * b->J[k];
  PetscCall(Inverse3(b->Ib, b->Ibinv));
  SymEigen(b->Ib, b->Ip, b->axes);
  SetMomentum(b);
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetDensity(SphBody *b, PetscReal density)
{
  PetscFunctionBeginUser;
  PetscCheck(b->volume > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's shape before its density");
  PetscCheck(density > 0 && PetscIsNormalReal(density), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Body density must be positive [kg/m^3], got %g", (double)density);
  PetscCall(SetMassProperties(b, density));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetMass(SphBody *b, PetscReal mass)
{
  PetscFunctionBeginUser;
  PetscCheck(b->volume > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's shape before its mass");
  PetscCheck(mass > 0 && PetscIsNormalReal(mass), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Body mass must be positive [kg], got %g", (double)mass);
  PetscCall(SetMassProperties(b, mass / b->volume));
  b->mass = mass; /* as given, not rounded through the density */
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetState(SphBody *b, const PetscReal x[3], const PetscReal q[4], const PetscReal v[3], const PetscReal w[3])
{
  PetscFunctionBeginUser;
  PetscCheck(b->mass > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's density or mass before its state");
  if (q) {
    const PetscReal n = PetscSqrtReal(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    PetscCheck(n > 0 && PetscIsNormalReal(n), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Body orientation quaternion (%g, %g, %g, %g) has no direction", (double)q[0], (double)q[1], (double)q[2], (double)q[3]);
    for (int k = 0; k < 4; k++) b->q[k] = q[k] / n;
    QuatToR(b->q, b->R);
  }
  for (int d = 0; d < 3; d++) {
    if (x) b->x[d] = x[d];
    if (v) b->v[d] = b->vfix[d] = v[d];
    if (w) b->w[d] = b->wfix[d] = w[d];
  }
  SetMomentum(b);
  b->predicted = PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetFixed(SphBody *b, const PetscBool fixed[6])
{
  PetscFunctionBeginUser;
  for (int k = 0; k < 6; k++) b->fixed[k] = fixed[k];
  for (int d = 0; d < 3; d++) {
    b->vfix[d] = b->v[d];
    b->wfix[d] = b->w[d];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetGravity(SphBody *b, const PetscReal g[3])
{
  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) b->g[d] = g[d];
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetMaterial(SphBody *b, PetscReal kn, PetscReal e, PetscReal mu)
{
  PetscFunctionBeginUser;
  PetscCheck(kn > 0 && PetscIsNormalReal(kn), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Body contact stiffness kn must be positive [N/m], got %g", (double)kn);
  PetscCheck(e > 0 && e <= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Body restitution coefficient must be in (0, 1], got %g", (double)e);
  PetscCheck(mu >= 0 && PetscIsNormalReal(mu + 1), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Body friction coefficient must be >= 0, got %g", (double)mu);
  b->kn = kn;
  b->e  = e;
  b->mu = mu;
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodyDestroy(SphBody *b)
{
  PetscFunctionBeginUser;
  if (b->ops && b->ops->Destroy) PetscCall(b->ops->Destroy(b));
  PetscCall(PetscFree(b->data));
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodySetFromOptions(SphBody *b, MPI_Comm comm, const char prefix[])
{
  const SphBodyShapeOps *ops;
  const char *const     *shapes;
  PetscInt               nshape, shape;
  PetscReal              density = 0, mass = 0, x[3], q[4] = {1, 0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
  PetscInt               n;
  PetscBool              set_rho, set_m, set_x, set, fixed[6] = {PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE};
  PetscReal              kn = SPH_BODY_KN, e = SPH_BODY_RESTITUTION, mu = SPH_BODY_FRICTION;
  char                  *dofs[6];
  PetscInt               ndof = 6;
  const char            *pre  = prefix ? prefix : "";

  PetscFunctionBeginUser;
  /* the choices are the registered shapes; an unknown name fails on every rank, naming them */
  PetscCall(SphBodyShapeList(&nshape, &shapes));
  for (shape = 0; shape < nshape; shape++) {
    PetscBool match;
    PetscCall(PetscStrcmp(shapes[shape], "sphere", &match));
    if (match) break;
  }
  PetscCheck(shape < nshape, comm, PETSC_ERR_PLIB, "The default body shape sphere is not registered");
  PetscOptionsBegin(comm, prefix, "Rigid body options", NULL);
  PetscCall(PetscOptionsEList("-shape", "Body shape", "SphBodySetFromOptions", shapes, nshape, shapes[shape], &shape, NULL));
  PetscCall(SphOptionsReal("-density", "Body density [kg/m^3]", "SphBodySetFromOptions", density, &density, &set_rho));
  PetscCall(SphOptionsReal("-mass", "Body mass [kg] (instead of the density)", "SphBodySetFromOptions", mass, &mass, &set_m));
  n = 3;
  PetscCall(SphOptionsRealArray("-position", "Centre of mass [m] (default: the shape's own centre; for a mesh, where the file puts it)", "SphBodySetFromOptions", x, &n, &set_x));
  PetscCheck(!set_x || n == 3, comm, PETSC_ERR_ARG_SIZ, "-%sposition takes 3 values, got %" PetscInt_FMT, pre, n);
  n = 4;
  PetscCall(SphOptionsRealArray("-quaternion", "Orientation quaternion w,x,y,z, body to world (normalised)", "SphBodySetFromOptions", q, &n, &set));
  PetscCheck(!set || n == 4, comm, PETSC_ERR_ARG_SIZ, "-%squaternion takes 4 values, got %" PetscInt_FMT, pre, n);
  n = 3;
  PetscCall(SphOptionsRealArray("-velocity", "Initial velocity of the centre of mass [m/s]", "SphBodySetFromOptions", v, &n, &set));
  PetscCheck(!set || n == 3, comm, PETSC_ERR_ARG_SIZ, "-%svelocity takes 3 values, got %" PetscInt_FMT, pre, n);
  n = 3;
  PetscCall(SphOptionsRealArray("-angular_velocity", "Initial angular velocity, world frame [rad/s]", "SphBodySetFromOptions", w, &n, &set));
  PetscCheck(!set || n == 3, comm, PETSC_ERR_ARG_SIZ, "-%sangular_velocity takes 3 values, got %" PetscInt_FMT, pre, n);
  PetscCall(PetscOptionsStringArray("-fixed", "Fixed degrees of freedom, keeping their initial velocity: any of x,y,z,rx,ry,rz (world axes)", "SphBodySetFromOptions", dofs, &ndof, &set));
  if (!set) ndof = 0;
  PetscCall(SphOptionsReal("-kn", "Contact normal stiffness kn (eq. 12) [N/m]", "SphBodySetFromOptions", kn, &kn, NULL));
  PetscCall(SphOptionsReal("-restitution", "Contact restitution coefficient e (eq. 13), in (0, 1]", "SphBodySetFromOptions", e, &e, NULL));
  PetscCall(SphOptionsReal("-friction", "Contact friction coefficient mu (eq. 14), >= 0; 0: no tangential force", "SphBodySetFromOptions", mu, &mu, NULL));
  PetscOptionsEnd();
  PetscCall(SphBodyShapeFind(shapes[shape], &ops));
  /* a geometry option of another shape that the chosen one does not read is an error, not silently
     ignored */
  for (PetscInt k = 0; k < nshape; k++) {
    const SphBodyShapeOps *other;
    PetscCall(SphBodyShapeFind(shapes[k], &other));
    for (const char *const *o = other->options; o && *o; o++) {
      char      opt[128];
      PetscBool mine = PETSC_FALSE, given;
      for (const char *const *u = ops->options; u && *u && !mine; u++) PetscCall(PetscStrcmp(*u, *o, &mine));
      if (mine) continue;
      PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%s", *o));
      PetscCall(PetscOptionsHasName(NULL, prefix, opt, &given));
      PetscCheck(!given, comm, PETSC_ERR_ARG_INCOMP, "-%s%s was given, but a %s body does not use it (-%sshape %s): remove it or change the shape", pre, *o, ops->name, pre, ops->name);
    }
  }
  PetscCheck(kn > 0 && PetscIsNormalReal(kn), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%skn must be positive [N/m], got %g", pre, (double)kn);
  PetscCheck(e > 0 && e <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%srestitution must be in (0, 1], got %g", pre, (double)e);
  PetscCheck(mu >= 0 && PetscIsNormalReal(mu + 1), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sfriction must be >= 0, got %g", pre, (double)mu);
  for (PetscInt i = 0; i < ndof; i++) {
    PetscInt k;
    for (k = 0; k < 6; k++) {
      PetscBool match;
      PetscCall(PetscStrcasecmp(dofs[i], DofNames[k], &match));
      if (match) break;
    }
    PetscCheck(k < 6, comm, PETSC_ERR_ARG_WRONG, "-%sfixed: unknown degree of freedom \"%s\" (use x, y, z, rx, ry, rz)", pre, dofs[i]);
    fixed[k] = PETSC_TRUE;
    PetscCall(PetscFree(dofs[i]));
  }
  PetscCheck(set_rho != set_m, comm, PETSC_ERR_ARG_WRONG, "Give exactly one of -%sdensity and -%smass", pre, pre);
  PetscCheck(!set_rho || (density > 0 && PetscIsNormalReal(density)), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sdensity must be positive [kg/m^3], got %g", pre, (double)density);
  PetscCheck(!set_m || (mass > 0 && PetscIsNormalReal(mass)), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%smass must be positive [kg], got %g", pre, (double)mass);
  PetscCheck(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%squaternion must be a nonzero 4-vector w,x,y,z, got 0,0,0,0", pre);
  /* the shape reads and checks its own sizes, then sets the body to it */
  PetscCheck(ops->SetFromOptions, comm, PETSC_ERR_SUP, "A %s body cannot be set from options (-%sshape %s)", ops->name, pre, ops->name);
  PetscCall(ops->SetFromOptions(b, comm, prefix));
  if (set_rho) PetscCall(SphBodySetDensity(b, density));
  else PetscCall(SphBodySetMass(b, mass));
  PetscCall(SphBodySetState(b, set_x ? x : NULL, q, v, w));
  PetscCall(SphBodySetFixed(b, fixed));
  PetscCall(SphBodySetMaterial(b, kn, e, mu));
  PetscFunctionReturn(0);
}

void SphBodyKineticEnergy(const SphBody *b, PetscReal *etrans, PetscReal *erot)
{
  if (etrans) *etrans = 0.5 * b->mass * (b->v[0] * b->v[0] + b->v[1] * b->v[1] + b->v[2] * b->v[2]);
  if (erot) *erot = 0.5 * (b->w[0] * b->L[0] + b->w[1] * b->L[1] + b->w[2] * b->L[2]);
}

PetscErrorCode SphBodyView(const SphBody *b, PetscViewer viewer)
{
  PetscReal et, er;

  PetscFunctionBeginUser;
  if (!b->ops) PetscCall(PetscViewerASCIIPrintf(viewer, "Rigid body: no shape set"));
  else if (b->ops->View) PetscCall(b->ops->View(b, viewer));
  else PetscCall(PetscViewerASCIIPrintf(viewer, "Rigid body: %s", b->ops->name));
  PetscCall(PetscViewerASCIIPrintf(viewer, "\n  volume %.6g m^3, density %.6g kg/m^3, mass %.6g kg\n", (double)b->volume, (double)b->density, (double)b->mass));
  PetscCall(PetscViewerASCIIPrintf(viewer, "  inertia about the centre of mass, body frame [kg m^2]: [%.6g %.6g %.6g; %.6g %.6g %.6g; %.6g %.6g %.6g]\n", (double)b->Ib[0], (double)b->Ib[1], (double)b->Ib[2], (double)b->Ib[3], (double)b->Ib[4],
                                   (double)b->Ib[5], (double)b->Ib[6], (double)b->Ib[7], (double)b->Ib[8]));
  PetscCall(PetscViewerASCIIPrintf(viewer, "  contact material: kn %g N/m, restitution %g, friction %g\n", (double)b->kn, (double)b->e, (double)b->mu));
  PetscCall(PetscViewerASCIIPrintf(viewer, "  principal moments %.6g, %.6g, %.6g kg m^2 about body axes (%.4f, %.4f, %.4f), (%.4f, %.4f, %.4f), (%.4f, %.4f, %.4f)\n", (double)b->Ip[0], (double)b->Ip[1], (double)b->Ip[2], (double)b->axes[0],
                                   (double)b->axes[3], (double)b->axes[6], (double)b->axes[1], (double)b->axes[4], (double)b->axes[7], (double)b->axes[2], (double)b->axes[5], (double)b->axes[8]));
  {
    PetscBool any = PETSC_FALSE;
    for (int k = 0; k < 6; k++) any = (PetscBool)(any || b->fixed[k]);
    if (any) {
      PetscCall(PetscViewerASCIIPrintf(viewer, "  fixed degrees of freedom:"));
      for (int k = 0; k < 6; k++)
        if (b->fixed[k]) PetscCall(PetscViewerASCIIPrintf(viewer, " %s (%g)", DofNames[k], (double)(k < 3 ? b->vfix[k] : b->wfix[k - 3])));
      PetscCall(PetscViewerASCIIPrintf(viewer, "\n"));
    }
  }
  SphBodyKineticEnergy(b, &et, &er);
  PetscCall(PetscViewerASCIIPrintf(viewer, "  x (%g, %g, %g) m, q (%g, %g, %g, %g), v (%g, %g, %g) m/s, w (%g, %g, %g) rad/s, L (%g, %g, %g) kg m^2/s\n", (double)b->x[0], (double)b->x[1], (double)b->x[2], (double)b->q[0], (double)b->q[1],
                                   (double)b->q[2], (double)b->q[3], (double)b->v[0], (double)b->v[1], (double)b->v[2], (double)b->w[0], (double)b->w[1], (double)b->w[2], (double)b->L[0], (double)b->L[1], (double)b->L[2]));
  PetscCall(PetscViewerASCIIPrintf(viewer, "  kinetic energy %g J (translation) + %g J (rotation), gravity (%g, %g, %g) m/s^2\n", (double)et, (double)er, (double)b->g[0], (double)b->g[1], (double)b->g[2]));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------------
   Newton-Euler (eqs. 8-9), predictor and corrector. */
PetscErrorCode SphBodyPredict(SphBody *b, PetscReal dt, const PetscReal F[3], const PetscReal T[3])
{
  const PetscReal h = 0.5 * dt;

  PetscFunctionBeginUser;
  PetscCheck(b->mass > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Set the body's density or mass before moving it");
  for (int d = 0; d < 3; d++) {
    b->xn[d] = b->x[d];
    b->vn[d] = b->v[d];
    b->wn[d] = b->w[d];
    b->Ln[d] = b->L[d];
  }
  for (int k = 0; k < 4; k++) b->qn[k] = b->q[k];
  for (int d = 0; d < 3; d++) {
    b->x[d] = b->xn[d] + h * b->vn[d];
    b->v[d] = b->fixed[d] ? b->vfix[d] : b->vn[d] + h * ((F ? F[d] : 0) / b->mass + b->g[d]); /* eq. 8 */
    b->L[d] = b->Ln[d] + h * (T ? T[d] : 0);                                                  /* eq. 9 */
  }
  QuatExp(b->wn, h, b->qn, b->q);
  QuatToR(b->q, b->R);
  SolveOmega(b);
  b->predicted = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphBodyCorrect(SphBody *b, PetscReal dt, const PetscReal F[3], const PetscReal T[3])
{
  const PetscReal h = 0.5 * dt;
  PetscReal       wh[3];

  PetscFunctionBeginUser;
  PetscCheck(b->predicted, PETSC_COMM_SELF, PETSC_ERR_ORDER, "SphBodyCorrect needs a SphBodyPredict of the same step first");
  for (int d = 0; d < 3; d++) {
    const PetscReal v1 = b->fixed[d] ? b->vfix[d] : b->vn[d] + dt * ((F ? F[d] : 0) / b->mass + b->g[d]);
    b->x[d]            = b->xn[d] + h * (b->vn[d] + v1);
    b->v[d]            = v1;
    b->L[d]            = b->Ln[d] + dt * (T ? T[d] : 0);
    wh[d]              = b->w[d]; /* the half-step angular velocity */
  }
  QuatExp(wh, dt, b->qn, b->q);
  QuatToR(b->q, b->R);
  SolveOmega(b);
  b->predicted = PETSC_FALSE;
  PetscFunctionReturn(0);
}
