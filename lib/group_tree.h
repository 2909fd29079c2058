/* An octree over groups of particles (swimmers or clusters of swimmers),
 * the spatial index of the far fields between groups (lib/fcm_far.c,
 * lib/mag_far.c). Leaves hold one group (several only when their
 * centroids coincide), so a node that holds a target particle's own group
 * holds the target itself, and a multipole acceptance test rho < theta D
 * with theta < 1 never accepts it. Internal; never installed. */
#ifndef MS_GROUP_TREE_H
#define MS_GROUP_TREE_H

#include "internal.h"

#include <stddef.h>

typedef struct ms__gtree_node {
  double c[3];      /* centre: the midpoint of its particles' bounding box */
  double rho;       /* every particle centre of the node lies within rho of c */
  double wmax;      /* largest radius of its particles */
  size_t g0, g1;    /* its groups: order[g0 .. g1) */
  size_t p0, p1;    /* its particles: perm[p0 .. p1) */
  size_t child0;    /* children child0 .. child0 + nchild - 1 */
  int nchild;       /* 0 for a leaf */
} ms__gtree_node;

typedef struct ms__gtree {
  size_t n, ngmax;       /* capacities: particles, groups */
  size_t ng, nnodes;     /* of the last build */
  ms__gtree_node *node;  /* 2 ngmax; node 0 is the root */
  size_t *order;         /* ngmax: groups in leaf order */
  size_t *gstart;        /* ngmax + 1: group order[k]'s particles are perm[gstart[k] .. gstart[k+1]) */
  size_t *perm;          /* n: particle indices, group after group in leaf order */
  size_t *gpos;          /* ngmax: the place k of group g in order */
  double *gc;            /* 3 ngmax: group centroids */
  size_t *count;         /* ngmax + 1: scratch */
} ms__gtree;

/* Workspace for n particles in at most ngmax groups. */
ms_status ms__gtree_create(size_t n, size_t ngmax, ms__gtree **out);
void ms__gtree_destroy(ms__gtree *t);

/* Builds the tree of n particles at pos whose groups are group[i] in
 * [0, ng), ng <= ngmax, every group non-empty (MS_ERR_INVALID otherwise).
 * Does not allocate. */
ms_status ms__gtree_build(ms__gtree *t, const double *pos, const double *radius, const int *group,
                          size_t ng);

#endif
