/* The ghost-node interpolation of the mdbc boundary rule (ghostnode.h): the value it carries back to
   the boundary particle is exact for a density linear in space, whatever the neighbours' masses and
   layout: a full kernel support, the half support of a wall (the water on one side of a plane
   through the node), and the quarter support of an edge; with too few neighbours for the first-order
   system it falls back to the Shepard value carried along an assumed gradient, exact for a density
   linear along that gradient (a hydrostatic one above a corner's tip); with none it says so. */
#include <sphdem/ghostnode.h>
#include <sphdem/kernel.h>
#include "testutil.h"

/* rho = a + b . x at x */
static PetscReal Linear(const PetscReal x[3])
{
  return 1000.0 + 30.0 * x[0] - 45.0 * x[1] + 120.0 * x[2];
}
static PetscReal Constant(const PetscReal x[3])
{
  return 1000.0;
}
/* a velocity component linear in space [m/s] */
static PetscReal Velocity(const PetscReal x[3])
{
  return 0.3 - 20.0 * x[0] + 45.0 * x[1] + 70.0 * x[2];
}

/* rho linear along z only: a hydrostatic density */
static PetscReal Vertical(const PetscReal x[3])
{
  return 1000.0 - 0.44 * x[2];
}

/* Neighbours on a jittered lattice of spacing dp around xg within the support, kept where keep(r)
   (r = x_j - x_g); returns the value at xb and its order. */
static PetscReal Velocity(const PetscReal x[3]); /* below */
/* ... and, with vnode, a velocity component's value at x_g itself (SphGhostFieldSolve) */
static void Interpolate(const SphKernel *K, PetscReal dp, const PetscReal xg[3], const PetscReal xb[3], PetscBool (*keep)(const PetscReal r[3]), PetscReal (*field)(const PetscReal x[3]), const PetscReal G[3], PetscReal *value, int *order,
                        PetscInt *nn, PetscReal *vnode)
{
  PetscReal       u[2197];
  SphGhostSums    S;
  const PetscReal e[3] = {xb[0] - xg[0], xb[1] - xg[1], xb[2] - xg[2]};
  PetscInt        k    = 0;
  PetscReal       rx[2197], ry[2197], rz[2197], W[2197], F[2197], m[2197], V[2197];

  SphGhostSumsZero(&S);
  *nn = 0;
  for (int i = -6; i <= 6; i++)
    for (int j = -6; j <= 6; j++)
      for (int l = -6; l <= 6; l++, k++) {
        const PetscReal r[3] = {dp * (i + 0.3 * (TestUniform(k, 0) - 0.5)), dp * (j + 0.3 * (TestUniform(k, 1) - 0.5)), dp * (l + 0.3 * (TestUniform(k, 2) - 0.5))};
        const PetscReal rr = PetscSqrtReal(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), x[3] = {xg[0] + r[0], xg[1] + r[1], xg[2] + r[2]};
        if (rr >= K->support || !keep(r)) continue;
        const PetscReal rho = field(x);
        rx[*nn]             = r[0];
        ry[*nn]             = r[1];
        rz[*nn]             = r[2];
        W[*nn]              = SphKernelW(K, SPH_KERNEL_WENDLAND, rr);
        F[*nn]              = SphKernelF(K, SPH_KERNEL_WENDLAND, rr);
        m[*nn]              = rho * dp * dp * dp * (0.8 + 0.4 * TestUniform(k, 3));
        V[*nn]              = m[*nn] / rho;
        u[*nn]              = Velocity(x);
        (*nn)++;
      }
  SphGhostSumsAccumulate(&S, *nn, rx, ry, rz, W, F, m, V);
  if (vnode) {
    PetscReal bf[4];
    SphGhostFieldAccumulate(*nn, rx, ry, rz, W, F, V, u, bf);
    if (!SphGhostFieldSolve(&S, K->h, 1e-3, bf, vnode)) *vnode = -1e300;
  }
  *value = -1;
  SphGhostSumsSolve(&S, K->h, 1e-3, G, e, value, order);
}

static PetscBool All(const PetscReal r[3])
{
  return PETSC_TRUE;
}
static PetscBool Half(const PetscReal r[3])
{
  return (PetscBool)(r[2] > -0.2e-3);
} /* water above a floor just below the node */
static PetscBool Quarter(const PetscReal r[3])
{
  return (PetscBool)(r[2] > 0 && r[0] > 0);
} /* an edge */
static PetscBool Few(const PetscReal r[3])
{
  return (PetscBool)(r[2] > 1.5e-3 && r[0] > 1.5e-3 && r[1] > 1.5e-3);
} /* a corner's tip */
static PetscBool None(const PetscReal r[3])
{
  return PETSC_FALSE;
}

int main(int argc, char **argv)
{
  SphKernel       K;
  const PetscReal dp = 1e-3, xg[3] = {0.01, 0.02, 0.003}, xb[3] = {0.01, 0.02, 0.003 - 2.5e-3}; /* a third-layer particle */
  struct {
    const char *name;
    PetscBool (*keep)(const PetscReal r[3]);
  } cases[] = {
      {"full support", All},
      {"half support (a wall)", Half},
      {"quarter support (an edge)", Quarter},
  };
  const PetscReal G0[3] = {0, 0, 0}, Gz[3] = {0, 0, -0.44};
  PetscReal       v, vn;
  int             order;
  PetscInt        nn;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(SphKernelSetUp(&K, SPH_KERNEL_WENDLAND, 1.2 * PetscSqrtReal(3.0) * dp));
  for (size_t c = 0; c < sizeof(cases) / sizeof(cases[0]); c++) {
    const PetscReal exact = Linear(xb);
    Interpolate(&K, dp, xg, xb, cases[c].keep, Linear, G0, &v, &order, &nn, &vn);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %4" PetscInt_FMT " neighbours, order %d: rho_b %.12f, exact %.12f, error %.2e\n", cases[c].name, nn, order, (double)v, (double)exact, (double)PetscAbsReal(v - exact)));
    PetscCheck(order == 1 && PetscAbsReal(v - exact) <= 1e-10 * exact, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: the first-order ghost-node value %.15g is not the linear field's %.15g (order %d)", cases[c].name, (double)v, (double)exact, order);
    /* the mirrored velocities' interpolation: a linear velocity at the node itself */
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s velocity at the node %.12f, exact %.12f\n", "", (double)vn, (double)Velocity(xg)));
    PetscCheck(PetscAbsReal(vn - Velocity(xg)) <= 1e-10, PETSC_COMM_SELF, PETSC_ERR_PLIB, "%s: the first-order velocity at the node %.15g is not the linear field's %.15g", cases[c].name, (double)vn, (double)Velocity(xg));
  }
  Interpolate(&K, dp, xg, xb, Few, Constant, G0, &v, &order, &nn, &vn);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %4" PetscInt_FMT " neighbours, order %d: rho_b %.12f\n", "a corner's tip (constant)", nn, order, (double)v));
  PetscCheck(nn > 0 && order == 0 && PetscAbsReal(v - 1000.0) <= 1e-10, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Too few neighbours (%" PetscInt_FMT "): expected the Shepard value 1000 (order 0), got %.15g (order %d)", nn, (double)v, order);
  /* its velocity: the Shepard mean of the neighbours' (all 1.5 dp and more beyond the node in +x, +y
     and +z, where the field grows by 95 m/s per m), not the node's */
  PetscCheck(vn > Velocity(xg) + 95 * 1.5e-3 && vn < Velocity(xg) + 95 * K.support, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Too few neighbours: expected the Shepard velocity of the neighbours, got %.15g (the node's: %.15g)", (double)vn,
             (double)Velocity(xg));
  {
    /* the same tip with a hydrostatic density: the neighbours' centre lies above x_b by 2.5 dp and more */
    const PetscReal exact = Vertical(xb);
    Interpolate(&K, dp, xg, xb, Few, Vertical, Gz, &v, &order, &nn, NULL);
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %4" PetscInt_FMT " neighbours, order %d: rho_b %.12f, exact %.12f\n", "a corner's tip (hydrostatic)", nn, order, (double)v, (double)exact));
    PetscCheck(order == 0 && PetscAbsReal(v - exact) <= 1e-10 * exact, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Too few neighbours, hydrostatic density: expected %.15g carried along the given gradient, got %.15g (order %d)", (double)exact, (double)v,
               order);
    Interpolate(&K, dp, xg, xb, Few, Vertical, G0, &v, &order, &nn, NULL);
    PetscCheck(PetscAbsReal(v - exact) > 1e-7 * exact, PETSC_COMM_SELF, PETSC_ERR_PLIB, "The check above cannot fail: the plain Shepard value %.15g already equals %.15g", (double)v, (double)exact);
  }
  v = 123.0;
  Interpolate(&K, dp, xg, xb, None, Constant, G0, &v, &order, &nn, &vn);
  PetscCheck(vn == -1e300, PETSC_COMM_SELF, PETSC_ERR_PLIB, "No neighbour: expected no velocity, got %g", (double)vn);
  PetscCheck(order == -1, PETSC_COMM_SELF, PETSC_ERR_PLIB, "No neighbour: expected order -1, got %d", order);
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "ghost node: OK\n"));
  PetscCall(PetscFinalize());
  return 0;
}
