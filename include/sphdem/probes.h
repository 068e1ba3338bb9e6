#ifndef SPHDEM_PROBES_H
#define SPHDEM_PROBES_H
/* Probes: measurements written during the run at their own interval, far finer than the particle
   output (doc/usage.md, "Probes"). Options:
     -gauges x,y,...          water-height gauges: vertical lines at (x, y) [m]
     -probes x,y,z,...        pressure and velocity of the water at points [m]
     -wall_probes x,y,z,...   pressure of the fixed boundary particles (tank walls, obstacles) at points [m]
     -wall_forces             force and moment of the water on each tank wall and obstacle
     -wall_forces_point x,y,z the point the moments are taken about [m] (default the origin)
     -probe_interval T        simulated time between samples [s] (0: every step)
   Methods:
     kernel sum   S(x) = sum_b V_b W(x - x_b) over the water, V_b = m_b / rho_b (1 inside the water,
                  1/2 on a flat free surface, 0 away from it)
     gauge        S on points dz = dp/4 apart up the vertical line from the tank floor (the domain's
                  bottom without a tank) to the domain's top; the surface is where S falls through
                  1/2 above the highest point with S >= 1/2, linear between that point and the next
     probe        Shepard interpolation p(x) = sum_b V_b p_b W / S(x), and the same for the velocity
     wall probe   the value at x of the kernel-weighted linear fit p_b ~ c_0 + c . (x_b - x) over the
                  fixed boundary particles (their own V_b and pressure): exact for a linear field,
                  where Shepard's mean would give the pressure at the particles' weighted centroid,
                  inside the wall (the boundary rules continue the water's pressure into the walls)
     wall force   F_w = sum_{b in w} m_b a_b over the fixed boundary particles of wall w, a_b the rate
                  of the pair sweep (the pressure and viscous pair forces of the water on b: the force
                  that the bodies get by eq. 10), m_b the mass with which b acts on the water; moment
                  M_w = sum (x_b - x_o) x m_b a_b about the point x_o
   Each rank sums over its own particles only (ghosts are another rank's), in integer quanta (as the
   XSPH sums, fluid.h), and ONE MPI_Allreduce of the packed buffer gives every rank the totals: the
   sums do not depend on the order of the particles, so on the decomposition. The forces are those of
   the step's last force evaluation (its midpoint, as the bodies' rows of bodyio.h), the positions,
   velocities and densities (so the pressures) those at its end; the density of a boundary particle
   whose rule computes it is that of the last evaluation. */
#include <stdint.h>
#include <sphdem/particles.h>
#include <sphdem/grid.h>
#include <sphdem/fluid.h>
#include <sphdem/boundary.h>
#include <sphdem/scene.h>
#include <sphdem/io.h>

#define SPH_PROBES_MAX        256  /* gauges, probes and wall probes, each */
#define SPH_PROBES_WALL_NQ    14   /* sums per wall probe: the linear fit's moments */
#define SPH_PROBES_FLUSH_ROWS 4096 /* samples held at most before they go to probes.h5 */

/* The tables, one CSV each and one dataset of probes.h5 each (doc/usage.md, "Probes"). */
enum { SPH_PROBES_GAUGES, SPH_PROBES_POINTS, SPH_PROBES_WALL_POINTS, SPH_PROBES_WALL_FORCES, SPH_PROBES_NTABLE };
typedef struct {
  PetscInt   ncol; /* t, step and the values; 0: not written */
  FILE      *csv;  /* rank 0 */
  double    *rows; /* rank 0: the rows since the last flush to probes.h5 */
  PetscInt   nrows, cap;
  PetscInt64 nh5; /* rows in probes.h5 */
} SphProbesTable;

typedef struct {
  MPI_Comm    comm;
  PetscMPIInt rank;
  /* options */
  PetscInt  ngauge, nprobe, nwprobe;
  PetscReal gauge[2 * SPH_PROBES_MAX + 2]; /* one more than allowed: a longer list is detected */
  PetscReal probe[3 * SPH_PROBES_MAX + 3];
  PetscReal wprobe[3 * SPH_PROBES_MAX + 3];
  PetscBool wall_forces;
  PetscReal xo[3];    /* -wall_forces_point */
  PetscReal interval; /* -probe_interval [s] */
  /* derived */
  PetscBool        active; /* something to sample */
  PetscReal        next;   /* time of the next sample */
  PetscReal        z0, dz; /* the gauges' sample points z0 + k dz, k < nz */
  PetscInt         nz;
  PetscInt         nwall, ntank; /* fixed walls' boxes (boundary.h), the tank's first */
  const PetscReal *wall;
  PetscReal        qf, qp, qv, *qF, *qM; /* quanta per unit: fill, pressure, velocity, force and moment per wall */
  int64_t         *buf, *rbuf;
  PetscInt         len;
  int64_t          failed;  /* rank 0: writing the last sample failed */
  PetscInt         pending; /* samples since the last flush (every rank) */
  SphProbesTable   tab[SPH_PROBES_NTABLE];
  char             dir[PETSC_MAX_PATH_LEN];
  SphIO            io;
} SphProbes;

PETSC_EXTERN PetscErrorCode SphProbesSetFromOptions(SphProbes *, MPI_Comm);
/* Checks every point against the scene (sc, its domain set), sizes the buffers and opens the CSV
   files in the output directory (rank 0; error on every rank if that fails): anew, or, restarting
   at t_restart >= 0 (a new run: -1), keeping the rows up to t_restart of the files and of probes.h5
   that this run's options write alike. fl, bd: set up; bd: its walls known. */
PETSC_EXTERN PetscErrorCode SphProbesSetUp(SphProbes *, const SphScene *sc, const SphFluid *fl, const SphBoundary *bd, SphIO io, PetscReal t_restart);
PETSC_EXTERN PetscErrorCode SphProbesView(const SphProbes *, PetscViewer);
/* Has the run asked for any probe? */
static inline PetscBool SphProbesActive(const SphProbes *p)
{
  return p->active;
}
/* A sample at time t if one is due (nothing otherwise, not even a reduction: every rank decides
   alike from t): the owned particles of ps, sorted in g's cell lists, fl's rates of the last force
   evaluation (indexed as ps), bd's wetted masses. Collective. */
PETSC_EXTERN PetscErrorCode SphProbesSample(SphProbes *, PetscReal t, PetscInt step, SphParticles *ps, const SphGrid *g, const SphFluid *fl, const SphBoundary *bd);
/* Append the rows since the last flush to D/probes.h5 (rank 0; collective for the error): at each
   particle output, at the end, and after SPH_PROBES_FLUSH_ROWS samples without one. */
PETSC_EXTERN PetscErrorCode SphProbesFlush(SphProbes *);
PETSC_EXTERN PetscErrorCode SphProbesDestroy(SphProbes *);
#endif
