/* The time controller (ts.h): the clock, the step size, the cadence of monitors, output and
   checkpoints, the wall-time and signal stops. Everything physical comes through SphTSOps. */
#include <sphdem/ts.h>
#include <sphdem/stopsignal.h>
#include <petscviewer.h>
#include <sphdem/options.h>

PetscErrorCode SphTSSetFromOptions(SphTS *ts, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ts, sizeof(*ts)));
  ts->max_time  = 1.0;
  ts->max_steps = PETSC_MAX_INT;
  ts->cfl       = 0.2;
  ts->monitor   = 100;
  PetscOptionsBegin(comm, NULL, "Time stepping options", NULL);
  PetscCall(SphOptionsReal("-ts_max_time", "Simulated time to reach [s]", "SphTSSetFromOptions", ts->max_time, &ts->max_time, NULL));
  PetscCall(SphOptionsInt("-ts_max_steps", "Largest number of steps [-]", "SphTSSetFromOptions", ts->max_steps, &ts->max_steps, NULL));
  PetscCall(SphOptionsReal("-ts_dt", "Fixed time step [s] (default: adaptive, from -ts_cfl)", "SphTSSetFromOptions", ts->dt_fixed, &ts->dt_fixed, NULL));
  PetscCall(SphOptionsReal("-ts_cfl", "CFL number of the adaptive step: dt = cfl min(sqrt(h/|a|), h/(c0 + max mu), h^2/(8 nu)) [-]", "SphTSSetFromOptions", ts->cfl, &ts->cfl, NULL));
  PetscCall(SphOptionsInt("-ts_monitor_interval", "Steps between monitor lines and diagnostics rows (0: none) [-]", "SphTSSetFromOptions", ts->monitor, &ts->monitor, NULL));
  PetscCall(SphOptionsReal("-ts_checkpoint_interval", "Write D/checkpoint.h5 every this much simulated time, and at the end [s] (0: never)", "SphTSSetFromOptions", ts->ckpt_interval, &ts->ckpt_interval, NULL));
  PetscCall(SphOptionsReal("-ts_max_walltime", "Stop cleanly with a checkpoint after this much wall time in the time loop [s] (0: no limit)", "SphTSSetFromOptions", ts->max_walltime, &ts->max_walltime, NULL));
  PetscOptionsEnd();
  PetscCheck(ts->max_time > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_max_time must be positive [s], got %g", (double)ts->max_time);
  PetscCheck(ts->max_steps >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_max_steps must be >= 0, got %" PetscInt_FMT, ts->max_steps);
  PetscCheck(ts->dt_fixed >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_dt must be positive [s] (or left out for an adaptive step), got %g", (double)ts->dt_fixed);
  PetscCheck(ts->cfl > 0 && ts->cfl <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_cfl must be in (0, 1], got %g", (double)ts->cfl);
  PetscCheck(ts->monitor >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_monitor_interval must be >= 0, got %" PetscInt_FMT, ts->monitor);
  PetscCheck(ts->ckpt_interval >= 0 && PetscIsNormalReal(ts->ckpt_interval + 1), comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_checkpoint_interval must be >= 0 [s], got %g", (double)ts->ckpt_interval);
  PetscCheck(ts->max_walltime >= 0 && PetscIsNormalReal(ts->max_walltime + 1), comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_max_walltime must be >= 0 [s], got %g", (double)ts->max_walltime);
  ts->ckpt_next = ts->ckpt_interval > 0 ? ts->ckpt_interval : PETSC_MAX_REAL;
  PetscFunctionReturn(0);
}

PetscErrorCode SphTSView(SphTS *ts, PetscViewer v)
{
  PetscFunctionBeginUser;
  if (ts->dt_fixed > 0) PetscCall(PetscViewerASCIIPrintf(v, "Time stepping: symplectic, fixed dt = %g s, to t = %g s", (double)ts->dt_fixed, (double)ts->max_time));
  else PetscCall(PetscViewerASCIIPrintf(v, "Time stepping: symplectic, adaptive dt with CFL %g, to t = %g s", (double)ts->cfl, (double)ts->max_time));
  if (ts->max_steps < PETSC_MAX_INT) PetscCall(PetscViewerASCIIPrintf(v, " or %" PetscInt_FMT " steps", ts->max_steps));
  PetscCall(PetscViewerASCIIPrintf(v, "\n"));
  PetscFunctionReturn(0);
}

PetscErrorCode SphTSSetOps(SphTS *ts, const SphTSOps *ops)
{
  PetscFunctionBeginUser;
  ts->ops = *ops;
  PetscFunctionReturn(0);
}

PetscErrorCode SphTSSetTime(SphTS *ts, PetscReal t, PetscInt step)
{
  PetscFunctionBeginUser;
  ts->t    = t;
  ts->step = step;
  if (ts->ckpt_interval > 0) ts->ckpt_next = (PetscFloorReal(t / ts->ckpt_interval + 1e-9) + 1) * ts->ckpt_interval;
  PetscFunctionReturn(0);
}

PetscErrorCode SphTSStep(SphTS *ts, MPI_Comm comm, PetscReal tend)
{
  PetscReal dts;

  PetscFunctionBeginUser;
  /* a signal may reach some ranks only: they agree on it in this step's reduction (begin), else here */
  ts->stop_request = SphStopSignalCaught();
  ts->stop_signal  = -1;
  PetscCall(ts->ops.begin(ts->ops.ctx, ts, &dts));
  if (ts->stop_signal < 0) PetscCallMPI(MPI_Allreduce(&ts->stop_request, &ts->stop_signal, 1, MPI_INT, MPI_MAX, comm));
  ts->dt_stable = dts;
  if (ts->dt_fixed > 0) {
    ts->dt = ts->dt_fixed;
    PetscCheck(ts->dt <= ts->dt_stable / ts->cfl, comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_dt %g s is above the stability limit %g s (%s) at step %" PetscInt_FMT ": use a smaller -ts_dt, or leave it out for an adaptive step", (double)ts->dt,
               (double)(ts->dt_stable / ts->cfl), ts->ops.limits, ts->step);
    if (ts->dt > ts->dt_stable && !ts->warned_dt) {
      PetscCall(PetscPrintf(comm, "Warning: -ts_dt %g s exceeds the CFL %g step %g s at step %" PetscInt_FMT "\n", (double)ts->dt, (double)ts->cfl, (double)ts->dt_stable, ts->step));
      ts->warned_dt = PETSC_TRUE;
    }
  } else ts->dt = dts;
  if (ts->t + ts->dt > tend) ts->dt = PetscMax(tend - ts->t, 1e-3 * ts->dt);
  PetscCall(ts->ops.advance(ts->ops.ctx, ts, ts->dt));
  ts->t += ts->dt;
  ts->step++;
  PetscFunctionReturn(0);
}

static PetscErrorCode Checkpoint(SphTS *ts)
{
  PetscFunctionBeginUser;
  PetscCall(ts->ops.checkpoint(ts->ops.ctx, ts));
  if (ts->ckpt_interval > 0) ts->ckpt_next = (PetscFloorReal(ts->t / ts->ckpt_interval + 1e-9) + 1) * ts->ckpt_interval;
  PetscFunctionReturn(0);
}

PetscErrorCode SphTSSolve(SphTS *ts, MPI_Comm comm)
{
  const PetscReal tend = ts->max_time * (1 - 1e-12);
  PetscBool       due = PETSC_FALSE, bad = PETSC_FALSE;
  PetscReal       last_out = -1;

  PetscFunctionBeginUser;
  PetscCheck((ts->ckpt_interval == 0 && ts->max_walltime == 0) || ts->ops.checkpoint, comm, PETSC_ERR_ARG_INCOMP, "-ts_checkpoint_interval and -ts_max_walltime write D/checkpoint.h5, which this run cannot write (-out_none?)");
  ts->t0    = ts->t;
  ts->step0 = ts->step;
  PetscCall(PetscTime(&ts->wall0));
  if (ts->ops.output_due) PetscCall(ts->ops.output_due(ts->ops.ctx, ts, &due));
  if (due) {
    PetscCall(ts->ops.output(ts->ops.ctx, ts));
    last_out = ts->t;
  }
  while (ts->t < tend && ts->step < ts->max_steps) {
    PetscCall(SphTSStep(ts, comm, ts->max_time));
    if (ts->ops.post_step) PetscCall(ts->ops.post_step(ts->ops.ctx, ts));
    if (ts->monitor && ts->step % ts->monitor == 0 && ts->ops.monitor) PetscCall(ts->ops.monitor(ts->ops.ctx, ts));
    if (ts->ops.failed) PetscCall(ts->ops.failed(ts->ops.ctx, &bad));
    if (bad) continue; /* the next begin() stops every rank with the reason */
    due = PETSC_FALSE;
    if (ts->ops.output_due) PetscCall(ts->ops.output_due(ts->ops.ctx, ts, &due));
    if (due) {
      PetscCall(ts->ops.output(ts->ops.ctx, ts));
      last_out = ts->t;
    }
    /* a stop signal: the step is done; the wall-time stop's end follows (a step that reached the end
       of the run ends it as usual) */
    if (ts->stop_signal > 0 && ts->t < tend && ts->step < ts->max_steps) {
      ts->stopped_signal = ts->stop_signal;
      break;
    }
    if (ts->ckpt_interval > 0 && ts->t >= ts->ckpt_next * (1 - 1e-12) && ts->t < tend) PetscCall(Checkpoint(ts));
    if (ts->max_walltime > 0 && ts->step % 10 == 0) {
      /* rank 0's clock decides, so that every rank stops at the same step */
      PetscLogDouble now;
      int            stop;
      PetscCall(PetscTime(&now));
      stop = now - ts->wall0 > ts->max_walltime;
      PetscCallMPI(MPI_Bcast(&stop, 1, MPI_INT, 0, comm));
      if (stop) {
        PetscCall(PetscPrintf(comm, "Stopped at the wall-time limit (-ts_max_walltime %g s) at t = %g s, step %" PetscInt_FMT ": continue with -ts_restart <out_dir>/checkpoint.h5\n", (double)ts->max_walltime, (double)ts->t, ts->step));
        ts->stopped_walltime = PETSC_TRUE;
        break;
      }
    }
  }
  {
    PetscLogDouble now;
    PetscCall(PetscTime(&now));
    ts->wall_run = now - ts->wall0;
  }
  if (ts->monitor && ts->step % ts->monitor && ts->ops.monitor) PetscCall(ts->ops.monitor(ts->ops.ctx, ts));
  if (last_out != ts->t && ts->ops.output) PetscCall(ts->ops.output(ts->ops.ctx, ts));
  /* the state at the end, so that a run can be continued to a later -ts_max_time */
  ts->stopped_checkpoint = (PetscBool)(ts->stopped_signal && ts->ops.checkpoint);
  if (ts->ckpt_interval > 0 || ts->max_walltime > 0 || ts->stopped_checkpoint) PetscCall(Checkpoint(ts));
  if (ts->stopped_signal) {
    const char *sig = SphStopSignalName(ts->stopped_signal), *file = ts->ops.checkpoint_file ? ts->ops.checkpoint_file : "<out_dir>/checkpoint.h5";
    if (ts->stopped_checkpoint) PetscCall(PetscPrintf(comm, "Stopped by %s (signal %d) at t = %g s, step %" PetscInt_FMT ": checkpoint %s; continue with -ts_restart %s\n", sig, ts->stopped_signal, (double)ts->t, ts->step, file, file));
    else PetscCall(PetscPrintf(comm, "Stopped by %s (signal %d) at t = %g s, step %" PetscInt_FMT ": no checkpoint written (-out_none)\n", sig, ts->stopped_signal, (double)ts->t, ts->step));
    /* the batch system's SIGKILL may follow soon: the log must hold the line already */
    (void)fflush(PETSC_STDOUT);
  }
  PetscFunctionReturn(0);
}
