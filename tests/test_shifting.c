/* Particle shifting (shifting.h), through the step's set-up (domain update, halo) and the pair sweep
   that sums its gradients (fluid.h), on 1, 2 and 3 ranks.
   1. Brute force: a few thousand particles at pseudo-random positions (about 18 % boundary), v = x;
      every owned water particle's displacement and divergence of position must equal the O(N^2)
      sums over all particles within 1e-10 of the largest, and the particles taken for the free
      surface must be the same.
   2. A uniform lattice moving as a whole: inside (the kernel full) no displacement (below 1e-12
      dp), the outermost layer taken for the free surface and every displacement there along the
      surface (|dr . n| below 1e-10 of the displacement before the projection); masses untouched.
   3. The same lattice jittered by up to 0.2 dp: 40 shifting steps must take the disorder (RMS of
      h |grad C| over the particles inside) down by more than half, and keep every particle in its
      box. */
#include <sphdem/shifting.h>
#include <sphdem/log.h>
#include "testutil.h"

/* The step's set-up, then the midpoint sweep with the shifting sums, then the displacements. */
static PetscErrorCode Evaluate(SphDomain *dom, SphParticles *ps, SphGrid *grid, SphPartition *part, SphHalo *halo, SphFluid *fl, SphShifting *sh, SphFields *f, PetscReal dt)
{
  PetscFunctionBeginUser;
  fl->shift_sums = PETSC_TRUE;
  PetscCall(TestEvaluate(dom, ps, grid, part, halo, fl, f, PETSC_FALSE));
  fl->shift_sums = PETSC_FALSE;
  PetscCall(SphShiftingCompute(sh, f, fl->shift, dt));
  PetscFunctionReturn(0);
}

/* n^3 water particles of spacing dp from lo + dp/2, each moved by up to jitter dp, velocity (1, 0, 0). */
static PetscErrorCode Lattice(SphParticles *ps, const SphFluid *fl, PetscInt n, PetscReal dp, const PetscReal lo[3], PetscReal jitter)
{
  SphFields f;
  PetscInt  nloc = 0, k = 0;

  PetscFunctionBeginUser;
  for (PetscInt64 i = 0; i < n * n * n; i++)
    if (i % ps->size == ps->rank) nloc++;
  PetscCall(SphParticlesSetLocalSize(ps, nloc));
  PetscCall(SphParticlesGetFields(ps, &f));
  for (PetscInt64 i = 0; i < n * n * n; i++) {
    const PetscInt64 ijk[3] = {i % n, (i / n) % n, i / (n * n)};
    if (i % ps->size != ps->rank) continue;
    for (int d = 0; d < 3; d++) {
      f.x[3 * k + d] = lo[d] + (ijk[d] + 0.5 + jitter * (2 * TestUniform(i, d) - 1)) * dp;
      f.v[3 * k + d] = d == 0 ? 1.0 : 0.0;
    }
    f.rho[k]  = fl->rho0;
    f.m[k]    = fl->rho0 * dp * dp * dp;
    f.kind[k] = SPH_KIND_FLUID;
    f.id[k]   = i;
    f.rank[k] = ps->rank;
    k++;
  }
  PetscCall(SphParticlesRestoreFields(ps, &f));
  PetscFunctionReturn(0);
}

/* RMS of h |grad C| over the water at least 'inset' inside the box [lo, hi], from the displacements (dr = -s grad C). */
static PetscErrorCode Disorder(MPI_Comm comm, const SphShifting *sh, const SphFields *f, PetscReal s, const PetscReal lo[3], const PetscReal hi[3], PetscReal inset, PetscReal *rms)
{
  PetscReal sum[2] = {0, 0};

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < f->n; i++) {
    PetscBool in = PETSC_TRUE;
    for (int d = 0; d < 3; d++) in = (PetscBool)(in && f->x[3 * i + d] > lo[d] + inset && f->x[3 * i + d] < hi[d] - inset);
    if (!in) continue;
    for (int d = 0; d < 3; d++) sum[0] += PetscSqr(sh->h * sh->dr[3 * i + d] / s);
    sum[1] += 1;
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sum, 2, MPIU_REAL, MPIU_SUM, comm));
  PetscCheck(sum[1] > 0, comm, PETSC_ERR_PLIB, "No particle inside the box");
  *rms = PetscSqrtReal(sum[0] / sum[1]);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  MPI_Comm        comm;
  SphFluid        fl;
  SphShifting     sh;
  SphGrid         grid;
  SphPartition    part;
  SphHalo         halo;
  SphDomain       dom;
  SphParticles    ps;
  SphFields       f;
  TestGlobal      G;
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {0.6, 0.6, 0.6}, g[3] = {0, 0, -9.81}, dp = 0.04;
  const PetscInt  N = 3000, nl = 15; /* nl dp = 0.6 */
  PetscReal       dt, s, err[3] = {0, 0, 0}, scale[2] = {0, 0};
  PetscInt        nsurf_bad = 0;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Particle shifting against brute force, on a lattice and a jittered lattice"));
  PetscCall(SphLogRegister());
  comm = PETSC_COMM_WORLD;
  PetscCall(PetscMemzero(&fl, sizeof(fl)));
  {
    SphScheme sc;
    PetscCall(SphSchemeSetFromOptions(&sc, comm));
    PetscCall(SphFluidSetFromOptions(&fl, &sc, comm));
  }
  PetscCall(SphFluidSetUp(&fl, dp, 0.3, g, PETSC_TRUE));
  PetscCall(PetscOptionsSetValue(NULL, "-sph_shifting", "true"));
  {
    SphScheme sc;
    PetscCall(SphSchemeSetFromOptions(&sc, comm));
    PetscCall(SphShiftingSetFromOptions(&sh, &sc, comm));
  }
  PetscCall(SphShiftingSetUp(&sh, &fl));
  PetscCheck(sh.active, comm, PETSC_ERR_PLIB, "-sph_shifting did not turn shifting on");
  PetscCall(TestSetUpModules(comm, &fl, lo, hi, &grid, &part, &halo, &dom, &ps));
  dt = 0.02 * fl.h; /* with |v| = 1 m/s: A h |v| dt = 0.04 h^2, a displacement of a few per cent of h */

  /* 1. brute force */
  PetscCall(TestCreateRandomParticles(&ps, N, lo, hi));
  PetscCall(SphParticlesGetFields(&ps, &f));
  for (PetscInt k = 0; k < f.n; k++) {
    const PetscInt64 i = f.id[k];
    for (int d = 0; d < 3; d++) f.v[3 * k + d] = f.x[3 * k + d];
    f.rho[k] = fl.rho0 * (1.0 + 0.01 * (2.0 * TestUniform(i, 4) - 1));
    f.m[k]   = fl.rho0 * 0.216 / N * (1.0 + 0.2 * TestUniform(i, 5));
  }
  PetscCall(Evaluate(&dom, &ps, &grid, &part, &halo, &fl, &sh, &f, dt));
  PetscCall(TestGatherAll(comm, &f, N, &G));
  for (PetscInt k = 0; k < f.n; k++) {
    const PetscReal *xa = &f.x[3 * k], *va = &f.v[3 * k];
    PetscReal        gc[3] = {0, 0, 0}, div = 0, d[3];
    if (f.kind[k] != SPH_KIND_FLUID) continue;
    for (PetscInt b = 0; b < G.N; b++) {
      const PetscReal r[3] = {xa[0] - G.x[3 * b], xa[1] - G.x[3 * b + 1], xa[2] - G.x[3 * b + 2]}, r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      if (r2 >= fl.kernel.support * fl.kernel.support || r2 == 0) continue;
      /* V = m / rho with 1 / rho in single precision, as the sweep holds it (fluid.h) */
      const PetscReal VF = G.m[b] * (PetscReal)(float)(1.0 / G.rho[b]) * SphKernelF(&fl.kernel, fl.ktype, PetscSqrtReal(r2));
      for (int e = 0; e < 3; e++) gc[e] += VF * r[e];
      div -= VF * r2;
    }
    s = sh.coef * fl.h * dt * PetscSqrtReal(va[0] * va[0] + va[1] * va[1] + va[2] * va[2]);
    for (int e = 0; e < 3; e++) d[e] = -s * gc[e];
    if (div < sh.surface) {
      const PetscReal g2 = gc[0] * gc[0] + gc[1] * gc[1] + gc[2] * gc[2], dn = (d[0] * gc[0] + d[1] * gc[1] + d[2] * gc[2]) / g2;
      for (int e = 0; e < 3; e++) d[e] -= dn * gc[e];
    }
    if ((div < sh.surface) != (sh.div[k] < sh.surface)) nsurf_bad++;
    for (int e = 0; e < 3; e++) {
      err[0]   = PetscMax(err[0], PetscAbsReal(sh.dr[3 * k + e] - d[e]));
      scale[0] = PetscMax(scale[0], PetscAbsReal(d[e]));
    }
    err[1]   = PetscMax(err[1], PetscAbsReal(sh.div[k] - div));
    scale[1] = PetscMax(scale[1], PetscAbsReal(div));
  }
  PetscCall(TestGlobalFree(&G));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, err, 2, MPIU_REAL, MPIU_MAX, comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, scale, 2, MPIU_REAL, MPIU_MAX, comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &nsurf_bad, 1, MPIU_INT, MPI_SUM, comm));
  PetscCall(PetscPrintf(comm, "brute force: displacement error %.2e of %.2e m, div r error %.2e of %.2f, %" PetscInt_FMT " surface flags differ\n", (double)err[0], (double)scale[0], (double)err[1], (double)scale[1], nsurf_bad));
  PetscCheck(scale[0] > 0 && err[0] <= 1e-10 * scale[0] && err[1] <= 1e-10 * scale[1] && nsurf_bad == 0, comm, PETSC_ERR_PLIB, "Shifting differs from the brute-force sums");

  /* 2. a uniform lattice moving as a whole */
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(Lattice(&ps, &fl, nl, dp, lo, 0.0));
  PetscCall(SphParticlesGetFields(&ps, &f));
  PetscCall(Evaluate(&dom, &ps, &grid, &part, &halo, &fl, &sh, &f, dt));
  {
    PetscReal in = 0, tang = 0, mass = 0;
    PetscInt  nout = 0, nouter_missed = 0, ninner_flagged = 0;
    for (PetscInt i = 0; i < f.n; i++) {
      const PetscReal *x = &f.x[3 * i], *d = &sh.dr[3 * i];
      PetscReal        wall = PETSC_MAX_REAL;
      for (int e = 0; e < 3; e++) wall = PetscMin(wall, PetscMin(x[e] - lo[e], hi[e] - x[e]));
      mass += f.m[i];
      if (wall > fl.kernel.support) {
        in = PetscMax(in, PetscSqrtReal(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / dp);
        ninner_flagged += sh.div[i] < sh.surface;
      } else if (wall < 0.5 * dp + 1e-9) {
        nout++;
        nouter_missed += !(sh.div[i] < sh.surface);
      }
    }
    /* along the surface: dr . grad C = 0; grad C from the unprojected sums, by brute force over the lattice */
    PetscCall(TestGatherAll(comm, &f, nl * nl * nl, &G));
    for (PetscInt i = 0; i < f.n; i++) {
      PetscReal gc[3] = {0, 0, 0};
      if (!(sh.div[i] < sh.surface)) continue;
      for (PetscInt b = 0; b < G.N; b++) {
        const PetscReal r[3] = {f.x[3 * i] - G.x[3 * b], f.x[3 * i + 1] - G.x[3 * b + 1], f.x[3 * i + 2] - G.x[3 * b + 2]}, r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        if (r2 >= fl.kernel.support * fl.kernel.support || r2 == 0) continue;
        /* V = m / rho with 1 / rho in single precision, as the sweep holds it (fluid.h) */
        const PetscReal VF = G.m[b] * (PetscReal)(float)(1.0 / G.rho[b]) * SphKernelF(&fl.kernel, fl.ktype, PetscSqrtReal(r2));
        for (int e = 0; e < 3; e++) gc[e] += VF * r[e];
      }
      {
        /* the normal part left, against the whole displacement before the projection, s |grad C| */
        const PetscReal *d = &sh.dr[3 * i], g2 = gc[0] * gc[0] + gc[1] * gc[1] + gc[2] * gc[2];
        if (g2 > 0) tang = PetscMax(tang, PetscAbsReal(d[0] * gc[0] + d[1] * gc[1] + d[2] * gc[2]) / (sh.coef * fl.h * dt * g2));
      }
    }
    PetscCall(TestGlobalFree(&G));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &in, 1, MPIU_REAL, MPIU_MAX, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &tang, 1, MPIU_REAL, MPIU_MAX, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &mass, 1, MPIU_REAL, MPIU_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &nout, 1, MPIU_INT, MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &nouter_missed, 1, MPIU_INT, MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &ninner_flagged, 1, MPIU_INT, MPI_SUM, comm));
    PetscCall(PetscPrintf(comm, "lattice: inside |dr| <= %.2e dp; outer layer %" PetscInt_FMT " particles, %" PetscInt_FMT " not taken for the surface; %" PetscInt_FMT " inside taken for it; |dr . n| / (A h |v| dt |grad C|) <= %.2e at the surface\n",
                          (double)in, nout, nouter_missed, ninner_flagged, (double)tang));
    PetscCheck(in <= 1e-12 && nouter_missed == 0 && ninner_flagged == 0 && tang <= 1e-10, comm, PETSC_ERR_PLIB, "A lattice moving as a whole must not shift inside, and shift only along its surface");
    PetscCheck(PetscAbsReal(mass - nl * nl * nl * fl.rho0 * dp * dp * dp) <= 1e-12 * mass, comm, PETSC_ERR_PLIB, "The water's mass changed");
  }

  /* 3. the jittered lattice settles */
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(Lattice(&ps, &fl, nl, dp, lo, 0.2));
  PetscCall(SphParticlesGetFields(&ps, &f));
  {
    const PetscReal inset = fl.kernel.support + 0.5 * dp;
    PetscReal       rms0, rms, xlo = PETSC_MAX_REAL, xhi = -PETSC_MAX_REAL;
    s = sh.coef * fl.h * dt; /* |v| = 1 */
    PetscCall(Evaluate(&dom, &ps, &grid, &part, &halo, &fl, &sh, &f, dt));
    PetscCall(Disorder(comm, &sh, &f, s, lo, hi, inset, &rms0));
    for (int it = 0; it < 40; it++) {
      for (PetscInt k = 0; k < 3 * f.n; k++) f.x[k] += sh.dr[k];
      PetscCall(Evaluate(&dom, &ps, &grid, &part, &halo, &fl, &sh, &f, dt));
    }
    PetscCall(Disorder(comm, &sh, &f, s, lo, hi, inset, &rms));
    for (PetscInt i = 0; i < f.n; i++)
      for (int e = 0; e < 3; e++) {
        xlo = PetscMin(xlo, f.x[3 * i + e]);
        xhi = PetscMax(xhi, f.x[3 * i + e]);
      }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &xlo, 1, MPIU_REAL, MPIU_MIN, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &xhi, 1, MPIU_REAL, MPIU_MAX, comm));
    PetscCall(PetscPrintf(comm, "jittered lattice: disorder h |grad C| %.4f -> %.4f after 40 shifts (%.2f), particles within [%.4f, %.4f] m\n", (double)rms0, (double)rms, (double)(rms / rms0), (double)xlo, (double)xhi));
    PetscCheck(rms < 0.5 * rms0, comm, PETSC_ERR_PLIB, "Shifting did not regularise the jittered lattice: disorder %g -> %g", (double)rms0, (double)rms);
    PetscCheck(xlo > lo[0] && xhi < hi[0], comm, PETSC_ERR_PLIB, "Shifting moved particles out of the block's box");
  }
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(SphParticlesDestroy(&ps));
  PetscCall(SphDomainDestroy(&dom));
  PetscCall(SphHaloDestroy(&halo));
  PetscCall(SphGridDestroy(&grid));
  PetscCall(SphShiftingDestroy(&sh));
  PetscCall(SphFluidDestroy(&fl));
  PetscCall(PetscPrintf(comm, "shifting: OK\n"));
  PetscCall(PetscFinalize());
  return 0;
}
