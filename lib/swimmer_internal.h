/* The swimmer's layout, shared with the units that build scenes from it. */
#ifndef MS_SWIMMER_INTERNAL_H
#define MS_SWIMMER_INTERNAL_H

#include "internal.h"

#include <magswim/swimmer.h>

struct ms_swimmer {
  ms_swimmer_params p;
  size_t np;    /* N + 1 */
  double *pos;  /* 3 np */
  double *axes; /* 9 np */
  char msg[MS_MSG_LEN]; /* the last failure, ms_swimmer_last_error() */
};

/* Radius of particle i of a swimmer (beads a, the last one R). */
static inline double ms__swimmer_radius(const ms_swimmer *s, size_t i) {
  return i + 1 == s->np ? s->p.sphere_radius : s->p.bead_radius;
}

/* First pair (i < j) of particles of the flat arrays that touch or overlap,
 * among those with index in [lo, hi) against all others in [0, n); returns
 * 0 if none. Brute force: O(n (hi - lo)). */
int ms__find_overlap(size_t n, const double *pos, const double *radius, size_t lo, size_t hi,
                     size_t *pi, size_t *pj);

#endif
