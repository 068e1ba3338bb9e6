#include <sphdem/app.h>
#include <sphdem/version.h>
#include <sys/resource.h>

PetscErrorCode SphPeakRSS(PetscLogDouble *kb)
{
  struct rusage ru;

  PetscFunctionBeginUser;
  PetscCheck(getrusage(RUSAGE_SELF, &ru) == 0, PETSC_COMM_SELF, PETSC_ERR_SYS, "getrusage failed");
  *kb = (PetscLogDouble)ru.ru_maxrss;
  PetscFunctionReturn(0);
}

PetscErrorCode SphSimCreate(MPI_Comm comm, SphSim *sim)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(sim, sizeof(*sim)));
  sim->comm = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &sim->rank));
  PetscCallMPI(MPI_Comm_size(comm, &sim->size));
  PetscCall(SphLogRegister());
  PetscCall(SphPeakRSS(&sim->rss0));
  PetscFunctionReturn(0);
}

/* Mistyped or unknown options stop the run: the optimized PETSc build would ignore them silently. */
static PetscErrorCode RejectLeftoverOptions(MPI_Comm comm)
{
  PetscInt N, nleft;
  char   **names, **values;
  char     list[2048] = "";

  PetscFunctionBeginUser;
  {
    /* PETSc's own options that are read only at finalize */
    const char *late[] = {"-options_left", "-malloc_dump", "-malloc_view", "-memory_view", "-log_view", "-log_view_memory", "-log_trace"};
    PetscBool   has;
    for (size_t k = 0; k < sizeof(late) / sizeof(late[0]); k++) PetscCall(PetscOptionsHasName(NULL, NULL, late[k], &has));
  }
  PetscCall(PetscOptionsLeftGet(NULL, &N, &names, &values));
  for (PetscInt i = 0; i < N; i++) {
    PetscCall(PetscStrlcat(list, " -", sizeof(list)));
    PetscCall(PetscStrlcat(list, names[i], sizeof(list)));
  }
  nleft = N; /* the restore zeroes N */
  PetscCall(PetscOptionsLeftRestore(NULL, &N, &names, &values));
  PetscCheck(nleft == 0, comm, PETSC_ERR_ARG_WRONG, "%" PetscInt_FMT " unknown or unused option(s):%s. See sphdem -help for the options and their units", nleft, list);
  PetscFunctionReturn(0);
}

/* An effect's option given for a scene that has nothing for it to act on is an error, not a silent
   no-op (a user who sets -sph_nu in a scene without water has misread the scene or the option). */
static PetscErrorCode RejectUnusableOptions(SphSim *sim)
{
  const SphScene *sc    = &sim->scene;
  const PetscBool water = sim->has_fluid, bodies = (PetscBool)(sim->bodies.n > 0);
  const PetscBool walls = (PetscBool)(sc->has_tank || sc->nobstacle > 0);
  struct {
    const char *name;
    PetscBool   usable;
    const char *needs;
  } o[] = {
      {"-sph_nu", water, "water (-fluid_boxes)"},
      {"-sph_visc_alpha", water, "water (-fluid_boxes)"},
      {"-sph_xsph_eps", water, "water (-fluid_boxes)"},
      {"-sph_density_diffusion", water, "water (-fluid_boxes)"},
      {"-sph_delta", water, "water (-fluid_boxes)"},
      {"-sph_c0", water, "water (-fluid_boxes)"},
      {"-sph_shifting", water, "water (-fluid_boxes)"},
      {"-sph_shifting_coef", (PetscBool)(water && sim->shifting.on), "water and -sph_shifting"},
      {"-sph_shifting_surface", (PetscBool)(water && sim->shifting.on), "water and -sph_shifting"},
      {"-sph_boundary_walls", (PetscBool)(water && walls), "water and a tank or obstacles"},
      {"-sph_wall_repulsion", (PetscBool)(water && walls), "water and a tank or obstacles"},
      {"-sph_boundary_bodies", (PetscBool)(water && bodies), "water and bodies (-body_count)"},
      {"-body_fluid_boundary", (PetscBool)(water && bodies), "water and bodies (-body_count)"},
      {"-sph_body_repulsion", (PetscBool)(water && bodies), "water and bodies (-body_count)"},
      {"-sph_boundary_body_acceleration", (PetscBool)(water && bodies), "water and bodies (-body_count)"},
      {"-body_particle_mass", (PetscBool)(water && bodies), "water and bodies (-body_count)"},
      {"-contact_damping", bodies, "bodies (-body_count)"},
      {"-contact_bodies", (PetscBool)(sim->bodies.n > 1), "two or more bodies (-body_count)"},
      {"-ts_contact_steps", bodies, "bodies (-body_count)"},
      {"-body_out_interval", bodies, "bodies (-body_count)"},
      {"-wall_kn", (PetscBool)(bodies && walls), "bodies and a tank or obstacles"},
      {"-wall_restitution", (PetscBool)(bodies && walls), "bodies and a tank or obstacles"},
      {"-wall_friction", (PetscBool)(bodies && walls), "bodies and a tank or obstacles"},
      {"-gauges", water, "water (-fluid_boxes)"},
      {"-probes", water, "water (-fluid_boxes)"},
      {"-wall_probes", (PetscBool)(water && walls), "water and a tank or obstacles"},
      {"-wall_forces", (PetscBool)(water && walls), "water and a tank or obstacles"},
      {"-probe_interval", SphProbesActive(&sim->probes), "-gauges, -probes, -wall_probes or -wall_forces"},
  };

  PetscFunctionBeginUser;
  for (size_t k = 0; k < sizeof(o) / sizeof(o[0]); k++) {
    PetscBool set;
    PetscCall(PetscOptionsHasName(NULL, NULL, o[k].name, &set));
    PetscCheck(!set || o[k].usable, sim->comm, PETSC_ERR_ARG_INCOMP, "Option %s was given, but this scene has nothing for it to act on: it needs %s. Remove the option or add what it needs", o[k].name, o[k].needs);
  }
  PetscFunctionReturn(0);
}

/* Which physical effects this scene has, and what in it calls for each: what a scene does not
   contain is not computed (no sweep without water, no contact search without a partner in reach,
   each pair term compiled out when its coefficient is zero). */
static PetscErrorCode ViewEffects(SphSim *sim, PetscViewer v)
{
  const SphFluid *fl    = &sim->fluid;
  const SphScene *sc    = &sim->scene;
  const PetscInt  nb    = sim->bodies.n;
  const PetscBool water = sim->has_fluid, walls = (PetscBool)(sc->has_tank || sc->nobstacle > 0);
  const PetscReal g = PetscSqrtReal(sc->g[0] * sc->g[0] + sc->g[1] * sc->g[1] + sc->g[2] * sc->g[2]);
  char            walls_why[128];
  struct {
    const char *name;
    PetscBool   on;
    const char *why;
  } e[] = {
      {"fluid continuity and pressure (eqs. 4-6)", water, water ? "water blocks (-fluid_boxes)" : "no water"},
      {"laminar viscosity (eq. 5)", (PetscBool)(water && fl->nu > 0),
       !water       ? "no water"
       : fl->nu > 0 ? "-sph_nu > 0"
                    : "-sph_nu 0"},
      {"artificial viscosity", (PetscBool)(water && fl->alpha > 0),
       !water          ? "no water"
       : fl->alpha > 0 ? "-sph_visc_alpha > 0"
                       : "-sph_visc_alpha 0"},
      {"XSPH (eq. 7)", (PetscBool)(water && fl->eps > 0),
       !water        ? "no water"
       : fl->eps > 0 ? "-sph_xsph_eps > 0"
                     : "-sph_xsph_eps 0"},
      {"density diffusion", (PetscBool)(water && fl->dd != SPH_DIFFUSION_NONE && fl->delta > 0),
       !water                         ? "no water"
       : fl->dd != SPH_DIFFUSION_NONE ? "-sph_density_diffusion"
                                      : "-sph_density_diffusion none"},
      {"fixed boundary particles", (PetscBool)(water && walls),
       !water   ? "no water (walls are exact planes for the bodies)"
       : !walls ? "no tank, no obstacle"
                : walls_why},
      {"boundary density from the water", sim->boundary.active,
       sim->boundary.active ? "-sph_boundary_walls or -sph_boundary_bodies a rule that computes it, with water"
       : !water             ? "no water"
                            : "every boundary of this scene integrates its density"},
      {"water-wall repulsion", sim->boundary.wall_repel,
       sim->boundary.wall_repel ? "water and walls; -sph_wall_repulsion > 0 (default: the walls' rule's)"
       : !(water && walls)      ? "no water or no wall"
                                : "-sph_wall_repulsion 0 (default with these walls)"},
      {"water-body repulsion", sim->boundary.repel,
       sim->boundary.repel  ? "water and bodies; -sph_body_repulsion > 0"
       : !(water && nb > 0) ? "no water or no body"
                            : "-sph_body_repulsion 0"},
      {"rigid bodies (eqs. 8-9)", (PetscBool)(nb > 0), nb > 0 ? "-body_count > 0" : "no body"},
      {"fluid-body force (eq. 10)", (PetscBool)(water && nb > 0),
       nb == 0 ? "no body"
       : water ? "bodies in water"
               : "no water"},
      {"body-body contact (eqs. 11-15)", (PetscBool)(nb > 1),
       nb < 2                                               ? "fewer than two bodies"
       : sim->coupling.bodies == SPH_CONTACT_BODIES_SURFACE ? "two or more bodies; surface points against true surfaces (-contact_bodies surface), where bounding spheres meet"
                                                            : "two or more bodies; multisphere pairs (-contact_bodies spheres), where bounding spheres meet"},
      {"body-wall contact (eqs. 11-15)", (PetscBool)(nb > 0 && walls),
       nb == 0 ? "no body"
       : walls ? "bodies and a tank or obstacles (searched only where a body is in reach)"
               : "no tank, no obstacle"},
      {"gravity", (PetscBool)(g > 0), g > 0 ? "-gravity" : "-gravity 0,0,0"},
  };

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(walls_why, sizeof(walls_why), "tank or obstacles next to water; %s (-sph_boundary_walls)", sim->boundary.walls->name));
  PetscCall(PetscViewerASCIIPrintf(v, "Effects in this scene:\n"));
  for (size_t k = 0; k < sizeof(e) / sizeof(e[0]); k++) PetscCall(PetscViewerASCIIPrintf(v, "  %-3s %-42s %s\n", e[k].on ? "on" : "off", e[k].name, e[k].why));
  PetscFunctionReturn(0);
}

/* The controller's callbacks: the stepper's physics, the probes after each step, the particle
   output's cadence (with the probes' flush), the checkpoint. */
static PetscErrorCode TSBegin(void *ctx, SphTS *ts, PetscReal *dt)
{
  return SphStepperBegin(&((SphSim *)ctx)->stepper, ts, dt);
}
static PetscErrorCode TSAdvance(void *ctx, SphTS *ts, PetscReal dt)
{
  return SphStepperAdvance(&((SphSim *)ctx)->stepper, ts, dt);
}
static PetscErrorCode TSPostStep(void *ctx, SphTS *ts)
{
  SphSim   *sim = (SphSim *)ctx;
  PetscBool bad;

  PetscFunctionBeginUser;
  PetscCall(SphStepperPostStep(&sim->stepper, ts));
  /* the probes, where asked for, sample a step that passed the guard (every rank knows alike) */
  if (SphProbesActive(&sim->probes)) {
    PetscCall(SphStepperFailed(&sim->stepper, &bad));
    if (!bad) PetscCall(SphProbesSample(&sim->probes, ts->t, ts->step, &sim->ps, &sim->grid, &sim->fluid, &sim->boundary));
  }
  PetscFunctionReturn(0);
}
static PetscErrorCode TSMonitor(void *ctx, SphTS *ts)
{
  return SphStepperMonitor(&((SphSim *)ctx)->stepper, ts);
}
static PetscErrorCode TSFailed(void *ctx, PetscBool *bad)
{
  return SphStepperFailed(&((SphSim *)ctx)->stepper, bad);
}
static PetscErrorCode TSOutputDue(void *ctx, SphTS *ts, PetscBool *due)
{
  return SphIOOutputDue(((SphSim *)ctx)->io, ts->t, due);
}
static PetscErrorCode TSOutput(void *ctx, SphTS *ts)
{
  PetscFunctionBeginUser;
  PetscCall(SphStepperWriteOutput(&((SphSim *)ctx)->stepper, ts));
  PetscCall(SphProbesFlush(&((SphSim *)ctx)->probes));
  PetscFunctionReturn(0);
}
static PetscErrorCode TSCheckpoint(void *ctx, SphTS *ts)
{
  SphSim     *sim = (SphSim *)ctx;
  const char *dir;

  PetscFunctionBeginUser;
  PetscCall(SphIOGetDirectory(sim->io, &dir));
  PetscCall(SphCheckpointWrite(&sim->ckpt, dir, ts->t, ts->step));
  PetscFunctionReturn(0);
}

/* The checkpoint's parts: each module saves and loads its own. */
static PetscErrorCode CkScene(void *ctx, SphCheckpointFile *cf)
{
  return SphSceneCheckpointSave(&((SphSim *)ctx)->scene, cf);
}
static PetscErrorCode CkSceneLoad(void *ctx, SphCheckpointFile *cf)
{
  return SphSceneCheckpointLoad(&((SphSim *)ctx)->scene, cf);
}
static PetscErrorCode CkBodies(void *ctx, SphCheckpointFile *cf)
{
  return SphBodiesCheckpointSave(&((SphSim *)ctx)->bodies, cf);
}
static PetscErrorCode CkBodiesLoad(void *ctx, SphCheckpointFile *cf)
{
  return SphBodiesCheckpointLoad(&((SphSim *)ctx)->bodies, cf);
}
static PetscErrorCode CkParticles(void *ctx, SphCheckpointFile *cf)
{
  return SphParticlesCheckpointSave(&((SphSim *)ctx)->ps, cf);
}
static PetscErrorCode CkParticlesLoad(void *ctx, SphCheckpointFile *cf)
{
  return SphParticlesCheckpointLoad(&((SphSim *)ctx)->ps, cf, ((SphSim *)ctx)->bodies.n);
}
static PetscErrorCode CkContact(void *ctx, SphCheckpointFile *cf)
{
  return ((SphSim *)ctx)->bodies.n ? SphContactHistoryCheckpointSave(&((SphSim *)ctx)->coupling.contact.hist, cf) : 0;
}
static PetscErrorCode CkContactLoad(void *ctx, SphCheckpointFile *cf)
{
  return ((SphSim *)ctx)->bodies.n ? SphContactHistoryCheckpointLoad(&((SphSim *)ctx)->coupling.contact.hist, cf) : 0;
}
static PetscErrorCode CkDomain(void *ctx, SphCheckpointFile *cf)
{
  return SphDomainCheckpointSave(&((SphSim *)ctx)->dom, cf);
}
static PetscErrorCode CkDomainLoad(void *ctx, SphCheckpointFile *cf)
{
  return SphDomainCheckpointLoad(&((SphSim *)ctx)->dom, cf);
}
static PetscErrorCode CkOutput(void *ctx, SphCheckpointFile *cf)
{
  return SphIOCheckpointSave(((SphSim *)ctx)->io, cf);
}
static PetscErrorCode CkOutputLoad(void *ctx, SphCheckpointFile *cf)
{
  return SphIOCheckpointLoad(((SphSim *)ctx)->io, cf);
}
static PetscErrorCode CkBodyOutput(void *ctx, SphCheckpointFile *cf)
{
  return ((SphSim *)ctx)->bodies.n ? SphBodyIOCheckpointSave(&((SphSim *)ctx)->bodyio, cf) : 0;
}
static PetscErrorCode CkBodyOutputLoad(void *ctx, SphCheckpointFile *cf)
{
  return ((SphSim *)ctx)->bodies.n ? SphBodyIOCheckpointLoad(&((SphSim *)ctx)->bodyio, cf) : 0;
}

static PetscErrorCode AddCheckpointParts(SphSim *sim)
{
  SphCheckpoint *ck = &sim->ckpt;

  PetscFunctionBeginUser;
  PetscCall(SphCheckpointAddPart(ck, "scene", CkScene, CkSceneLoad, sim));
  PetscCall(SphCheckpointAddPart(ck, "bodies", CkBodies, CkBodiesLoad, sim));
  PetscCall(SphCheckpointAddPart(ck, "particles", CkParticles, CkParticlesLoad, sim));
  PetscCall(SphCheckpointAddPart(ck, "contact", CkContact, CkContactLoad, sim));
  PetscCall(SphCheckpointAddPart(ck, "domain", CkDomain, CkDomainLoad, sim));
  PetscCall(SphCheckpointAddPart(ck, "output", CkOutput, CkOutputLoad, sim));
  PetscCall(SphCheckpointAddPart(ck, "body_output", CkBodyOutput, CkBodyOutputLoad, sim));
  PetscFunctionReturn(0);
}

static PetscErrorCode WireTimeLoop(SphSim *sim)
{
  SphStepper *st  = &sim->stepper;
  SphTSOps    ops = {0};
  PetscBool   none;

  PetscFunctionBeginUser;
  st->comm      = sim->comm;
  st->rank      = sim->rank;
  st->has_fluid = sim->has_fluid;
  st->ps        = &sim->ps;
  st->dom       = &sim->dom;
  st->grid      = &sim->grid;
  st->part      = &sim->part;
  st->halo      = &sim->halo;
  st->fluid     = &sim->fluid;
  st->shifting  = &sim->shifting;
  st->boundary  = &sim->boundary;
  st->scene     = &sim->scene;
  st->bodies    = &sim->bodies;
  st->coupling  = &sim->coupling;
  st->io        = sim->io;
  st->bodyio    = &sim->bodyio;
  PetscCall(SphIOIsOff(sim->io, &none));
  ops.ctx             = sim;
  ops.begin           = TSBegin;
  ops.limits          = SphStepperLimits(st);
  ops.advance         = TSAdvance;
  ops.post_step       = TSPostStep;
  ops.monitor         = TSMonitor;
  ops.failed          = TSFailed;
  ops.output_due      = TSOutputDue;
  ops.output          = TSOutput;
  ops.checkpoint      = none ? NULL : TSCheckpoint;
  ops.checkpoint_file = sim->ckpt.file;
  PetscCall(SphTSSetOps(&sim->ts, &ops));
  PetscFunctionReturn(0);
}

PetscErrorCode SphSimSetUp(SphSim *sim)
{
  PetscViewer v = PETSC_VIEWER_STDOUT_(sim->comm);

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(SPH_Setup, 0, 0, 0, 0));
  PetscCall(PetscOptionsHasName(NULL, NULL, "-help", &sim->help));
  PetscCall(SphSceneSetFromOptions(&sim->scene, sim->comm));
  PetscCall(SphSchemeSetFromOptions(&sim->scheme, sim->comm));
  PetscCall(SphFluidSetFromOptions(&sim->fluid, &sim->scheme, sim->comm));
  PetscCall(SphShiftingSetFromOptions(&sim->shifting, &sim->scheme, sim->comm));
  PetscCall(SphGridSetFromOptions(&sim->grid, sim->comm));
  PetscCall(SphPartitionSetFromOptions(&sim->part, sim->comm));
  PetscCall(SphIOCreate(sim->comm, &sim->io));
  PetscCall(SphIOSetFromOptions(sim->io));
  PetscCall(SphTSSetFromOptions(&sim->ts, sim->comm));
  PetscCall(SphStepperSetFromOptions(&sim->stepper, sim->comm));
  PetscCall(SphBodiesSetFromOptions(&sim->bodies, sim->comm));
  PetscCall(SphCouplingSetFromOptions(&sim->coupling, sim->comm));
  PetscCall(SphBoundarySetFromOptions(&sim->boundary, &sim->scheme, sim->comm));
  PetscCall(SphCheckpointSetFromOptions(&sim->ckpt, sim->comm));
  PetscCall(SphProbesSetFromOptions(&sim->probes, sim->comm));
  if (sim->help) {
    PetscCall(PetscLogEventEnd(SPH_Setup, 0, 0, 0, 0));
    PetscFunctionReturn(0);
  }
  PetscCall(RejectLeftoverOptions(sim->comm));

  sim->has_fluid = sim->scene.nfluid > 0 ? PETSC_TRUE : PETSC_FALSE;
  PetscCheck(sim->has_fluid || sim->bodies.n, sim->comm, PETSC_ERR_ARG_WRONG, "The scene is empty: it has neither water (-fluid_boxes) nor bodies (-body_count); see -help, or an options file in examples/");
  PetscCall(RejectUnusableOptions(sim));
  /* without water there is no sound speed to derive, and no SPH sweep to run (only its kernel
     support still sizes the cells) */
  sim->fluid.speed_bound = sim->stepper.guard_speed; /* the guard bounds the speeds the fixed-point XSPH must hold */
  PetscCall(SphFluidSetUp(&sim->fluid, sim->scene.dp, sim->scene.depth, sim->scene.g, sim->has_fluid));
  PetscCall(SphShiftingSetUp(&sim->shifting, &sim->fluid));
  {
    /* the bodies' boundary layers are as many as the walls' (SphSceneSetDomain's rule) */
    const PetscInt layers = sim->scene.layers ? sim->scene.layers : PetscMax(1, (PetscInt)PetscCeilReal(sim->fluid.kernel.support / sim->scene.dp - 0.5 - 1e-9));
    PetscCall(SphBodiesSetUp(&sim->bodies, &sim->fluid, sim->scene.dp, layers, sim->has_fluid, sim->scene.g, sim->comm));
  }
  sim->scene.bodies = &sim->bodies;
  PetscCall(SphBoundarySetUp(&sim->boundary, sim->has_fluid, (PetscBool)(sim->scene.has_tank || sim->scene.nobstacle > 0), sim->bodies.n, sim->scene.g, &sim->fluid));
  PetscCall(SphSceneSetDomain(&sim->scene, sim->fluid.kernel.support, sim->comm));
  {
    PetscInt  nw;
    PetscReal box[6 * SPH_BOUNDARY_MAX_WALLS];
    PetscCall(SphSceneWallBoxes(&sim->scene, &nw, box));
    PetscCall(SphBoundarySetWalls(&sim->boundary, sim->scene.has_tank ? 5 : 0, nw, box));
  }
  PetscCall(SphGridSetUp(&sim->grid, sim->comm, sim->scene.domain_lo, sim->scene.domain_hi, sim->fluid.kernel.support));
  PetscCall(SphParticlesCreate(sim->comm, sim->bodies.n ? PETSC_TRUE : PETSC_FALSE, &sim->ps));
  PetscCall(SphHaloCreate(sim->comm, &sim->halo));
  PetscCall(SphDomainCreate(sim->comm, &sim->dom));
  {
    /* decompose first, then create each particle on its owner: no start-up migration, whose
       buffers would double the peak memory */
    PetscInt *work;
    PetscCall(PetscMalloc1(sim->grid.ncells, &work));
    PetscCall(SphSceneCountWork(&sim->scene, &sim->fluid, &sim->grid, &sim->ps, work));
    PetscCall(SphDomainDecompose(&sim->dom, &sim->grid, &sim->part, &sim->halo, work));
    PetscCall(PetscFree(work));
  }
  PetscCall(SphSceneGenerate(&sim->scene, &sim->fluid, &sim->grid, &sim->ps));
  PetscCall(SphBodiesFreeSamples(&sim->bodies));
  PetscCall(SphCouplingSetUp(&sim->coupling, &sim->bodies, &sim->scene));
  /* a restart replaces the generated particles and the bodies' states with the checkpoint's */
  PetscCall(AddCheckpointParts(sim));
  if (sim->ckpt.restarting) {
    PetscReal t;
    PetscInt  step, N;
    PetscCall(SphCheckpointOpen(&sim->ckpt, &t, &step));
    PetscCall(SphCheckpointLoadPart(&sim->ckpt, "scene"));
    PetscCall(SphCheckpointLoadPart(&sim->ckpt, "bodies"));
    PetscCheck(t < sim->ts.max_time, sim->comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_restart %s: the checkpoint is at t = %g s, not before -ts_max_time %g s: give a later -ts_max_time", sim->ckpt.restart, (double)t, (double)sim->ts.max_time);
    PetscCall(SphCheckpointLoadPart(&sim->ckpt, "particles"));
    PetscCall(SphCheckpointLoadPart(&sim->ckpt, "contact"));
    PetscCall(SphCheckpointLoadPart(&sim->ckpt, "domain"));
    PetscCall(SphCheckpointLoadPart(&sim->ckpt, "output"));
    PetscCall(SphTSSetTime(&sim->ts, t, step));
    PetscCall(SphParticlesGetGlobalSize(&sim->ps, &N));
    PetscCall(PetscPrintf(sim->comm, "Restart: %s at t = %g s, step %" PetscInt_FMT ", %" PetscInt_FMT " particles\n", sim->ckpt.restart, (double)t, step, N));
  }

  PetscCall(PetscViewerASCIIPrintf(v, "sphdem %s on %d rank(s)\n", SPHDEM_VERSION, sim->size));
  PetscCall(SphSceneView(&sim->scene, v));
  if (sim->has_fluid) {
    PetscCall(SphSchemeView(&sim->scheme, v));
    PetscCall(SphFluidView(&sim->fluid, v));
    PetscCall(SphShiftingView(&sim->shifting, v));
    PetscCall(SphBoundaryView(&sim->boundary, v));
  } else PetscCall(PetscViewerASCIIPrintf(v, "Fluid: none in this scene (no SPH sweep runs)\n"));
  PetscCall(SphBodiesView(&sim->bodies, v));
  PetscCall(ViewEffects(sim, v));
  PetscCall(SphGridView(&sim->grid, v));
  PetscCall(SphTSView(&sim->ts, v));
  PetscCall(SphStepperView(&sim->stepper, v));
  PetscCall(SphIOView(sim->io, v));
  PetscCall(SphIOSetUp(sim->io, &sim->fluid, &sim->boundary));
  PetscCall(SphProbesSetUp(&sim->probes, &sim->scene, &sim->fluid, &sim->boundary, sim->io, sim->ckpt.restarting ? sim->ts.t : -1));
  PetscCall(SphProbesView(&sim->probes, v));
  {
    PetscBool none;
    PetscCall(SphIOIsOff(sim->io, &none));
    PetscCall(SphBodyIOSetUp(&sim->bodyio, sim->comm, sim->io, sim->bodies.out_interval, (PetscBool)(sim->bodies.n > 0 && !none)));
    PetscCall(SphCheckpointLoadPart(&sim->ckpt, "body_output"));
    PetscCall(SphCheckpointClose(&sim->ckpt));
    PetscCheck(!none || (sim->ts.ckpt_interval == 0 && sim->ts.max_walltime == 0), sim->comm, PETSC_ERR_ARG_INCOMP, "-ts_checkpoint_interval and -ts_max_walltime write D/checkpoint.h5: remove -out_none");
  }
  PetscCall(WireTimeLoop(sim));
  PetscCall(PetscLogEventEnd(SPH_Setup, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SphSimRun(SphSim *sim)
{
  PetscLogDouble rss = 0, rssd, tot[2], loc[2];
  PetscInt       N;
  PetscLogDouble steps, pairs;

  PetscFunctionBeginUser;
  if (sim->help) PetscFunctionReturn(0);
  PetscCall(SphTSSolve(&sim->ts, sim->comm));
  PetscCall(SphBodyIOFlush(&sim->bodyio));
  PetscCall(SphProbesFlush(&sim->probes));
  PetscCall(SphStepperGetTotals(&sim->stepper, &steps, &pairs));
  PetscCall(SphPeakRSS(&rss));
  rssd   = rss - sim->rss0;
  loc[0] = rss;
  loc[1] = rssd;
  PetscCall(MPIU_Allreduce(loc, tot, 2, MPIU_PETSCLOGDOUBLE, MPI_SUM, sim->comm));
  PetscCall(SphParticlesGetGlobalSize(&sim->ps, &N));
  PetscCall(PetscPrintf(sim->comm, "Run: %" PetscInt_FMT " steps, %.3f s simulated, %.2f s wall in the loop; %.4g particle-steps/s, %.4g pair interactions/s\n", sim->ts.step - sim->ts.step0, (double)(sim->ts.t - sim->ts.t0), sim->ts.wall_run,
                        steps / sim->ts.wall_run, pairs / sim->ts.wall_run));
  PetscCall(
      PetscPrintf(sim->comm, "Memory: peak resident %.1f MB over all ranks (%.0f bytes/particle); %.1f MB above start-up (%.0f bytes/particle)\n", tot[0] / 1024.0, tot[0] * 1024.0 / PetscMax(N, 1), tot[1] / 1024.0, tot[1] * 1024.0 / PetscMax(N, 1)));
  {
    PetscInt ng = sim->halo.ng, ngs;
    PetscCall(MPIU_Allreduce(&ng, &ngs, 1, MPIU_INT, MPI_SUM, sim->comm));
    PetscCall(PetscPrintf(sim->comm,
                          "Domain: %" PetscInt_FMT " particles at the end, %" PetscInt_FMT " removed after leaving the domain, %" PetscInt_FMT " migrations, %" PetscInt_FMT " repartitions; %" PetscInt_FMT " ghosts (%.1f %% of the particles)\n", N,
                          sim->dom.nremoved, sim->dom.nmigrations, sim->part.nrepartitions, ngs, 100.0 * ngs / PetscMax(N, 1)));
  }
  if (sim->has_fluid && sim->size > 1) {
    /* the sweep's own balance over the run: pairs swept per rank, max / mean */
    PetscLogDouble p = sim->fluid.npairs_total, pmax, psum;
    PetscCall(MPIU_Allreduce(&p, &pmax, 1, MPIU_PETSCLOGDOUBLE, MPI_MAX, sim->comm));
    PetscCall(MPIU_Allreduce(&p, &psum, 1, MPIU_PETSCLOGDOUBLE, MPI_SUM, sim->comm));
    PetscCall(PetscPrintf(sim->comm, "Load: pairs swept per rank, max/mean %.3f over the run (-partition_load %s)\n", psum > 0 ? pmax * sim->size / psum : 1.0, sim->part.measured ? "pairs" : "particles"));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SphSimDestroy(SphSim *sim)
{
  PetscFunctionBeginUser;
  PetscCall(SphIODestroy(&sim->io));
  if (sim->ps.sw) PetscCall(SphParticlesDestroy(&sim->ps));
  PetscCall(SphHaloDestroy(&sim->halo));
  PetscCall(SphDomainDestroy(&sim->dom));
  PetscCall(SphGridDestroy(&sim->grid));
  PetscCall(SphFluidDestroy(&sim->fluid));
  PetscCall(SphShiftingDestroy(&sim->shifting));
  PetscCall(SphStepperDestroy(&sim->stepper));
  PetscCall(SphBodyIODestroy(&sim->bodyio));
  PetscCall(SphCouplingDestroy(&sim->coupling));
  PetscCall(SphBodiesDestroy(&sim->bodies));
  PetscCall(SphBoundaryDestroy(&sim->boundary));
  PetscCall(SphCheckpointDestroy(&sim->ckpt));
  PetscCall(SphProbesDestroy(&sim->probes));
  PetscFunctionReturn(0);
}

int SphSimExitStatus(const SphSim *sim)
{
  if (!sim->ts.stopped_signal) return 0;
  return sim->ts.stopped_checkpoint ? SPH_EXIT_SIGNAL : SPH_EXIT_SIGNAL_NO_CHECKPOINT;
}
