/* Unit test of the probes' sums (src/io/probes.c) on 1, 2 and 3 ranks: every particle within 2h of
   a point counted once, by its owner, whatever the decomposition.

   A few thousand particles at deterministic pseudo-random positions in a box (testutil.h: the same
   set on every rank count, 15 % fixed boundary particles), densities within 1 % of rho0, velocity
   v = x, after one evaluation as a step does it (the pair sweep gives the fixed particles their
   rates). Probes at random points, two gauges, wall probes, and one "wall": a box holding part of the
   fixed particles. After SphProbesSample the reduced integer sums (the same buffer on every rank)
   must equal, to the quanta's rounding (half a quantum per term) and 1e-12 of each value, the sums
   computed brute force over all gathered particles: for each probe S = sum V W, sum V W p and
   sum V W v over the water; for each gauge S at every point of its column; for each wall probe the
   linear fit's 14 moments over the fixed particles; the wall's force sum m a and moment about the
   stated point over its fixed particles. */
#include <sphdem/probes.h>
#include <sphdem/log.h>
#include <sphdem/vec3.h>
#include "testutil.h"

#define NPROBE 6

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
  SphScene        sc;
  SphBoundary     bd;
  SphIO           io;
  SphProbes       p;
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {0.8, 0.6, 0.5}, g[3] = {0, 0, -9.81}, dp = 0.04, box[6] = {0.1, 0.05, 0.0, 0.5, 0.4, 0.3};
  PetscInt        N = 3000, nterm = 0;
  PetscReal       errmax = 0;
  PetscReal      *bf, *bfl;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Probe sums against brute force on 1-3 ranks"));
  PetscCall(SphLogRegister());
  comm = PETSC_COMM_WORLD;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(TestFluidSetUp(comm, dp, g, 0, &fl));
  PetscCall(TestSetUpModules(comm, &fl, lo, hi, &grid, &part, &halo, &dom, &ps));
  PetscCall(TestCreateRandomParticles(&ps, N, lo, hi));
  PetscCall(SphParticlesGetFields(&ps, &f));
  for (PetscInt k = 0; k < f.n; k++) {
    const PetscInt64 i = f.id[k];
    for (int d = 0; d < 3; d++) f.v[3 * k + d] = f.x[3 * k + d];
    f.rho[k] = fl.rho0 * (1.0 + 0.01 * (2.0 * TestUniform(i, 4) - 0.8));
    f.m[k]   = fl.rho0 * (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]) / N * (1.0 + 0.2 * TestUniform(i, 7));
  }
  PetscCall(TestEvaluate(&dom, &ps, &grid, &part, &halo, &fl, &f, PETSC_FALSE));

  /* the modules the probes read: a scene without a tank over the box, one wall, the output */
  PetscCall(PetscMemzero(&sc, sizeof(sc)));
  PetscCall(PetscMemzero(&bd, sizeof(bd)));
  sc.dp = dp;
  for (int d = 0; d < 3; d++) {
    sc.domain_lo[d] = lo[d];
    sc.domain_hi[d] = hi[d];
  }
  bd.nwall = 1;
  for (int d = 0; d < 6; d++) bd.wall[d] = box[d];
  {
    char dir[64]; /* one per rank count: the three tests may run at once */
    PetscCall(PetscSNPrintf(dir, sizeof(dir), "test_probes_out_np%d", size));
    PetscCall(PetscOptionsSetValue(NULL, "-out_dir", dir));
  }
  PetscCall(SphIOCreate(comm, &io));
  PetscCall(SphIOSetFromOptions(io));
  PetscCall(SphIOSetUp(io, &fl, NULL));
  PetscCall(PetscMemzero(&p, sizeof(p)));
  p.comm   = comm;
  p.rank   = rank;
  p.ngauge = 2;
  p.nprobe = p.nwprobe = NPROBE;
  p.wall_forces        = PETSC_TRUE;
  p.active             = PETSC_TRUE;
  for (int d = 0; d < 3; d++) p.xo[d] = 0.1 * (d + 1);
  for (PetscInt k = 0; k < NPROBE; k++)
    for (int d = 0; d < 3; d++) {
      p.probe[3 * k + d]  = lo[d] + (0.05 + 0.9 * TestUniform(100 + k, d)) * (hi[d] - lo[d]);
      p.wprobe[3 * k + d] = box[d] + TestUniform(200 + k, d) * (box[3 + d] - box[d]);
    }
  p.gauge[0] = 0.31;
  p.gauge[1] = 0.27;
  p.gauge[2] = 0.05;
  p.gauge[3] = 0.55;
  PetscCall(SphProbesSetUp(&p, &sc, &fl, &bd, io, -1));
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(SphProbesSample(&p, 0.0, 1, &ps, &grid, &fl, &bd));

  /* brute force: this rank's share of every sum in double (its owned particles), summed over ranks */
  PetscCall(SphParticlesGetFields(&ps, &f));
  PetscCall(TestGatherAll(comm, &f, N, &G));
  PetscCall(PetscCalloc2(p.len, &bf, p.len, &bfl));
  {
    const SphKernel *K  = &fl.kernel;
    const PetscReal  s2 = K->support * K->support, is = 1 / K->support;
    PetscReal       *gq = bfl, *pq = gq + p.ngauge * p.nz, *wq = pq + 5 * p.nprobe, *fq = wq + SPH_PROBES_WALL_NQ * p.nwprobe;
    for (PetscInt i = 0; i < f.n; i++) {
      const PetscReal *x = &f.x[3 * i], V = f.m[i] / f.rho[i], pr = SphFluidPressure(&fl, f.rho[i]);
      if (f.kind[i] == SPH_KIND_FLUID) {
        for (PetscInt k = 0; k < p.ngauge; k++)
          for (PetscInt iz = 0; iz < p.nz; iz++) {
            const PetscReal r2 = PetscSqr(x[0] - p.gauge[2 * k]) + PetscSqr(x[1] - p.gauge[2 * k + 1]) + PetscSqr(x[2] - p.z0 - iz * p.dz);
            if (r2 < s2) gq[k * p.nz + iz] += V * SphKernelW(K, K->type, PetscSqrtReal(r2)), nterm++;
          }
        for (PetscInt k = 0; k < p.nprobe; k++) {
          const PetscReal *xp = &p.probe[3 * k], r2 = PetscSqr(x[0] - xp[0]) + PetscSqr(x[1] - xp[1]) + PetscSqr(x[2] - xp[2]);
          if (r2 >= s2) continue;
          const PetscReal VW = V * SphKernelW(K, K->type, PetscSqrtReal(r2));
          pq[5 * k] += VW;
          pq[5 * k + 1] += VW * pr;
          for (int d = 0; d < 3; d++) pq[5 * k + 2 + d] += VW * f.v[3 * i + d];
          nterm++;
        }
      }
      if (f.kind[i] != SPH_KIND_FIXED) continue;
      for (PetscInt k = 0; k < p.nwprobe; k++) {
        const PetscReal *xp = &p.wprobe[3 * k], r2 = PetscSqr(x[0] - xp[0]) + PetscSqr(x[1] - xp[1]) + PetscSqr(x[2] - xp[2]);
        if (r2 >= s2) continue;
        const PetscReal VW = V * SphKernelW(K, K->type, PetscSqrtReal(r2)), e[4] = {1, (x[0] - xp[0]) * is, (x[1] - xp[1]) * is, (x[2] - xp[2]) * is};
        int             q = 0;
        for (int a = 0; a < 4; a++)
          for (int b = a; b < 4; b++) wq[SPH_PROBES_WALL_NQ * k + q++] += VW * e[a] * e[b];
        for (int a = 0; a < 4; a++) wq[SPH_PROBES_WALL_NQ * k + 10 + a] += VW * pr * e[a];
        nterm++;
      }
      if (x[0] > box[0] && x[0] < box[3] && x[1] > box[1] && x[1] < box[4] && x[2] > box[2] && x[2] < box[5]) {
        const PetscReal F[3] = {f.m[i] * fl.acc[0][3 * i], f.m[i] * fl.acc[0][3 * i + 1], f.m[i] * fl.acc[0][3 * i + 2]}, r[3] = {x[0] - p.xo[0], x[1] - p.xo[1], x[2] - p.xo[2]};
        PetscReal       M[3];
        SphCross3(r, F, M);
        for (int d = 0; d < 3; d++) {
          fq[d] += F[d];
          fq[3 + d] += M[d];
        }
        nterm++;
      }
    }
    PetscCall(MPIU_Allreduce(bfl, bf, (PetscMPIInt)(p.len - 1), MPIU_REAL, MPI_SUM, comm));
  }
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &nterm, 1, MPIU_INT, MPI_SUM, comm));
  {
    /* each entry's quantum, in the buffer's order */
    const PetscInt n0 = p.ngauge * p.nz, n1 = n0 + 5 * p.nprobe, n2 = n1 + SPH_PROBES_WALL_NQ * p.nwprobe;
    PetscReal      smax[4] = {0, 0, 0, 0};
    for (PetscInt j = 0; j < p.len - 1; j++) {
      const PetscInt  c = j < n0 ? 0 : j < n1 ? 1 : j < n2 ? 2 : 3, o = j - (c == 1 ? n0 : c == 2 ? n1 : 0);
      const PetscReal q = c == 0 ? p.qf : c == 1 ? (o % 5 == 0 ? p.qf : o % 5 == 1 ? p.qp : p.qv) : c == 2 ? ((j - n1) % SPH_PROBES_WALL_NQ < 10 ? p.qf : p.qp) : ((j - n2) < 3 ? p.qF[0] : p.qM[0]);
      const PetscReal v = (PetscReal)p.rbuf[j] / q, e = PetscAbsReal(v - bf[j]), tol = 0.5 * nterm / q + 1e-12 * PetscAbsReal(bf[j]);
      PetscCheck(e <= tol, comm, PETSC_ERR_PLIB, "Probe sum %" PetscInt_FMT " (part %" PetscInt_FMT "): %.15g, brute force %.15g, error %.3e above %.3e", j, c, (double)v, (double)bf[j], (double)e, (double)tol);
      errmax  = PetscMax(errmax, e / PetscMax(PetscAbsReal(bf[j]), 1e-300));
      smax[c] = PetscMax(smax[c], PetscAbsReal(bf[j]));
    }
    /* the test tests something: every kind of sum has non-zero terms */
    PetscCheck(smax[0] > 0.5 && smax[1] > 0 && smax[2] > 0 && smax[3] > 0, comm, PETSC_ERR_PLIB, "A kind of probe summed nothing: largest sums %g %g %g %g", (double)smax[0], (double)smax[1], (double)smax[2], (double)smax[3]);
  }
  PetscCall(PetscPrintf(comm, "test_probes: %d rank(s), %" PetscInt_FMT " particles, %" PetscInt_FMT " terms: every sum within the quanta's rounding of brute force (largest relative error %.2e)\n", size, N, nterm, (double)errmax));
  PetscCall(PetscFree2(bf, bfl));
  PetscCall(TestGlobalFree(&G));
  PetscCall(SphParticlesRestoreFields(&ps, &f));
  PetscCall(SphProbesDestroy(&p));
  PetscCall(SphIODestroy(&io));
  PetscCall(SphParticlesDestroy(&ps));
  PetscCall(SphHaloDestroy(&halo));
  PetscCall(SphDomainDestroy(&dom));
  PetscCall(SphGridDestroy(&grid));
  PetscCall(SphFluidDestroy(&fl));
  PetscCall(PetscFinalize());
  return 0;
}
