/* Near pairs of particles by a cell list, and the clusters of swimmers
 * they join (union-find): the contact check and the automatic grouping of
 * close swimmers of the many-swimmer path (docs/swarm.md#clusters), in
 * O(n log n) for scenes of bounded density (O(n^2) only when every
 * particle is near every other). Internal; never installed. */
#ifndef MS_NEAR_PAIRS_H
#define MS_NEAR_PAIRS_H

#include "internal.h"

#include <stddef.h>

typedef struct ms__near ms__near;

/* Workspace for n particles of nswim swimmers. */
ms_status ms__near_create(size_t n, size_t nswim, ms__near **out);
void ms__near_destroy(ms__near *nr);

/* Visits every pair i < j with |x_i - x_j| <= reach (r_i + r_j), reach >= 1
 * (1: touching), in a fixed order (cell by cell); a nonzero return stops
 * the visit. MS_ERR_NONFINITE for a non-finite position. Does not
 * allocate. */
typedef int ms__near_visit(void *ctx, size_t i, size_t j, double dist);
ms_status ms__near_pairs(ms__near *nr, const double *pos, const double *radius, double reach,
                         ms__near_visit *visit, void *ctx);

/* Candidate pairs whose distance the last visit computed (the cost). */
size_t ms__near_last_candidates(const ms__near *nr);

/* The touching pair (|x_i - x_j| <= r_i + r_j) with the smallest i, then
 * j, as ms__find_overlap finds it; returns 0 if none. */
int ms__near_first_contact(ms__near *nr, const double *pos, const double *radius, size_t *pi,
                           size_t *pj);

/* Clusters: swimmers joined by chains of particle pairs of different
 * swimmers within reach (r_i + r_j); swimmer[i] is particle i's swimmer in
 * [0, nswim). label[s] (nswim) in [0, nc), clusters numbered in the order
 * of their lowest swimmer. */
ms_status ms__near_clusters(ms__near *nr, const double *pos, const double *radius,
                            const int *swimmer, double reach, int *label, size_t *nc);

#endif
