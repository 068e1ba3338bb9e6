#ifndef SPHDEM_BODYSURFACE_H
#define SPHDEM_BODYSURFACE_H
/* The surface particles of a rigid body (paper section 2.2): points on the body's true surface at a
   spacing s, used both as the moving boundary particles of the fluid (s = dp / 2) and as the surface
   spheres of the multisphere DEM. The points are fixed in the body frame (origin at the centre of
   mass, body axes, as body.h); SphBodyToWorld places them.

   Schemes (all deterministic: the same points, in the same order, on every rank):
   - box: on each face the regular grid of the edges' ceil(L/s) intervals, edges and corners once, the
     face's fixed coordinate exactly +-size/2 (so a box resting on a face has its contact points
     exactly on that plane);
   - sphere: latitude rings at equal polar steps pi R / ceil(pi R / s), each ring with
     ceil(2 pi R sin(theta) / s) points at equal azimuth steps, odd rings turned by half a step; the
     poles (0, 0, +-R) are points;
   - cylinder (axis body z): each cap concentric rings at radial steps R / ceil(R / s) around a centre
     point, the side rings at axial steps L / ceil(L / s), the rim circles (z = +-L/2, r = R) once,
     shared by cap and side; every ring keeps its spacing <= s;
   - mesh: vertices, then every edge subdivided into ceil(len / s) intervals, then each triangle's
     interior in rows parallel to its longest edge (row and in-row steps <= s); points closer than
     0.3 s to an earlier one are dropped (shared vertices and edges, and the crowding at the sharp
     corners of thin triangles), so a point lies on its triangle to round-off.
   Spacing on the primitives is <= s between neighbours and at least about s / 2. */
#include <sphdem/body.h>

/* Body-frame offsets (relative to the centre of mass, body axes) of points on the true surface of
   body b at spacing about s. *n points, *xb allocated with PetscMalloc1(3 * n) (caller PetscFree).
   Errors if s is not positive or exceeds the body's smallest dimension (sphere: the diameter; box:
   the shortest edge; cylinder: the smaller of diameter and length; mesh: the smallest extent of its
   bounding box). Not collective. */
PETSC_EXTERN PetscErrorCode SphBodySurfaceSample(const SphBody *b, PetscReal s, PetscInt *n, PetscReal **xb);
/* Largest |xb| over the samples (bounding radius about the COM) */
PETSC_EXTERN PetscReal SphBodySurfaceBoundingRadius(PetscInt n, const PetscReal xb[]);
#endif
