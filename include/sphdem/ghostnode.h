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

/* One neighbour j: r = x_j - x_g, W and F = (1/r) dW/dr at |r| (kernel.h), its mass and density.
   dW/dx_g = -F r. */
static inline void SphGhostSumsAdd(SphGhostSums *s, const PetscReal r[3], PetscReal W, PetscReal F, PetscReal m, PetscReal rho)
{
  const PetscReal V = m / rho, w[4] = {W, -F * r[0], -F * r[1], -F * r[2]}, q[4] = {1, r[0], r[1], r[2]};
  for (int i = 0; i < 4; i++) {
    s->b[i] += m * w[i];
    for (int k = 0; k < 4; k++) s->A[4 * i + k] += V * w[i] * q[k];
  }
}

/* The value at x_b = x_g + e (e = x_b - x_g): first order if |det A| >= det_min (A's rows scaled to
   be dimensionless by the smoothing length h), else the Shepard value carried along the assumed
   gradient G; *order 1 or 0, or -1 (and *value untouched) with no neighbour. */
static inline void SphGhostSumsSolve(const SphGhostSums *s, PetscReal h, PetscReal det_min, const PetscReal G[3], const PetscReal e[3], PetscReal *value, int *order)
{
  PetscReal M[4][5];
  PetscReal det = 1;

  if (!(s->A[0] > 0)) {
    *order = -1;
    return;
  }
  /* scaled: unknowns (rho_g, h grad rho_g), gradient rows times h, so that det is dimensionless */
  for (int i = 0; i < 4; i++) {
    const PetscReal ri = i ? h : 1;
    for (int k = 0; k < 4; k++) M[i][k] = ri * s->A[4 * i + k] / (k ? h : 1);
    M[i][4] = ri * s->b[i];
  }
  /* Gaussian elimination with partial pivoting */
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
    if (M[c][c] == 0) break;
    for (int i = c + 1; i < 4; i++) {
      const PetscReal f = M[i][c] / M[c][c];
      for (int k = c; k < 5; k++) M[i][k] -= f * M[c][k];
    }
  }
  if (PetscAbsReal(det) >= det_min) {
    PetscReal u[4];
    for (int i = 3; i >= 0; i--) {
      PetscReal t = M[i][4];
      for (int k = i + 1; k < 4; k++) t -= M[i][k] * u[k];
      u[i] = t / M[i][i];
    }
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
