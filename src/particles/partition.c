/* Domain decomposition of the uniform cell grid with METIS.

   The cell graph (26-neighbour adjacency) is small next to the particle data, so rank 0 gathers the
   per-cell particle counts, partitions serially with METIS_PartGraphKway and broadcasts the map.
   Vertex weight is 1 + particles in the cell: the work is proportional to particles, and the 1 keeps
   empty (air) cells cheap but not free, so METIS still has a defined problem on an empty grid.
   That single weight lets the air share distort the particle balance (measured on a 40x12x20 dam
   break, 30 particles per water cell: particle max/mean 1.15 on 2-3 ranks, 1.22 on 7), so when
   there are at least as many occupied cells as ranks a second balance constraint, the particle
   count alone, is added (METIS multi-constraint): both are then balanced to METIS' 3 %.
   METIS minimises the communication volume by default (-partition_objective volume), with each
   cell's size 1 + its load: a cell next to another part sends its particles there as ghosts, so the
   volume is the ghosts' work (and, for the particle load, their count), where the edge cut counts
   pairs of cells whatever they hold and cuts through water as readily as through air. Measured on
   benchmark T1 on 2 ranks: 14,834 ghosts against 26,886 with the edge cut (doc/performance.md).
   The new parts are relabelled against the previous map so that most particles keep their rank and
   a repartition migrates as little as possible. */
#include <sphdem/partition.h>
#include <sphdem/log.h>
#include <metis.h>
#include <stdint.h>
#include <stdlib.h>
#include <sphdem/options.h>

#define SPH_METIS_SEED 20240611 /* fixed seed: the same counts give the same map on every run */

const char *const SphPartitionObjectives[] = {"volume", "cut", "SphPartitionObjective", "SPH_PARTITION_", NULL};

PetscErrorCode SphPartitionSetFromOptions(SphPartition *part, MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscCheck(part, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "SphPartition pointer is NULL");
  part->imbalance_max  = 1.10;
  part->check_interval = 20;
  part->nrepartitions  = 0;
  part->measured       = PETSC_TRUE;
  part->objective      = SPH_PARTITION_VOLUME;
  PetscOptionsBegin(comm, NULL, "Domain decomposition options", NULL);
  PetscCall(PetscOptionsEnum("-partition_objective", "What METIS minimises: volume (the ghosts' load: each cell weighs 1 + its load once per other rank it borders) or cut (the pairs of neighbour cells on different ranks, whatever they hold)",
                             "SphPartitionSetFromOptions", SphPartitionObjectives, (PetscEnum)part->objective, (PetscEnum *)&part->objective, NULL));
  {
    const char *const loads[] = {"particles", "pairs"};
    PetscInt          l       = 1;
    PetscCall(PetscOptionsEList("-partition_load",
                                "Load the partition balances: pairs (the pairs the sweep measured per cell, with the particles' model work; the particle model before the first sweep and without water) or particles (fluid 4, boundary 1)",
                                "SphPartitionSetFromOptions", loads, 2, loads[l], &l, NULL));
    part->measured = l == 1 ? PETSC_TRUE : PETSC_FALSE;
  }
  PetscCall(SphOptionsReal("-partition_imbalance", "Repartition when max/mean particle load exceeds this (> 1)", "SphPartitionSetFromOptions", part->imbalance_max, &part->imbalance_max, NULL));
  PetscCall(SphOptionsInt("-partition_check_interval", "Steps between load imbalance checks (>= 1)", "SphPartitionSetFromOptions", part->check_interval, &part->check_interval, NULL));
  PetscOptionsEnd();
  /* Checked after PetscOptionsEnd() so that an error does not leave the options block open. */
  PetscCheck(part->imbalance_max > 1.0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-partition_imbalance %g is out of range: it must be > 1 (max/mean load, e.g. 1.10)", (double)part->imbalance_max);
  PetscCheck(part->check_interval >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-partition_check_interval %" PetscInt_FMT " is out of range: it must be >= 1 (steps)", part->check_interval);
  PetscFunctionReturn(0);
}

/* One (new part, old rank) candidate of the greedy relabelling. */
typedef struct {
  double w;
  int    p, r;
} OverlapPair;

/* Decreasing overlap; ties broken by indices so that the labels are reproducible on any qsort. */
static int CompareOverlap(const void *a, const void *b)
{
  const OverlapPair *x = (const OverlapPair *)a, *y = (const OverlapPair *)b;

  if (x->w > y->w) return -1;
  if (x->w < y->w) return 1;
  if (x->p != y->p) return x->p < y->p ? -1 : 1;
  if (x->r != y->r) return x->r < y->r ? -1 : 1;
  return 0;
}

/* Swap the labels of two parts while that keeps more overlap, O(size^2) per sweep. Every swap gains
   at least about one tie weight eps, so this ends; the sweep cap only bounds the cost. */
static void ImproveBySwaps(PetscMPIInt size, const double overlap[], double eps, PetscInt label[])
{
  for (PetscInt sweep = 0; sweep < 100; sweep++) {
    PetscBool swapped = PETSC_FALSE;

    for (int p = 0; p < size; p++) {
      for (int q = p + 1; q < size; q++) {
        const double gain = overlap[(size_t)p * size + label[q]] + overlap[(size_t)q * size + label[p]] - overlap[(size_t)p * size + label[p]] - overlap[(size_t)q * size + label[q]];

        if (gain > 0.5 * eps) {
          const PetscInt t = label[p];

          label[p] = label[q];
          label[q] = t;
          swapped  = PETSC_TRUE;
        }
      }
    }
    if (!swapped) break;
  }
}

/* Rank 0 only: build the CSR cell graph, call METIS, relabel against oldowner. Errors are raised on
   PETSC_COMM_SELF and returned to the caller, which broadcasts the status so no rank is left waiting. */
static PetscErrorCode PartitionOnRoot(PetscMPIInt size, SphPartitionObjective obj, const PetscInt ncell[3], PetscInt ncells, const PetscInt sum[], const PetscInt oldowner[], PetscInt owner[])
{
  const PetscInt nx = ncell[0], ny = ncell[1], nz = ncell[2];
  PetscInt64     nedge, wtot = 0;
  idx_t         *xadj, *adjncy, *vwgt, *vsize, *part;
  idx_t          nvtxs = (idx_t)ncells, ncon, nparts = (idx_t)size, objval = 0, e = 0;
  PetscInt       noccupied = 0, *npartcells;
  idx_t          options[METIS_NOPTIONS];
  int            status;

  PetscFunctionBeginUser;
  /* Directed edges of the 26-neighbour graph: pairs of cells at Chebyshev distance <= 1 are
     prod_d (3 n_d - 2), minus the n self pairs. Exact, so memory is just what the graph needs. */
  nedge = (3 * (PetscInt64)nx - 2) * (3 * (PetscInt64)ny - 2) * (3 * (PetscInt64)nz - 2) - (PetscInt64)ncells;
  PetscCheck(nedge <= (PetscInt64)INT32_MAX, PETSC_COMM_SELF, PETSC_ERR_SUP, "Cell graph has %" PetscInt64_FMT " edges, more than METIS 32-bit idx_t can index", nedge);
  for (PetscInt c = 0; c < ncells; c++) {
    PetscCheck(sum[c] >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Negative particle count %" PetscInt_FMT " in cell %" PetscInt_FMT, sum[c], c);
    wtot += 1 + (PetscInt64)sum[c];
    if (sum[c] > 0) noccupied++;
  }
  PetscCheck(wtot <= (PetscInt64)INT32_MAX, PETSC_COMM_SELF, PETSC_ERR_SUP, "Total vertex weight %" PetscInt64_FMT " overflows METIS 32-bit idx_t", wtot);
  if (oldowner) {
    for (PetscInt c = 0; c < ncells; c++) PetscCheck(oldowner[c] >= 0 && oldowner[c] < size, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "oldowner[%" PetscInt_FMT "] = %" PetscInt_FMT " is not a rank in [0, %d)", c, oldowner[c], size);
  }

  /* The particle-only constraint is used only where it can be met: with fewer occupied cells than
     ranks it cannot, and METIS then sacrifices the first constraint too (an empty grid would even
     give it a zero-total constraint). */
  ncon = noccupied >= size ? 2 : 1;
  PetscCall(PetscMalloc5(ncells + 1, &xadj, nedge > 0 ? nedge : 1, &adjncy, (size_t)ncon * ncells, &vwgt, ncells, &vsize, ncells, &part));
  xadj[0] = 0;
  for (PetscInt k = 0; k < nz; k++) {
    for (PetscInt j = 0; j < ny; j++) {
      for (PetscInt i = 0; i < nx; i++) {
        const PetscInt c = (k * ny + j) * nx + i;

        for (PetscInt dk = -1; dk <= 1; dk++) {
          if (k + dk < 0 || k + dk >= nz) continue;
          for (PetscInt dj = -1; dj <= 1; dj++) {
            if (j + dj < 0 || j + dj >= ny) continue;
            for (PetscInt di = -1; di <= 1; di++) {
              if (i + di < 0 || i + di >= nx) continue;
              if (!di && !dj && !dk) continue; /* METIS wants no self edges */
              adjncy[e++] = (idx_t)(((k + dk) * ny + (j + dj)) * nx + (i + di));
            }
          }
        }
        xadj[c + 1]    = e;
        vwgt[ncon * c] = (idx_t)(1 + sum[c]);
        vsize[c]       = (idx_t)(1 + sum[c]);
        if (ncon == 2) vwgt[2 * c + 1] = (idx_t)sum[c];
      }
    }
  }
  PetscCheck((PetscInt64)e == nedge, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Cell graph has %" PetscInt64_FMT " edges, expected %" PetscInt64_FMT, (PetscInt64)e, nedge);

  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED]      = SPH_METIS_SEED;
  options[METIS_OPTION_NUMBERING] = 0;
  /* METIS_OPTION_CONTIG stays off: contiguous parts fail on disconnected graphs. */
  options[METIS_OPTION_OBJTYPE] = obj == SPH_PARTITION_VOLUME ? METIS_OBJTYPE_VOL : METIS_OBJTYPE_CUT;
  status                        = METIS_PartGraphKway(&nvtxs, &ncon, xadj, adjncy, vwgt, obj == SPH_PARTITION_VOLUME ? vsize : NULL, NULL, &nparts, NULL, NULL, options, &objval, part);
  PetscCheck(status == METIS_OK, PETSC_COMM_SELF, PETSC_ERR_LIB, "METIS_PartGraphKway failed (status %d: %s) on %" PetscInt_FMT " cells, %d parts", status,
             status == METIS_ERROR_INPUT ? "input error" : (status == METIS_ERROR_MEMORY ? "out of memory" : "error"), ncells, size);
  for (PetscInt c = 0; c < ncells; c++) PetscCheck(part[c] >= 0 && part[c] < nparts, PETSC_COMM_SELF, PETSC_ERR_LIB, "METIS returned part %d for cell %" PetscInt_FMT, (int)part[c], c);

  /* METIS may leave parts empty on degenerate inputs (a few heavy cells, ncells close to size).
     Give each empty part the lightest cell of the part with the most cells, so that every rank
     owns at least one cell (possible since ncells >= size: a part with >= 2 cells then exists). */
  PetscCall(PetscCalloc1(size, &npartcells));
  for (PetscInt c = 0; c < ncells; c++) npartcells[part[c]]++;
  for (PetscMPIInt p = 0; p < size; p++) {
    PetscInt q = 0, best = -1;

    if (npartcells[p]) continue;
    for (PetscMPIInt r = 1; r < size; r++)
      if (npartcells[r] > npartcells[q]) q = r;
    PetscCheck(npartcells[q] >= 2, PETSC_COMM_SELF, PETSC_ERR_PLIB, "No part has a cell to spare for empty part %d", p);
    for (PetscInt c = 0; c < ncells; c++)
      if (part[c] == q && (best < 0 || sum[c] < sum[best])) best = c;
    part[best] = (idx_t)p;
    npartcells[q]--;
    npartcells[p]++;
  }
  PetscCall(PetscFree(npartcells));

  if (oldowner) {
    /* Overlap matrix new part x old rank, weighted by particles. Each cell also adds 1/(ncells+1):
       all such terms together stay below one particle, so they only break ties (and decide the labels
       of an empty grid by shared cells) without ever outweighing a particle. */
    const double eps = 1.0 / ((double)ncells + 1.0);
    double      *overlap;
    OverlapPair *pairs;
    PetscInt    *label;
    PetscBool   *taken;
    PetscInt     nassigned = 0;

    PetscCall(PetscCalloc1((size_t)size * size, &overlap));
    PetscCall(PetscMalloc1((size_t)size * size, &pairs));
    PetscCall(PetscMalloc2(size, &label, size, &taken));
    for (PetscInt c = 0; c < ncells; c++) overlap[(size_t)part[c] * size + oldowner[c]] += (double)sum[c] + eps;
    for (int p = 0; p < size; p++) {
      for (int r = 0; r < size; r++) {
        pairs[(size_t)p * size + r].w = overlap[(size_t)p * size + r];
        pairs[(size_t)p * size + r].p = p;
        pairs[(size_t)p * size + r].r = r;
      }
    }
    qsort(pairs, (size_t)size * size, sizeof(OverlapPair), CompareOverlap);
    /* Greedy matching: the heaviest (part, rank) pair whose part and rank are both still free wins.
       Every pair is visited, so all parts get a distinct rank: a permutation of 0..size-1. */
    for (int p = 0; p < size; p++) {
      label[p] = -1;
      taken[p] = PETSC_FALSE;
    }
    for (size_t q = 0; q < (size_t)size * size && nassigned < size; q++) {
      if (label[pairs[q].p] >= 0 || taken[pairs[q].r]) continue;
      label[pairs[q].p] = pairs[q].r;
      taken[pairs[q].r] = PETSC_TRUE;
      nassigned++;
    }
    PetscCheck(nassigned == size, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Relabelling assigned %" PetscInt_FMT " of %d ranks", nassigned, size);
    /* Greedy alone can do worse than keeping METIS' labels: one heavy pair can take the rank two
       others needed (measured: 40.8 % kept after the water moved on 3 ranks, against 48.8 % for the
       best permutation). Pairwise label swaps repair such cases; and if METIS' own labels still keep
       more, start from those instead, so relabelling never migrates more than not relabelling. */
    ImproveBySwaps(size, overlap, eps, label);
    {
      double kept = 0, keptid = 0;

      for (int p = 0; p < size; p++) {
        kept += overlap[(size_t)p * size + label[p]];
        keptid += overlap[(size_t)p * size + p];
      }
      if (keptid > kept + 0.5 * eps) {
        for (int p = 0; p < size; p++) label[p] = p;
        ImproveBySwaps(size, overlap, eps, label);
      }
    }
    for (PetscInt c = 0; c < ncells; c++) owner[c] = label[part[c]];
    PetscCall(PetscFree2(label, taken));
    PetscCall(PetscFree(pairs));
    PetscCall(PetscFree(overlap));
  } else {
    for (PetscInt c = 0; c < ncells; c++) owner[c] = (PetscInt)part[c];
  }
  PetscCall(PetscFree5(xadj, adjncy, vwgt, vsize, part));
  PetscFunctionReturn(0);
}

PetscErrorCode SphPartitionCells(MPI_Comm comm, SphPartitionObjective obj, const PetscInt ncell[3], const PetscInt count[], const PetscInt oldowner[], PetscInt owner[])
{
  PetscMPIInt rank, size;
  PetscInt64  n64;
  PetscInt    ncells, *sum = NULL;
  int         status = 0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCheck(ncell, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "ncell is NULL");
  /* Argument checks depend only on arguments every rank shares, so they fail on every rank alike
     before any communication. */
  PetscCheck(ncell[0] >= 1 && ncell[1] >= 1 && ncell[2] >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "Cell grid %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " must have at least one cell per direction", ncell[0], ncell[1], ncell[2]);
  n64 = (PetscInt64)ncell[0] * (PetscInt64)ncell[1] * (PetscInt64)ncell[2];
  PetscCheck(n64 <= (PetscInt64)PETSC_MAX_INT, comm, PETSC_ERR_SUP, "Cell grid of %" PetscInt64_FMT " cells overflows PetscInt", n64);
  ncells = (PetscInt)n64;
  PetscCheck(ncells >= size, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Cell grid %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " (%" PetscInt_FMT " cells) is too coarse for %d ranks: every rank needs at least one cell; use smaller cells or fewer ranks", ncell[0], ncell[1], ncell[2], ncells,
             size);
  PetscCheck(count && owner, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "count and owner must not be NULL");

  PetscCall(PetscLogEventBegin(SPH_Partition, 0, 0, 0, 0));
  if (size == 1) {
    /* Nothing to balance, and METIS_PartGraphKway crashes with nparts = 1. */
    for (PetscInt c = 0; c < ncells; c++) owner[c] = 0;
  } else {
    if (rank == 0) PetscCall(PetscMalloc1(ncells, &sum));
    PetscCallMPI(MPI_Reduce(count, sum, ncells, MPIU_INT, MPI_SUM, 0, comm));
    /* Not PetscCall: a failure on rank 0 must still reach the broadcast below, or the other ranks
       would wait forever for a map that never comes. */
    if (rank == 0) status = (int)PartitionOnRoot(size, obj, ncell, ncells, sum, oldowner, owner);
    PetscCallMPI(MPI_Bcast(&status, 1, MPI_INT, 0, comm));
    if (!status) PetscCallMPI(MPI_Bcast(owner, ncells, MPIU_INT, 0, comm));
    PetscCall(PetscFree(sum));
  }
  PetscCall(PetscLogEventEnd(SPH_Partition, 0, 0, 0, 0));
  PetscCheck(!status, comm, PETSC_ERR_LIB, "Partition of the %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " cell grid failed on rank 0 (PETSc error %d, reported there)", ncell[0], ncell[1], ncell[2], status);
  PetscFunctionReturn(0);
}

PetscErrorCode SphPartitionImbalance(MPI_Comm comm, PetscInt nlocal, PetscReal *imbalance)
{
  PetscMPIInt size;
  PetscInt64  loc = (PetscInt64)nlocal, tot, max;

  PetscFunctionBeginUser;
  PetscCheck(imbalance, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "imbalance pointer is NULL");
  PetscCallMPI(MPI_Comm_size(comm, &size));
  /* 64-bit sums: the total over many ranks can exceed a 32-bit PetscInt. */
  PetscCallMPI(MPI_Allreduce(&loc, &tot, 1, MPIU_INT64, MPI_SUM, comm));
  PetscCallMPI(MPI_Allreduce(&loc, &max, 1, MPIU_INT64, MPI_MAX, comm));
  *imbalance = tot > 0 ? (PetscReal)max * (PetscReal)size / (PetscReal)tot : 1.0;
  PetscFunctionReturn(0);
}
