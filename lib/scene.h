/* The flat particle view that the force units and the fluid solver work on.
 * A scene of S swimmers with N_s beads each has sum_s (N_s + 1) particles:
 * swimmer s contributes its beads 1..N_s then its tethered sphere, in that
 * order, so particle indices are contiguous per swimmer.
 *
 * Layout conventions, used everywhere:
 *   pos[3*i + k]        centre of particle i, component k
 *   axes[9*i + 3*r + k] body axis r (0: t, 1: p, 2: q) of particle i
 *   force/torque[3*i+k] as pos
 */
#ifndef MS_SCENE_H
#define MS_SCENE_H

#include <stddef.h>

/* One elastic link (eqs. 6-11) from particle i (bead n-1, frame t0,p0,q0 at
 * s = 0) to particle j (bead n, or the tethered sphere, at s = l). */
typedef struct ms__link {
  size_t i, j;
  double length; /* l */
  double kappa;  /* bending modulus of the link */
  double twist;  /* twist modulus C */
} ms__link;

typedef struct ms__scene {
  size_t np;       /* particles */
  size_t nlinks;   /* links */
  size_t nswim;    /* swimmers */
  double *radius;  /* np */
  double *chi;     /* np: magnetic susceptibility, 0 for the tethered sphere */
  int *group;      /* np: index of the swimmer the particle belongs to */
  size_t *first;   /* nswim + 1: particles of swimmer s are first[s] .. first[s+1]-1 */
  ms__link *links; /* nlinks */
} ms__scene;

#endif
