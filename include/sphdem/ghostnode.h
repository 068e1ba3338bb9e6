#ifndef SPHDEM_GHOSTNODE_H
#define SPHDEM_GHOSTNODE_H
/* A field of the water read at a point x_g that is not a particle (a ghost node of the modified
   dynamic boundary, English et al. 2022, Comput. Part. Mech. 9: 1-15; after Liu and Liu 2006) by a first-order
   consistent SPH interpolation: with V_j = m_j / rho_j and W_j = W(|x_g - x_j|), the value and the
   gradient at x_g solve
     sum_j V_j W_j      [1, (x_j - x_g)^T] (rho_g, grad rho_g) = sum_j m_j W_j
     sum_j V_j dW_j/dx_g [1, (x_j - x_g)^T] (rho_g, grad rho_g) = sum_j m_j dW_j/dx_g
   (four equations in 3D), exact for a density linear in space whatever the neighbours' layout
   (tests/test_ghostnode.c). Where the 4 x 4 matrix is near singular (few neighbours, all on one
   side: a node above the free surface, the tip of a corner), the gradient cannot be read from the
   water and a given one, G, is assumed instead: the Shepard value at the neighbours' kernel-weighted
   centre x_c = sum V_j W_j x_j / sum V_j W_j, carried to x_b along G,
     rho_b = sum m_j W_j / sum V_j W_j + G . (x_b - x_c),
   exact for a density linear along G (with G the hydrostatic gradient rho0 g / c0^2, a node above
   the water reads the pressure falling to the surface instead of the top layer's mean). */
#include <petscsys.h>

typedef struct {
  PetscReal A[16]; /* row-major, rows: the W equation, then the three gradient equations */
  PetscReal b[4];
} SphGhostSums;

static inline void SphGhostSumsZero(SphGhostSums *s)
{
  for (int k = 0; k < 16; k++) s->A[k] = 0;
  for (int k = 0; k < 4; k++) s->b[k] = 0;
}

/* Neighbours k < n of the node, each given by r_k = x_k - x_g (rx, ry, rz), W and F = (1/r) dW/dr at
   |r_k| (kernel.h), its mass m and volume V = m / rho; dW/dx_g = -F r. The matrix's lower right block
   sum V F r r^T is symmetric: 13 sums and 4 right-hand sides, accumulated in one loop that the
   compiler vectorises (an OpenMP simd reduction: the order of the additions is fixed by n and the
   list, so a node's value does not depend on anything but its neighbours' order). */
static inline void SphGhostSumsAccumulate(SphGhostSums *s, PetscInt n, const PetscReal *restrict rx, const PetscReal *restrict ry, const PetscReal *restrict rz, const PetscReal *restrict W, const PetscReal *restrict F, const PetscReal *restrict m,
                                          const PetscReal *restrict V)
{
  PetscReal a0 = 0, ax = 0, ay = 0, az = 0, fx = 0, fy = 0, fz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0, b0 = 0, bx = 0, by = 0, bz = 0;
#pragma omp simd reduction(+ : a0, ax, ay, az, fx, fy, fz, xx, xy, xz, yy, yz, zz, b0, bx, by, bz)
  for (PetscInt k = 0; k < n; k++) {
    const PetscReal vw = V[k] * W[k], vf = -V[k] * F[k], mw = m[k] * W[k], mf = -m[k] * F[k];
    a0 += vw;
    ax += vw * rx[k];
    ay += vw * ry[k];
    az += vw * rz[k];
    fx += vf * rx[k];
    fy += vf * ry[k];
    fz += vf * rz[k];
    xx += vf * rx[k] * rx[k];
    xy += vf * rx[k] * ry[k];
    xz += vf * rx[k] * rz[k];
    yy += vf * ry[k] * ry[k];
    yz += vf * ry[k] * rz[k];
    zz += vf * rz[k] * rz[k];
    b0 += mw;
    bx += mf * rx[k];
    by += mf * ry[k];
    bz += mf * rz[k];
  }
  {
    /* rows: the W equation (w = W, q = (1, r)), then the gradient equations (w = -F r_i) */
    const PetscReal A[16] = {a0, ax, ay, az, fx, xx, xy, xz, fy, xy, yy, yz, fz, xz, yz, zz};
    for (int k = 0; k < 16; k++) s->A[k] += A[k];
    s->b[0] += b0;
    s->b[1] += bx;
    s->b[2] += by;
    s->b[3] += bz;
  }
}

/* The right-hand side of the same system for another field f of the water (a velocity component):
   bf = sum_k V_k f_k [W_k, -F_k r_k] (for the density, V rho = m: the b of SphGhostSums). */
static inline void SphGhostFieldAccumulate(PetscInt n, const PetscReal *restrict rx, const PetscReal *restrict ry, const PetscReal *restrict rz, const PetscReal *restrict W, const PetscReal *restrict F, const PetscReal *restrict V,
                                           const PetscReal *restrict f, PetscReal bf[4])
{
  PetscReal b0 = 0, bx = 0, by = 0, bz = 0;
#pragma omp simd reduction(+ : b0, bx, by, bz)
  for (PetscInt k = 0; k < n; k++) {
    const PetscReal vf = V[k] * f[k], g = -vf * F[k];
    b0 += vf * W[k];
    bx += g * rx[k];
    by += g * ry[k];
    bz += g * rz[k];
  }
  bf[0] = b0;
  bf[1] = bx;
  bf[2] = by;
  bf[3] = bz;
}

/* Gaussian elimination with partial pivoting of the scaled system (unknowns: the value and h times
   the gradient; the gradient rows times h, so that det is dimensionless) for the right-hand side b;
   returns |det| and u (u[0] the value at the node). */
static inline PetscReal SphGhostSumsFirstOrder(const SphGhostSums *s, PetscReal h, const PetscReal b[4], PetscReal u[4])
{
  PetscReal M[4][5];
  PetscReal det = 1;

  for (int i = 0; i < 4; i++) {
    const PetscReal ri = i ? h : 1;
    for (int k = 0; k < 4; k++) M[i][k] = ri * s->A[4 * i + k] / (k ? h : 1);
    M[i][4] = ri * b[i];
  }
  for (int c = 0; c < 4; c++) {
    int p = c;
    for (int i = c + 1; i < 4; i++)
      if (PetscAbsReal(M[i][c]) > PetscAbsReal(M[p][c])) p = i;
    if (p != c) {
      for (int k = 0; k < 5; k++) {
        const PetscReal t = M[c][k];
        M[c][k]           = M[p][k];
        M[p][k]           = t;
      }
      det = -det;
    }
    det *= M[c][c];
    if (M[c][c] == 0) return 0;
    for (int i = c + 1; i < 4; i++) {
      const PetscReal f = M[i][c] / M[c][c];
      for (int k = c; k < 5; k++) M[i][k] -= f * M[c][k];
    }
  }
  for (int i = 3; i >= 0; i--) {
    PetscReal t = M[i][4];
    for (int k = i + 1; k < 4; k++) t -= M[i][k] * u[k];
    u[i] = t / M[i][i];
  }
  return PetscAbsReal(det);
}

/* A field's value at the node itself, x_g, from its right-hand side bf (SphGhostFieldAccumulate):
   first order where |det A| >= det_min, else the Shepard value; PETSC_FALSE with no neighbour. */
static inline PetscBool SphGhostFieldSolve(const SphGhostSums *s, PetscReal h, PetscReal det_min, const PetscReal bf[4], PetscReal *value)
{
  PetscReal u[4];

  if (!(s->A[0] > 0)) return PETSC_FALSE;
  if (SphGhostSumsFirstOrder(s, h, bf, u) >= det_min) *value = u[0];
  else *value = bf[0] / s->A[0];
  return PETSC_TRUE;
}

/* The value at x_b = x_g + e (e = x_b - x_g): first order if |det A| >= det_min (A's rows scaled to
   be dimensionless by the smoothing length h), else the Shepard value carried along the assumed
   gradient G; *order 1 or 0, or -1 (and *value untouched) with no neighbour. */
static inline void SphGhostSumsSolve(const SphGhostSums *s, PetscReal h, PetscReal det_min, const PetscReal G[3], const PetscReal e[3], PetscReal *value, int *order)
{
  PetscReal u[4];

  if (!(s->A[0] > 0)) {
    *order = -1;
    return;
  }
  if (SphGhostSumsFirstOrder(s, h, s->b, u) >= det_min) {
    /* u = (rho_g, h grad rho_g) */
    *value = u[0] + (u[1] * e[0] + u[2] * e[1] + u[3] * e[2]) / h;
    *order = 1;
  } else {
    /* x_b - x_c = e - sum V_j W_j r_j / sum V_j W_j (r_j = x_j - x_g) */
    PetscReal v = s->b[0] / s->A[0];
    for (int d = 0; d < 3; d++) v += G[d] * (e[d] - s->A[1 + d] / s->A[0]);
    *value = v;
    *order = 0;
  }
}
#endif
