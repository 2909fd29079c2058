/* Octree over groups of particles (see group_tree.h). */
#include "group_tree.h"

#include <stdlib.h>
#include <string.h>

void ms__gtree_destroy(ms__gtree *t) {
  if (!t) return;
  free(t->node);
  free(t->order);
  free(t->gstart);
  free(t->perm);
  free(t->gpos);
  free(t->gc);
  free(t->count);
  free(t);
}

ms_status ms__gtree_create(size_t n, size_t ngmax, ms__gtree **out) {
  *out = NULL;
  if (n == 0 || ngmax == 0) return MS_ERR_INVALID;
  ms__gtree *t = calloc(1, sizeof *t);
  if (!t) return MS_ERR_NOMEM;
  t->n = n;
  t->ngmax = ngmax;
  t->node = malloc(2 * ngmax * sizeof *t->node);
  t->order = malloc(ngmax * sizeof *t->order);
  t->gstart = malloc((ngmax + 1) * sizeof *t->gstart);
  t->perm = malloc(n * sizeof *t->perm);
  t->gpos = malloc(ngmax * sizeof *t->gpos);
  t->gc = malloc(3 * ngmax * sizeof *t->gc);
  t->count = malloc((ngmax + 1) * sizeof *t->count);
  if (!t->node || !t->order || !t->gstart || !t->perm || !t->gpos || !t->gc || !t->count) {
    ms__gtree_destroy(t);
    return MS_ERR_NOMEM;
  }
  *out = t;
  return MS_OK;
}

/* Splits order[lo, hi) into the octants of the box centre m; returns the
 * octant boundaries in b[0..8]. */
static void partition(ms__gtree *t, size_t lo, size_t hi, const double m[3], size_t b[9]) {
  size_t cnt[8] = {0};
  size_t *tmp = t->gpos; /* free during the build */
  for (size_t k = lo; k < hi; k++) {
    const double *c = t->gc + 3 * t->order[k];
    int o = (c[0] > m[0]) | ((c[1] > m[1]) << 1) | ((c[2] > m[2]) << 2);
    cnt[o]++;
  }
  b[0] = lo;
  for (int o = 0; o < 8; o++) b[o + 1] = b[o] + cnt[o];
  size_t fill[8];
  memcpy(fill, b, sizeof fill);
  for (size_t k = lo; k < hi; k++) {
    const double *c = t->gc + 3 * t->order[k];
    int o = (c[0] > m[0]) | ((c[1] > m[1]) << 1) | ((c[2] > m[2]) << 2);
    tmp[fill[o]++] = t->order[k];
  }
  memcpy(t->order + lo, tmp + lo, (hi - lo) * sizeof *t->order);
}

/* Fills node idx with the groups order[lo, hi) inside the cube of centre m
 * and half side h (children allocated consecutively after t->nnodes). */
static void build_node(ms__gtree *t, size_t idx, size_t lo, size_t hi, double m[3], double h,
                       double hmin) {
  ms__gtree_node *nd = &t->node[idx];
  nd->g0 = lo;
  nd->g1 = hi;
  nd->nchild = 0;
  nd->child0 = 0;
  if (hi - lo <= 1) return;
  size_t b[9];
  for (;;) {
    if (h < hmin) return; /* coinciding centroids: one leaf */
    partition(t, lo, hi, m, b);
    int k = 0, last = 0;
    for (int o = 0; o < 8; o++)
      if (b[o + 1] > b[o]) {
        k++;
        last = o;
      }
    if (k > 1) break;
    /* all in one octant: shrink the box, no node */
    h *= 0.5;
    for (int d = 0; d < 3; d++) m[d] += ((last >> d) & 1) ? h : -h;
  }
  size_t c0 = t->nnodes;
  int k = 0;
  for (int o = 0; o < 8; o++) k += b[o + 1] > b[o];
  t->nnodes += (size_t)k;
  nd->child0 = c0;
  nd->nchild = k;
  int j = 0;
  for (int o = 0; o < 8; o++) {
    if (b[o + 1] == b[o]) continue;
    double hc = 0.5 * h, mc[3];
    for (int d = 0; d < 3; d++) mc[d] = m[d] + (((o >> d) & 1) ? hc : -hc);
    build_node(t, c0 + (size_t)j, b[o], b[o + 1], mc, hc, hmin);
    j++;
  }
}

ms_status ms__gtree_build(ms__gtree *t, const double *pos, const double *radius, const int *group,
                          size_t ng) {
  if (ng == 0 || ng > t->ngmax) return MS_ERR_INVALID;
  const size_t n = t->n;
  /* particles by group (counting sort), and the group centroids */
  memset(t->count, 0, (ng + 1) * sizeof *t->count);
  memset(t->gc, 0, 3 * ng * sizeof *t->gc);
  for (size_t i = 0; i < n; i++) {
    if (group[i] < 0 || (size_t)group[i] >= ng) return MS_ERR_INVALID;
    size_t g = (size_t)group[i];
    t->count[g + 1]++;
    for (int d = 0; d < 3; d++) t->gc[3 * g + d] += pos[3 * i + d];
  }
  for (size_t g = 0; g < ng; g++) {
    if (t->count[g + 1] == 0) return MS_ERR_INVALID;
    for (int d = 0; d < 3; d++) t->gc[3 * g + d] /= (double)t->count[g + 1];
  }
  /* the root cube */
  double lo[3], hi[3];
  for (int d = 0; d < 3; d++) lo[d] = hi[d] = t->gc[d];
  for (size_t g = 0; g < ng; g++)
    for (int d = 0; d < 3; d++) {
      double v = t->gc[3 * g + d];
      if (v < lo[d]) lo[d] = v;
      if (v > hi[d]) hi[d] = v;
    }
  double m[3], h = 0.0;
  for (int d = 0; d < 3; d++) {
    m[d] = 0.5 * (lo[d] + hi[d]);
    if (0.5 * (hi[d] - lo[d]) > h) h = 0.5 * (hi[d] - lo[d]);
  }
  /* centroids closer than 1e-12 of the scene are one place */
  double hmin = 1e-12 * (h > 0 ? h : 1.0);
  h = h > 0 ? h * (1 + 1e-12) : 1.0;
  for (size_t g = 0; g < ng; g++) t->order[g] = g;
  t->ng = ng;
  t->nnodes = 1;
  build_node(t, 0, 0, ng, m, h, hmin);
  /* particles in leaf order of their groups */
  for (size_t k = 0; k < ng; k++) t->gpos[t->order[k]] = k;
  t->gstart[0] = 0;
  for (size_t k = 0; k < ng; k++) t->gstart[k + 1] = t->gstart[k] + t->count[t->order[k] + 1];
  /* count[] becomes the fill pointer of each group */
  for (size_t g = 0; g < ng; g++) t->count[g] = t->gstart[t->gpos[g]];
  for (size_t i = 0; i < n; i++) t->perm[t->count[group[i]]++] = i;
  /* each node's particles, centre, radius and largest particle */
  for (size_t k = 0; k < t->nnodes; k++) {
    ms__gtree_node *nd = &t->node[k];
    nd->p0 = t->gstart[nd->g0];
    nd->p1 = t->gstart[nd->g1];
    double bl[3], bh[3];
    for (int d = 0; d < 3; d++) bl[d] = bh[d] = pos[3 * t->perm[nd->p0] + d];
    nd->wmax = 0.0;
    for (size_t q = nd->p0; q < nd->p1; q++) {
      size_t i = t->perm[q];
      for (int d = 0; d < 3; d++) {
        if (pos[3 * i + d] < bl[d]) bl[d] = pos[3 * i + d];
        if (pos[3 * i + d] > bh[d]) bh[d] = pos[3 * i + d];
      }
      if (radius[i] > nd->wmax) nd->wmax = radius[i];
    }
    double r2 = 0.0;
    for (int d = 0; d < 3; d++) nd->c[d] = 0.5 * (bl[d] + bh[d]);
    for (size_t q = nd->p0; q < nd->p1; q++) {
      const double *y = pos + 3 * t->perm[q];
      double e[3] = {y[0] - nd->c[0], y[1] - nd->c[1], y[2] - nd->c[2]};
      double v = ms__dot3(e, e);
      if (v > r2) r2 = v;
    }
    nd->rho = sqrt(r2);
  }
  return MS_OK;
}
