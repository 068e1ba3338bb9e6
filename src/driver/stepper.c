/* The coupled stepper (stepper.h): the symplectic step of water, boundary particles and bodies,
   the guard and the monitor line. */
#include <sphdem/stepper.h>
#include <sphdem/log.h>
#include <sphdem/options.h>
#include <math.h>

PetscErrorCode SphStepperSetFromOptions(SphStepper *st, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(st, sizeof(*st)));
  st->contact_steps = 50;
  st->guard_density = 0.3;
  st->guard_speed   = 1.0;
  PetscOptionsBegin(comm, NULL, "Time stepping options", NULL);
  PetscCall(SphOptionsReal("-ts_contact_steps", "Steps per contact duration of the stiffest body contact: dt <= t_contact / steps [-]", "SphStepperSetFromOptions", st->contact_steps, &st->contact_steps, NULL));
  PetscCall(SphOptionsReal("-ts_guard_density", "Guard: stop when a fluid density leaves rho0 (1 +- this) [-]", "SphStepperSetFromOptions", st->guard_density, &st->guard_density, NULL));
  PetscCall(SphOptionsReal("-ts_guard_speed", "Guard: stop when a fluid particle or a body moves faster than this times c0 [-] (also the range of the fixed-point XSPH correction, doc/equations.md)", "SphStepperSetFromOptions", st->guard_speed,
                           &st->guard_speed, NULL));
  PetscOptionsEnd();
  PetscCheck(st->contact_steps >= 4, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_contact_steps must be >= 4 (a contact needs several steps to be resolved), got %g", (double)st->contact_steps);
  PetscCheck(st->guard_density > 0 && st->guard_density < 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_guard_density must be in (0, 1), got %g", (double)st->guard_density);
  PetscCheck(st->guard_speed > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_guard_speed must be positive, got %g", (double)st->guard_speed);
  st->badid = -1;
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperView(SphStepper *st, PetscViewer v)
{
  PetscFunctionBeginUser;
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperDestroy(SphStepper *st)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(st->dv, st->drho));
  st->inc_cap = 0;
  PetscFunctionReturn(0);
}

static inline SphPairSet OwnedSet(const SphFields *f)
{
  SphPairSet s = {f->n, f->x, f->v, f->rho, f->m, f->kind, NULL};
  return s;
}

/* Refresh the ghosts, run the pair sweep (scenes with water), then the forces on the bodies at
   tau after the start of the step. */
static PetscErrorCode Rates(SphStepper *st, SphTS *ts, const SphFields *f, PetscBool track_mu, PetscReal tau)
{
  SphHalo   *h = st->halo;
  SphPairSet set[2];

  PetscFunctionBeginUser;
  PetscCall(SphHaloUpdate(h, f));
  if (st->has_fluid) {
    set[0] = OwnedSet(f);
    set[1] = (SphPairSet){h->ng, h->x, h->v, h->rho, h->m, h->kind, NULL};
    if (st->boundary->active) {
      SphBoundary *bd = st->boundary;
      PetscCall(SphBoundaryComputeDensity(bd, st->fluid, st->grid, set, f, st->bodies, track_mu));
      PetscCall(SphHaloUpdateDensity(h, f));
      if (bd->wetting) {
        /* from here on the water sees each boundary particle with its wetted mass */
        if (h->ng > bd->gmeff_cap) {
          PetscCall(PetscFree(bd->gmeff));
          bd->gmeff_cap = h->ng + h->ng / 50 + 64;
          PetscCall(PetscMalloc1(bd->gmeff_cap, &bd->gmeff));
        }
        PetscCall(SphHaloBcastReal(h, bd->meff, bd->gmeff));
        set[0].m = bd->meff;
        set[1].m = bd->gmeff;
      }
      PetscCall(SphBoundaryViscousVelocity(bd, f, h, &set[0].vw, &set[1].vw));
    }
    PetscCall(SphFluidComputeRates(st->fluid, st->grid, set, track_mu));
    if (st->boundary->wall_repel) PetscCall(SphBoundaryRepelWalls(st->boundary, st->grid, &set[0], st->fluid->acc[0]));
    if (st->boundary->repel) PetscCall(SphBoundaryRepel(st->boundary, st->grid, &set[0], st->bodies, st->fluid->acc[0]));
  }
  if (st->bodies->n) {
    SphFields fw = *f; /* a body's particles push with the masses the water saw */
    if (st->has_fluid && st->boundary->wetting) fw.m = st->boundary->meff;
    PetscCall(SphCouplingForces(st->coupling, st->bodies, &fw, h, st->has_fluid ? st->fluid->acc[0] : NULL, st->boundary->repel ? st->boundary->rep_ft : NULL, tau, ts->dt));
  }
  PetscFunctionReturn(0);
}

/* Newton-Euler for every body (the same on every rank), then its surface particles follow. */
static PetscErrorCode MoveBodies(SphStepper *st, SphTS *ts, SphFields *f, PetscReal dt, PetscBool predict)
{
  SphBodies *bs = st->bodies;

  PetscFunctionBeginUser;
  if (!bs->n) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPH_BodyMotion, 0, 0, 0, 0));
  for (PetscInt k = 0; k < bs->n; k++) {
    const SphBody *b = &bs->b[k];
    if (predict) PetscCall(SphBodyPredict(&bs->b[k], dt, &bs->F[3 * k], &bs->T[3 * k]));
    else PetscCall(SphBodyCorrect(&bs->b[k], dt, &bs->F[3 * k], &bs->T[3 * k]));
    /* the state is replicated, so every rank stops here together */
    PetscCheck(!st->has_fluid || b->v[0] * b->v[0] + b->v[1] * b->v[1] + b->v[2] * b->v[2] <= PetscSqr(st->guard_speed * st->fluid->c0), st->comm, PETSC_ERR_NOT_CONVERGED,
               "Body %" PetscInt_FMT " moves at %g m/s, above %g c0, at step %" PetscInt_FMT ", t = %g s (force %g %g %g N): reduce -ts_dt or raise -ts_contact_steps", k,
               (double)PetscSqrtReal(b->v[0] * b->v[0] + b->v[1] * b->v[1] + b->v[2] * b->v[2]), (double)st->guard_speed, ts->step, (double)ts->t, (double)bs->F[3 * k], (double)bs->F[3 * k + 1], (double)bs->F[3 * k + 2]);
    PetscCheck(PetscIsNormalReal(b->x[0] + b->x[1] + b->x[2] + b->v[0] + b->v[1] + b->v[2] + b->w[0] + b->w[1] + b->w[2] + 1.0), st->comm, PETSC_ERR_NOT_CONVERGED,
               "Body %" PetscInt_FMT " became non-finite at step %" PetscInt_FMT ", t = %g s (force %g %g %g N): reduce -ts_dt or raise -ts_contact_steps", k, ts->step, (double)ts->t, (double)bs->F[3 * k], (double)bs->F[3 * k + 1],
               (double)bs->F[3 * k + 2]);
  }
  PetscCall(SphBodiesPlaceParticles(bs, f));
  PetscCall(PetscLogEventEnd(SPH_BodyMotion, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* Dynamic boundary particles (paper section 2.1): density from continuity, never below rho0, so a
   wall never pulls water in; positions and velocities are imposed. */
static inline PetscReal BoundaryDensity(PetscReal rho, PetscReal rho0)
{
  return rho < rho0 ? rho0 : rho;
}

static PetscErrorCode Predictor(SphStepper *st, SphTS *ts, SphFields *f, PetscReal dt)
{
  const SphFluid  *fl = st->fluid;
  const PetscReal *a = fl->acc[0], *dr = fl->drho[0], *g = fl->g, xu = fl->xsph_unit;
  const int32_t   *xs = fl->xsph[0];
  const PetscReal  h  = 0.5 * dt;

  PetscFunctionBeginUser;
  if (!st->has_fluid) {
    PetscCall(MoveBodies(st, ts, f, dt, PETSC_TRUE));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscLogEventBegin(SPH_Integrate, 0, 0, 0, 0));
  if (f->n > st->inc_cap) {
    PetscCall(PetscFree2(st->dv, st->drho));
    st->inc_cap = f->n + f->n / 50 + 64;
    PetscCall(PetscMalloc2(3 * st->inc_cap, &st->dv, st->inc_cap, &st->drho));
  }
  for (PetscInt i = 0; i < f->n; i++) {
    if (!SphBoundaryIntegratesDensity(st->boundary, f->kind[i])) continue; /* read from the water at each evaluation */
    const PetscReal rho = f->rho[i];
    f->rho[i]           = rho + (PetscReal)(float)(h * dr[i]);
    if (f->kind[i] == SPH_KIND_FLUID) {
      for (int d = 0; d < 3; d++) {
        const PetscInt k  = 3 * i + d;
        const float    dv = (float)(h * (a[k] + g[d]));
        st->dv[k]         = dv;
        f->x[k] += h * (f->v[k] + xu * xs[k]);
        f->v[k] += (PetscReal)dv;
      }
    } else f->rho[i] = BoundaryDensity(f->rho[i], fl->rho0);
    st->drho[i] = (float)(f->rho[i] - rho); /* water: its rounded increment, to the double's rounding; a wall clamped at rho0: to the float's */
  }
  PetscCall(PetscLogEventEnd(SPH_Integrate, 0, 0, 0, 0));
  PetscCall(MoveBodies(st, ts, f, dt, PETSC_TRUE));
  PetscFunctionReturn(0);
}

/* Returns the largest |a| over fluid particles and the number of non-finite or non-positive states. */
static PetscErrorCode Corrector(SphStepper *st, SphTS *ts, SphFields *f, PetscReal dt, PetscReal *amax, PetscInt *nbad, PetscInt64 *badid, char why[], size_t whylen)
{
  const SphFluid  *fl = st->fluid;
  const PetscReal *a = fl->acc[0], *dr = fl->drho[0], *g = fl->g, xu = fl->xsph_unit;
  const int32_t   *xs  = fl->xsph[0];
  const PetscReal  h   = 0.5 * dt;
  const PetscReal  rlo = fl->rho0 * (1 - st->guard_density), rhi = fl->rho0 * (1 + st->guard_density);
  const PetscReal  v2max = PetscSqr(st->guard_speed * fl->c0);
  const PetscReal *shift = st->shifting->active ? st->shifting->dr : NULL;
  PetscReal        a2max = 0;
  PetscInt         bad   = 0;

  PetscFunctionBeginUser;
  *badid = -1;
  *amax  = 0;
  *nbad  = 0;
  if (!st->has_fluid) {
    PetscCall(MoveBodies(st, ts, f, dt, PETSC_FALSE));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscLogEventBegin(SPH_Integrate, 0, 0, 0, 0));
  for (PetscInt i = 0; i < f->n; i++) {
    if (!SphBoundaryIntegratesDensity(st->boundary, f->kind[i])) continue;
    const PetscReal e = -dr[i] / f->rho[i] * dt;
    f->rho[i]         = (f->rho[i] - (PetscReal)st->drho[i]) * (2.0 - e) / (2.0 + e);
    if (f->kind[i] == SPH_KIND_FLUID) {
      PetscReal a2 = 0;
      for (int d = 0; d < 3; d++) {
        const PetscInt  k  = 3 * i + d;
        const PetscReal ad = a[k] + g[d];
        f->v[k]            = (f->v[k] - (PetscReal)st->dv[k]) + dt * ad;
        f->x[k] += h * (f->v[k] + xu * xs[k]);
        if (shift) f->x[k] += shift[k];
        a2 += ad * ad;
      }
      a2max = PetscMax(a2max, a2);
      {
        /* the guard: non-finite, or a runaway (density or speed outside physical bounds) */
        const PetscReal *x = &f->x[3 * i], *v = &f->v[3 * i], v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        const PetscBool  finite = (PetscBool)(PetscIsNormalReal(x[0] + x[1] + x[2] + 1.0) && PetscIsNormalReal(a2 + v2 + 1.0) && PetscIsNormalReal(f->rho[i]));
        if (!finite || f->rho[i] < rlo || f->rho[i] > rhi || v2 > v2max) {
          if (!bad) {
            *badid = f->id[i];
            if (!finite) PetscCall(PetscSNPrintf(why, whylen, "non-finite state at (%g, %g, %g) m", (double)x[0], (double)x[1], (double)x[2]));
            else if (v2 > v2max) PetscCall(PetscSNPrintf(why, whylen, "speed %g m/s above %g c0 at (%g, %g, %g) m", (double)PetscSqrtReal(v2), (double)st->guard_speed, (double)x[0], (double)x[1], (double)x[2]));
            else PetscCall(PetscSNPrintf(why, whylen, "density %g kg/m^3 outside rho0 (1 +- %g) at (%g, %g, %g) m", (double)f->rho[i], (double)st->guard_density, (double)x[0], (double)x[1], (double)x[2]));
          }
          bad++;
        }
      }
    } else f->rho[i] = BoundaryDensity(f->rho[i], fl->rho0);
  }
  *amax = PetscSqrtReal(a2max);
  *nbad = bad;
  PetscCall(PetscLogEventEnd(SPH_Integrate, 0, 0, 0, 0));
  PetscCall(MoveBodies(st, ts, f, dt, PETSC_FALSE));
  PetscFunctionReturn(0);
}

static PetscErrorCode Diagnostics(SphStepper *st, SphTS *ts, const SphFields *f, SphDiagnostics *dg)
{
  const PetscReal *g    = st->fluid->g;
  PetscReal        s[5] = {0, 0, 0, 0, 0}, S[5], mx[3] = {0, -PETSC_MAX_REAL, -PETSC_MAX_REAL}, MX[3];

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_Diagnostics, 0, 0, 0, 0));
  for (PetscInt i = 0; i < f->n; i++) {
    if (f->kind[i] != SPH_KIND_FLUID) continue;
    const PetscReal *v = &f->v[3 * i], *x = &f->x[3 * i];
    const PetscReal  v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    s[0] += 0.5 * f->m[i] * v2;
    s[1] -= f->m[i] * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2]);
    s[3] += f->m[i];
    s[4] += 1;
    mx[0] = PetscMax(mx[0], v2);
    mx[1] = PetscMax(mx[1], f->rho[i]);
    mx[2] = PetscMax(mx[2], -f->rho[i]);
  }
  s[2] = (PetscReal)f->n;
  PetscCall(MPIU_Allreduce(s, S, 5, MPIU_REAL, MPI_SUM, st->comm));
  PetscCall(MPIU_Allreduce(mx, MX, 3, MPIU_REAL, MPI_MAX, st->comm));
  dg->time       = ts->t;
  dg->dt         = ts->dt;
  dg->step       = ts->step;
  dg->ekin       = S[0];
  dg->epot       = S[1];
  dg->mass       = S[3];
  dg->nparticles = (PetscInt)S[2];
  dg->vmax       = PetscSqrtReal(MX[0]);
  /* no water particle anywhere (none in the scene, or all gone): no density range, rather than the
     reduction's start values +-PETSC_MAX_REAL */
  dg->nfluid = (PetscInt)S[4];
  dg->rhomax = dg->nfluid ? MX[1] : (PetscReal)NAN;
  dg->rhomin = dg->nfluid ? -MX[2] : (PetscReal)NAN;
  PetscCall(PetscLogEventEnd(SPH_Diagnostics, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

static PetscErrorCode Monitor(SphStepper *st, SphTS *ts, const SphFields *f)
{
  SphDiagnostics dg;
  PetscLogDouble now, el, left = 0;

  PetscFunctionBeginUser;
  PetscCall(Diagnostics(st, ts, f, &dg));
  PetscCall(SphIOWriteDiagnostics(st->io, &dg));
  PetscCall(PetscTime(&now));
  el = now - ts->wall0;
  /* from this run's own progress (a restart starts at t0, step0) */
  if (ts->t > ts->t0) left = el * (ts->max_time - ts->t) / (ts->t - ts->t0);
  if (ts->max_steps < PETSC_MAX_INT && ts->step > ts->step0) left = PetscMin(left, el * (ts->max_steps - ts->step) / (ts->step - ts->step0));
  if (st->has_fluid && dg.nfluid)
    PetscCall(PetscPrintf(st->comm, "step %6" PetscInt_FMT "  t %.5f s  dt %.3e s  N %" PetscInt_FMT "  vmax %.3f m/s  rho [%.2f, %.2f]  wall %.1f s  left %.1f s\n", ts->step, (double)ts->t, (double)ts->dt, dg.nparticles, (double)dg.vmax,
                          (double)dg.rhomin, (double)dg.rhomax, el, left));
  else if (st->has_fluid) PetscCall(PetscPrintf(st->comm, "step %6" PetscInt_FMT "  t %.5f s  dt %.3e s  N %" PetscInt_FMT "  (no water left)  wall %.1f s  left %.1f s\n", ts->step, (double)ts->t, (double)ts->dt, dg.nparticles, el, left));
  else PetscCall(PetscPrintf(st->comm, "step %6" PetscInt_FMT "  t %.5f s  dt %.3e s  N %" PetscInt_FMT "  (no water)  wall %.1f s  left %.1f s\n", ts->step, (double)ts->t, (double)ts->dt, dg.nparticles, el, left));
  for (PetscInt k = 0; k < PetscMin(st->bodies->n, 4); k++) {
    const SphBody *b = &st->bodies->b[k];
    PetscCall(PetscPrintf(st->comm, "    body %" PetscInt_FMT ": x (%.5f, %.5f, %.5f) m  v (%.4f, %.4f, %.4f) m/s  |F fluid| %.4g N  |F contact| %.4g N\n", k, (double)b->x[0], (double)b->x[1], (double)b->x[2], (double)b->v[0], (double)b->v[1],
                          (double)b->v[2], (double)PetscSqrtReal(st->bodies->Ff[3 * k] * st->bodies->Ff[3 * k] + st->bodies->Ff[3 * k + 1] * st->bodies->Ff[3 * k + 1] + st->bodies->Ff[3 * k + 2] * st->bodies->Ff[3 * k + 2]),
                          (double)PetscSqrtReal(st->bodies->Fc[3 * k] * st->bodies->Fc[3 * k] + st->bodies->Fc[3 * k + 1] * st->bodies->Fc[3 * k + 1] + st->bodies->Fc[3 * k + 2] * st->bodies->Fc[3 * k + 2])));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteOutput(SphStepper *st, SphTS *ts)
{
  SphFields f;

  PetscFunctionBeginUser;
  PetscCall(SphParticlesGetFields(st->ps, &f));
  PetscCall(SphIOWriteParticles(st->io, ts->t, ts->step, &f, st->fluid, st->boundary, st->bodies));
  PetscCall(SphParticlesRestoreFields(st->ps, &f));
  PetscFunctionReturn(0);
}

const char *SphStepperLimits(const SphStepper *st)
{
  return st->bodies->n ? "acoustic, force, viscous limits at CFL 1 and contact duration / (-ts_contact_steps x -ts_cfl)" : "acoustic, force and viscous limits at CFL 1";
}

PetscErrorCode SphStepperBegin(SphStepper *st, SphTS *ts, PetscReal *dt_stable)
{
  SphFields *f = &st->f;
  PetscReal  amax, dtloc, dtglob;

  PetscFunctionBeginUser;
  st->dom->cellpairs = st->has_fluid && st->part->measured ? st->fluid->cellpairs : NULL; /* NULL before the first sweep */
  PetscCall(SphDomainUpdate(st->dom, st->ps, st->grid, st->part, st->halo, ts->step));
  PetscCall(SphParticlesGetFields(st->ps, f));
  /* first evaluation, at t_n: also sets this step's dt */
  PetscCall(Rates(st, ts, f, PETSC_TRUE, 0.0));
  if (ts->step == 0) PetscCall(SphBodyIOWrite(st->bodyio, ts->t, st->bodies, PETSC_TRUE));
  PetscCall(PetscLogEventBegin(SPH_TimeStep, 0, 0, 0, 0));
  amax  = 0;
  dtloc = PETSC_MAX_REAL;
  if (st->has_fluid) {
    for (PetscInt i = 0; i < f->n; i++) {
      if (f->kind[i] != SPH_KIND_FLUID) continue;
      const PetscReal *a  = &st->fluid->acc[0][3 * i];
      const PetscReal  ax = a[0] + st->fluid->g[0], ay = a[1] + st->fluid->g[1], az = a[2] + st->fluid->g[2];
      amax = PetscMax(amax, ax * ax + ay * ay + az * az);
    }
    dtloc = SphFluidStableDt(st->fluid, PetscSqrtReal(amax), st->fluid->mumax, ts->cfl);
  }
  /* the contact springs: the same on every rank (replicated bodies) */
  if (st->bodies->n) {
    PetscReal dtc;
    PetscCall(SphCouplingStableDt(st->coupling, st->bodies, st->contact_steps, ts->dt_fixed > 0 ? ts->dt_fixed : dtloc, &dtc));
    dtloc = PetscMin(dtloc, dtc);
  }
  if (st->nbad) dtloc = -1; /* a broken state from the last step: every rank stops below */
  {
    /* the controller's stop request rides along (ts.h): the min of its negative is minus its max */
    PetscReal loc[2] = {dtloc, -(PetscReal)ts->stop_request}, glob[2];
    PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_REAL, MPIU_MIN, st->comm));
    dtglob          = glob[0];
    ts->stop_signal = (int)-glob[1];
  }
  PetscCall(PetscLogEventEnd(SPH_TimeStep, 0, 0, 0, 0));
  if (dtglob < 0) {
    if (st->nbad)
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "[%d] %" PetscInt_FMT " particle(s) failed the guard at step %" PetscInt_FMT ", t = %g s; first: particle %lld, %s\n", st->rank, st->nbad, ts->step, (double)ts->t, (long long)st->badid, st->why));
    PetscCall(SphParticlesRestoreFields(st->ps, f));
    /* every rank is here (the flag travelled in the time-step reduction): write the state for
       inspection (the regular output before it is the last good state), then stop */
    PetscCall(WriteOutput(st, ts));
    PetscCall(SphBodyIOWrite(st->bodyio, ts->t, st->bodies, PETSC_TRUE));
    PetscCall(SphBodyIOFlush(st->bodyio));
    SETERRQ(st->comm, PETSC_ERR_NOT_CONVERGED, "The run failed its guard at step %" PetscInt_FMT ", t = %g s (the particle and the reason are above; the failed state is the last particle file): reduce -ts_cfl or -ts_dt", ts->step, (double)ts->t);
  }
  *dt_stable = dtglob;
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperAdvance(SphStepper *st, SphTS *ts, PetscReal dt)
{
  SphFields *f = &st->f;
  PetscReal  amax;

  PetscFunctionBeginUser;
  PetscCall(Predictor(st, ts, f, dt));
  /* the midpoint sweep also sums what the shifting needs, from the midpoint state */
  st->fluid->shift_sums = (PetscBool)(st->has_fluid && st->shifting->active);
  PetscCall(Rates(st, ts, f, PETSC_FALSE, 0.5 * dt));
  st->fluid->shift_sums = PETSC_FALSE;
  if (st->has_fluid && st->shifting->active) PetscCall(SphShiftingCompute(st->shifting, f, st->fluid->shift, dt));
  PetscCall(Corrector(st, ts, f, dt, &amax, &st->nbad, &st->badid, st->why, sizeof(st->why)));
  if (st->bodies->n) PetscCall(SphCouplingCommit(st->coupling));
  st->particle_steps += (PetscLogDouble)f->n;
  st->pairs += st->fluid->npairs; /* the two sweeps of a step have nearly the same pairs */
  PetscCall(SphParticlesRestoreFields(st->ps, f));
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperPostStep(SphStepper *st, SphTS *ts)
{
  PetscFunctionBeginUser;
  /* the totals written are those of the step's midpoint evaluation, with the state at its end */
  PetscCall(SphBodyIOWrite(st->bodyio, ts->t, st->bodies, PETSC_FALSE));
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperMonitor(SphStepper *st, SphTS *ts)
{
  SphFields f;

  PetscFunctionBeginUser;
  PetscCall(SphParticlesGetFields(st->ps, &f));
  PetscCall(Monitor(st, ts, &f));
  PetscCall(SphParticlesRestoreFields(st->ps, &f));
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperFailed(SphStepper *st, PetscBool *bad)
{
  PetscFunctionBeginUser;
  *bad = st->nbad ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperWriteOutput(SphStepper *st, SphTS *ts)
{
  PetscFunctionBeginUser;
  PetscCall(WriteOutput(st, ts));
  PetscCall(SphBodyIOFlush(st->bodyio));
  PetscFunctionReturn(0);
}

PetscErrorCode SphStepperGetTotals(SphStepper *st, PetscLogDouble *particle_steps, PetscLogDouble *pairs)
{
  PetscLogDouble loc[2] = {st->particle_steps, 2 * st->pairs}, glob[2];

  PetscFunctionBeginUser;
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_PETSCLOGDOUBLE, MPI_SUM, st->comm));
  *particle_steps = glob[0];
  *pairs          = glob[1];
  PetscFunctionReturn(0);
}
