#ifndef SPHDEM_STL_H
#define SPHDEM_STL_H
/* Closed triangle meshes from STL files, the shapes of rigid bodies (paper section 2.2).
   The file is read on rank 0 and broadcast, so every rank holds the same triangles. Triangles are
   stored flat: xyz[9 t + 3 k + d] is coordinate d of corner k of triangle t, corners in the file's
   order (counter-clockwise seen from outside for an outward normal; the stored facet normals are
   ignored, as most writers get them wrong or leave them zero). */
#include <petscsys.h>

/* Read an ASCII or binary STL file. Binary when the size is exactly 84 + 50 n for the triangle count
   n of the header (so a binary header that happens to begin with "solid" is still binary), else ASCII
   beginning with "solid". The mesh must be closed (SphMeshCheckClosed). Collective; any failure is an
   error on every rank of comm naming the file and the fault. *xyz is PetscMalloc'ed: PetscFree it. */
PETSC_EXTERN PetscErrorCode SphSTLRead(MPI_Comm, const char path[], PetscInt *ntri, PetscReal **xyz);

/* Write a mesh in the same layout, for tests and for checking a placed body (rank 0 of comm writes).
   binary: float32 little-endian STL; else ASCII with 17 significant digits (exact round trip). */
PETSC_EXTERN PetscErrorCode SphSTLWrite(MPI_Comm, const char path[], PetscBool binary, PetscInt ntri, const PetscReal xyz[]);

/* Whether a mesh is closed and consistently oriented: after merging corners with identical
   coordinates, every edge belongs to exactly two triangles that run along it in opposite directions,
   and no triangle has two equal corners. Not collective; on failure *closed is false and msg says why
   (the first fault found, with its coordinates). */
PETSC_EXTERN PetscErrorCode SphMeshCheckClosed(PetscInt ntri, const PetscReal xyz[], PetscBool *closed, char msg[], size_t len);
#endif
