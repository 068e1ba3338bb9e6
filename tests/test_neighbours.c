/* Unit test of the pair sweep through the whole step set-up (src/domain.c, src/halo.c, src/grid.c,
   src/fluid.c), run on 1, 2 and 3 ranks: the neighbour search must find exactly the pairs within 2h.

   A few thousand particles at deterministic pseudo-random positions in a box (the same set on every
   rank count: every rank generates all of them and keeps id % size == rank), about 15 % fixed and
   3 % moving boundary particles, densities within 1 % of rho0, 40 % of them below it (so that their
   pressure, the equation of state's, is negative: water in tension pulls on boundary particles,
   and the sweep must keep the sign in pairs of a fluid and a boundary particle), masses of
   about rho0 times the box's volume per particle (half of them equal; so that the kernel's weights
   m_j/rho_j W_ij sum to about 1, as in a fluid, which the fixed-point XSPH sums assume), and
   velocity v = x. The step is set up as SphTSSolve does it: SphDomainUpdate, SphParticlesGetFields,
   SphHaloUpdate, SphFluidComputeRates on {owned, ghosts}, with the laminar viscosity, artificial
   viscosity and density diffusion off and XSPH on (eps = 0.5), so that
     drho_i = sum_j m_j (x_i - x_j).(v_i - v_j) F(r_ij),
     acc_i  = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) (x_i - x_j) F(r_ij)
   summed over every j within 2h except when neither i nor j is fluid, and for fluid i (eq. 7)
     xsph_i = eps sum_j m_j 2 / (rho_i + rho_j) (v_j - v_i) W(r_ij) over fluid j. Every particle is gathered to
   every rank (MPI_Allgatherv) and these sums are computed brute force, O(N^2), for the owned
   particles (with p/rho^2 rounded to single precision, as the sweep holds it); they must agree
   within 1e-10 of the largest value. The XSPH correction is summed in fixed point (fluid.h): each
   pair's term is rounded to the nearest quantum, so it must agree within half a quantum per fluid
   neighbour (and the quantum must be below 1e-4 of the largest correction, or the check would be
   loose); with every mass equal, the water's XSPH corrections must sum to exactly 0 quanta over all
   ranks (each pair gives its two particles opposite integers). The pair count summed over ranks
   must equal the brute-force count: pairs of two particles of one rank once, pairs across ranks
   twice (each rank sees the pair with its own particle). The acoustic statistic mumax =
   max h |v_ij.x_ij| / (r^2 + eta^2) must match too.
   Options: -n (particles, default 3000), -sph_kernel (as the solver; the densities reach
   p = -0.055 B). */
#include <sphdem/domain.h>
#include <sphdem/fluid.h>
#include <sphdem/log.h>
#include "testutil.h"
#include <stdint.h>

/* Deterministic uniform numbers in [0, 1) from (id, k): splitmix64 of a combined key. */

int main(int argc, char **argv)
{
  MPI_Comm        comm;
  PetscMPIInt     rank, size;
  SphFluid        fl;
  SphGrid         grid;
  SphPartition    part;
  SphHalo         halo;
  SphDomain       dom;
  SphParticles    ps;
  SphFields       f;
  TestGlobal      G;
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {1.2, 0.8, 0.6}, g[3] = {0, 0, -9.81}, dp = 0.04;
  PetscInt        N      = 3000;
  PetscReal       loc[8] = {0, 0, 0, 0, 0, 0, 0, 0}, glob[8], support2, errdr = 0, erracc = 0, errxs = 0, mumax_bf = 0, mumax_glob, mumax_bf_glob;
  PetscLogDouble  pl[4], pg[4];

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Pair sweep against brute force on 1-3 ranks"));
  PetscCall(SphLogRegister());
  comm = PETSC_COMM_WORLD;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-n", &N, NULL));

  PetscCall(TestFluidSetUp(comm, dp, g, 0.5, &fl));
  PetscCall(TestSetUpModules(comm, &fl, lo, hi, &grid, &part, &halo, &dom, &ps));
  PetscCall(TestCreateRandomParticles(&ps, N, lo, hi));
  PetscCall(SphParticlesGetFields(&ps, &f));
  for (PetscInt k = 0; k < f.n; k++) {
    const PetscInt64 i = f.id[k];
    for (int d = 0; d < 3; d++) f.v[3 * k + d] = f.x[3 * k + d];
    f.rho[k] = fl.rho0 * (1.0 + 0.01 * (2.0 * TestUniform(i, 4) - 0.8)); /* 40 % below rho0: in tension */
    /* half of them of one mass, so that the sweep's branch for pairs of equal masses (XSPH) is tested too */
    f.m[k] = fl.rho0 * (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]) / N * (TestUniform(i, 5) < 0.5 ? 1.1 : 1.0 + 0.2 * TestUniform(i, 7));
  }
  PetscCall(TestEvaluate(&dom, &ps, &grid, &part, &halo, &fl, &f, PETSC_TRUE));

  /* brute force over all particles for the owned ones */
  PetscCall(TestGatherAll(comm, &f, N, &G));
  support2 = fl.kernel.support * fl.kernel.support;
  {
    PetscReal *dr, *ac, *xs, maxdr = 0, maxac = 0, maxxs = 0, mx[3], MX[3];
    PetscInt  *nxs; /* fluid neighbours of a fluid particle: the XSPH terms */
    PetscCall(PetscCalloc4(f.n, &dr, 3 * f.n, &ac, 3 * f.n, &xs, f.n, &nxs));
    for (PetscInt i = 0; i < f.n; i++) {
      const PetscInt64 a = f.id[i];
      /* p/rho^2 rounded to single precision as the sweep keeps it (fluid.h), so that this
         comparison tests the pair set and the pair terms to 1e-10, not that rounding */
      const PetscReal Pa = (float)(SphFluidPressure(&fl, G.rho[a]) * (1.0 / G.rho[a]) * (1.0 / G.rho[a]));
      for (PetscInt64 b = 0; b < N; b++) {
        if (b == a) continue;
        const PetscReal dx = G.x[3 * a] - G.x[3 * b], dy = G.x[3 * a + 1] - G.x[3 * b + 1], dz = G.x[3 * a + 2] - G.x[3 * b + 2];
        const PetscReal r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= support2) continue;
        if (G.kind[a] != SPH_KIND_FLUID && G.kind[b] != SPH_KIND_FLUID) continue;
        const PetscReal F     = SphKernelF(&fl.kernel, fl.ktype, PetscSqrtReal(r2));
        const PetscReal vdr   = (G.v[3 * a] - G.v[3 * b]) * dx + (G.v[3 * a + 1] - G.v[3 * b + 1]) * dy + (G.v[3 * a + 2] - G.v[3 * b + 2]) * dz;
        const PetscReal Pb    = (float)(SphFluidPressure(&fl, G.rho[b]) * (1.0 / G.rho[b]) * (1.0 / G.rho[b]));
        const PetscBool mixed = (PetscBool)(G.kind[a] != SPH_KIND_FLUID || G.kind[b] != SPH_KIND_FLUID);
        const PetscReal pij   = Pa + Pb;
        if (mixed && (Pa < 0 || Pb < 0)) loc[5] += 1; /* fluid-boundary pairs in tension */
        dr[i] += G.m[b] * vdr * F;
        ac[3 * i] -= G.m[b] * pij * dx * F;
        ac[3 * i + 1] -= G.m[b] * pij * dy * F;
        ac[3 * i + 2] -= G.m[b] * pij * dz * F;
        if (!mixed) {
          const PetscReal w = fl.eps * G.m[b] * SphKernelW(&fl.kernel, fl.ktype, PetscSqrtReal(r2)) * 2.0 / (G.rho[a] + G.rho[b]);
          for (int d = 0; d < 3; d++) xs[3 * i + d] += w * (G.v[3 * b + d] - G.v[3 * a + d]);
          nxs[i]++;
        }
        mumax_bf = PetscMax(mumax_bf, PetscAbsReal(fl.h * vdr / (r2 + fl.eta2)));
        if (G.owner[b] != rank) loc[0] += 1; /* cross-rank: this rank's share */
        else if (b > a) loc[0] += 1;         /* same rank: once */
      }
      maxdr = PetscMax(maxdr, PetscAbsReal(dr[i]));
      for (int d = 0; d < 3; d++) maxac = PetscMax(maxac, PetscAbsReal(ac[3 * i + d]));
      for (int d = 0; d < 3; d++) maxxs = PetscMax(maxxs, PetscAbsReal(xs[3 * i + d]));
    }
    mx[0] = maxdr;
    mx[1] = maxac;
    mx[2] = maxxs;
    PetscCall(MPIU_Allreduce(mx, MX, 3, MPIU_REAL, MPIU_MAX, comm));
    PetscCheck(MX[2] > 0, comm, PETSC_ERR_PLIB, "No XSPH correction anywhere: the XSPH check would test nothing");
    PetscCheck(fl.xsph_unit <= 1e-4 * MX[2], comm, PETSC_ERR_PLIB, "XSPH quantum %g m/s is above 1e-4 of the largest correction %g m/s: the fixed point is too coarse", (double)fl.xsph_unit, (double)MX[2]);
    for (PetscInt i = 0; i < f.n; i++) {
      const PetscReal e = PetscAbsReal(fl.drho[0][i] - dr[i]) / MX[0];
      PetscCheck(e <= 1e-10, PETSC_COMM_SELF, PETSC_ERR_PLIB, "[%d] particle %" PetscInt64_FMT " (kind %" PetscInt_FMT "): sweep drho = %.15g, brute force %.15g: error %.3e of the largest |drho| %.6g, tolerance 1e-10", rank, f.id[i], f.kind[i],
                 (double)fl.drho[0][i], (double)dr[i], (double)e, (double)MX[0]);
      errdr = PetscMax(errdr, e);
      for (int d = 0; d < 3; d++) {
        const PetscReal ea = PetscAbsReal(fl.acc[0][3 * i + d] - ac[3 * i + d]) / MX[1];
        PetscCheck(ea <= 1e-10, PETSC_COMM_SELF, PETSC_ERR_PLIB, "[%d] particle %" PetscInt64_FMT " (kind %" PetscInt_FMT "): sweep acc[%d] = %.15g, brute force %.15g: error %.3e of the largest |acc| %.6g, tolerance 1e-10", rank, f.id[i], f.kind[i],
                   d, (double)fl.acc[0][3 * i + d], (double)ac[3 * i + d], (double)ea, (double)MX[1]);
        erracc = PetscMax(erracc, ea);
      }
      if (f.kind[i] != SPH_KIND_FLUID) continue; /* the integrator reads XSPH for the water only */
      for (int d = 0; d < 3; d++) {
        /* in quanta: the sweep rounds each of the nxs terms by at most half a quantum */
        const PetscReal ex = PetscAbsReal(fl.xsph[0][3 * i + d] * fl.xsph_unit - xs[3 * i + d]) / fl.xsph_unit, tol = 0.5 * nxs[i] + 1e-6;
        PetscCheck(ex <= tol, PETSC_COMM_SELF, PETSC_ERR_PLIB, "[%d] particle %" PetscInt64_FMT ": sweep xsph[%d] = %.15g, brute force %.15g m/s: error %.3f quanta of %g m/s, tolerance half a quantum per term, %g", rank, f.id[i], d,
                   (double)(fl.xsph[0][3 * i + d] * fl.xsph_unit), (double)xs[3 * i + d], (double)ex, (double)fl.xsph_unit, (double)tol);
        errxs = PetscMax(errxs, ex / PetscMax(nxs[i], 1));
      }
    }
    loc[1] = errdr;
    loc[2] = erracc;
    loc[3] = MX[0];
    loc[4] = MX[1];
    loc[6] = errxs;
    loc[7] = MX[2];
    PetscCall(PetscFree4(dr, ac, xs, nxs));
  }
  pl[0] = fl.npairs;
  pl[1] = loc[0];
  pl[2] = (PetscLogDouble)halo.ng;
  pl[3] = loc[5];
  PetscCall(MPIU_Allreduce(pl, pg, 4, MPIU_PETSCLOGDOUBLE, MPI_SUM, comm));
  PetscCall(MPIU_Allreduce(loc + 1, glob + 1, 2, MPIU_REAL, MPIU_MAX, comm));
  PetscCall(MPIU_Allreduce(loc + 6, glob + 6, 1, MPIU_REAL, MPIU_MAX, comm));
  PetscCall(MPIU_Allreduce(&fl.mumax, &mumax_glob, 1, MPIU_REAL, MPIU_MAX, comm));
  PetscCall(MPIU_Allreduce(&mumax_bf, &mumax_bf_glob, 1, MPIU_REAL, MPIU_MAX, comm));
  PetscCheck(pg[0] == pg[1], comm, PETSC_ERR_PLIB, "Pair count: the sweeps found %.0f pairs over all ranks, brute force %.0f (same-rank pairs once, cross-rank pairs twice)", pg[0], pg[1]);
  PetscCheck(PetscAbsReal(fl.mumax - mumax_bf) <= 1e-12 * mumax_bf, PETSC_COMM_SELF, PETSC_ERR_PLIB, "[%d] mumax = %.15g, brute force %.15g", rank, (double)fl.mumax, (double)mumax_bf);
  PetscCheck(pg[1] > 20.0 * N, comm, PETSC_ERR_PLIB, "Only %.0f pairs: the test set-up is too sparse to mean anything", pg[1]);
  PetscCheck(pg[3] > 0.1 * pg[1], comm, PETSC_ERR_PLIB, "Only %.0f of %.0f pairs are fluid-boundary pairs in tension: their sign is not tested", pg[3], pg[1]);
  PetscCall(PetscPrintf(comm,
                        "test_neighbours: %d rank(s), %s kernel, %" PetscInt_FMT " particles (%d cells), %.0f pairs within 2h found by the sweeps = brute force (%.0f fluid-boundary in tension), %.0f ghosts; max error drho %.2e, "
                        "acc %.2e of the largest values (%.4g, %.4g), tolerance 1e-10; xsph %.3f quanta per term (%.3g m/s, largest correction %.4g m/s), tolerance 0.5; mumax %.6g\n",
                        size, SphKernelTypes[fl.ktype], N, (int)(grid.n[0] * grid.n[1] * grid.n[2]), pg[0], pg[3], pg[2], (double)glob[1], (double)glob[2], (double)loc[3], (double)loc[4], (double)glob[6], (double)fl.xsph_unit, (double)loc[7],
                        (double)mumax_glob));
  PetscCall(TestGlobalFree(&G));
  {
    /* Equal masses (as every water particle in a scene): a pair's two XSPH integers are opposite,
       the halo's copies are exact and every rank rounds a pair alike, so the XSPH velocities of the
       water sum to exactly 0 over all ranks. The ghosts' masses are fetched at the halo build. */
    const PetscReal m0     = fl.rho0 * (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]) / N;
    PetscInt64      sum[3] = {0, 0, 0}, gsum[3], amax = 0, gamax;
    for (PetscInt k = 0; k < f.n; k++) f.m[k] = m0;
    PetscCall(TestEvaluate(&dom, &ps, &grid, &part, &halo, &fl, &f, PETSC_FALSE));
    for (PetscInt k = 0; k < f.n; k++) {
      if (f.kind[k] != SPH_KIND_FLUID) continue;
      for (int d = 0; d < 3; d++) {
        sum[d] += fl.xsph[0][3 * k + d];
        amax = PetscMax(amax, (PetscInt64)PetscAbsInt(fl.xsph[0][3 * k + d]));
      }
    }
    PetscCallMPI(MPI_Allreduce(sum, gsum, 3, MPI_INT64_T, MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(&amax, &gamax, 1, MPI_INT64_T, MPI_MAX, comm));
    PetscCheck(gamax > 1000, comm, PETSC_ERR_PLIB, "Equal masses: the largest XSPH correction is %lld quanta, too small to test its sum", (long long)gamax);
    PetscCheck(gsum[0] == 0 && gsum[1] == 0 && gsum[2] == 0, comm, PETSC_ERR_PLIB, "Equal masses: the water's XSPH corrections sum to (%lld, %lld, %lld) quanta over all ranks, expected exactly 0", (long long)gsum[0], (long long)gsum[1],
               (long long)gsum[2]);
    PetscCall(PetscPrintf(comm, "test_neighbours: equal masses: the water's XSPH corrections sum to exactly 0 quanta (largest %lld)\n", (long long)gamax));
  }
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(SphParticlesDestroy(&ps));
  PetscCall(SphDomainDestroy(&dom));
  PetscCall(SphHaloDestroy(&halo));
  PetscCall(SphGridDestroy(&grid));
  PetscCall(SphFluidDestroy(&fl));
  PetscCall(PetscFinalize());
  return 0;
}
