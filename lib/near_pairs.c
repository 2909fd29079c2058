/* Near pairs by a cell list, clusters by union-find (see near_pairs.h). */
#include "near_pairs.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct cell_key {
  int64_t c[3];
  size_t i;
} cell_key;

struct ms__near {
  size_t n, nswim;
  cell_key *key; /* n, sorted by cell */
  size_t *parent; /* nswim: union-find */
  size_t candidates;
};

void ms__near_destroy(ms__near *nr) {
  if (!nr) return;
  free(nr->key);
  free(nr->parent);
  free(nr);
}

ms_status ms__near_create(size_t n, size_t nswim, ms__near **out) {
  *out = NULL;
  if (n == 0 || nswim == 0) return MS_ERR_INVALID;
  ms__near *nr = calloc(1, sizeof *nr);
  if (!nr) return MS_ERR_NOMEM;
  nr->n = n;
  nr->nswim = nswim;
  nr->key = malloc(n * sizeof *nr->key);
  nr->parent = malloc(nswim * sizeof *nr->parent);
  if (!nr->key || !nr->parent) {
    ms__near_destroy(nr);
    return MS_ERR_NOMEM;
  }
  *out = nr;
  return MS_OK;
}

size_t ms__near_last_candidates(const ms__near *nr) { return nr->candidates; }

static int cell_cmp(const int64_t a[3], const int64_t b[3]);

static int key_cmp(const void *a, const void *b) {
  const cell_key *u = a, *v = b;
  int c = cell_cmp(u->c, v->c);
  if (c) return c;
  return u->i < v->i ? -1 : (u->i > v->i);
}

static int cell_cmp(const int64_t a[3], const int64_t b[3]) {
  for (int d = 0; d < 3; d++)
    if (a[d] != b[d]) return a[d] < b[d] ? -1 : 1;
  return 0;
}

/* The first entry of the sorted keys at or after cell c. */
static size_t lower_bound(const cell_key *k, size_t n, const int64_t c[3]) {
  size_t lo = 0, hi = n;
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2;
    if (cell_cmp(k[mid].c, c) < 0) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

static int same_cell(const cell_key *a, const int64_t c[3]) { return cell_cmp(a->c, c) == 0; }

ms_status ms__near_pairs(ms__near *nr, const double *pos, const double *radius, double reach,
                         ms__near_visit *visit, void *ctx) {
  const size_t n = nr->n;
  nr->candidates = 0;
  double lo[3], hi[3], rmax = 0.0;
  for (int d = 0; d < 3; d++) lo[d] = hi[d] = pos[d];
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) {
      double v = pos[3 * i + d];
      if (!isfinite(v)) return MS_ERR_NONFINITE;
      if (v < lo[d]) lo[d] = v;
      if (v > hi[d]) hi[d] = v;
    }
    if (radius[i] > rmax) rmax = radius[i];
  }
  /* cells of the largest reach: a pair within reach is in the same or a
   * neighbouring cell; at most 2^40 cells a side (the int64 keys) */
  double h = 2.0 * reach * rmax, ext = 0.0;
  for (int d = 0; d < 3; d++) ext = fmax(ext, hi[d] - lo[d]);
  if (!(h > ext / 1099511627776.0)) h = ext / 1099511627776.0;
  if (!(h > 0)) h = 1.0;
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) nr->key[i].c[d] = (int64_t)floor((pos[3 * i + d] - lo[d]) / h);
    nr->key[i].i = i;
  }
  qsort(nr->key, n, sizeof *nr->key, key_cmp);
  /* each cell against itself and its 13 forward neighbours */
  static const int off[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0},  {-1, -1, 1},
                                 {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1},  {1, 0, 1},
                                 {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};
  size_t a0 = 0;
  while (a0 < n) {
    size_t a1 = a0 + 1;
    while (a1 < n && same_cell(&nr->key[a1], nr->key[a0].c)) a1++;
    for (int o = -1; o < 13; o++) {
      size_t b0 = a0, b1 = a1;
      if (o >= 0) {
        int64_t c[3];
        for (int d = 0; d < 3; d++) c[d] = nr->key[a0].c[d] + off[o][d];
        b0 = lower_bound(nr->key, n, c);
        b1 = b0;
        while (b1 < n && same_cell(&nr->key[b1], c)) b1++;
        if (b0 == b1) continue;
      }
      for (size_t p = a0; p < a1; p++)
        for (size_t q = o < 0 ? p + 1 : b0; q < b1; q++) {
          size_t i = nr->key[p].i, j = nr->key[q].i;
          const double dx[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                                pos[3 * i + 2] - pos[3 * j + 2]};
          const double r = ms__norm3(dx), lim = reach * (radius[i] + radius[j]);
          nr->candidates++;
          if (r <= lim && visit(ctx, i < j ? i : j, i < j ? j : i, r)) return MS_OK;
        }
    }
    a0 = a1;
  }
  return MS_OK;
}

typedef struct contact_ctx {
  size_t i, j;
  int found;
} contact_ctx;

static int keep_first(void *c, size_t i, size_t j, double dist) {
  (void)dist;
  contact_ctx *k = c;
  if (!k->found || i < k->i || (i == k->i && j < k->j)) {
    k->i = i;
    k->j = j;
    k->found = 1;
  }
  return 0;
}

int ms__near_first_contact(ms__near *nr, const double *pos, const double *radius, size_t *pi,
                           size_t *pj) {
  contact_ctx k = {0, 0, 0};
  if (ms__near_pairs(nr, pos, radius, 1.0, keep_first, &k) != MS_OK) return 0;
  if (k.found) {
    *pi = k.i;
    *pj = k.j;
  }
  return k.found;
}

static size_t find(size_t *parent, size_t s) {
  size_t r = s;
  while (parent[r] != r) r = parent[r];
  while (parent[s] != r) { /* path compression */
    size_t up = parent[s];
    parent[s] = r;
    s = up;
  }
  return r;
}

typedef struct cluster_ctx {
  size_t *parent;
  const int *swimmer;
} cluster_ctx;

static int join(void *c, size_t i, size_t j, double dist) {
  (void)dist;
  cluster_ctx *k = c;
  size_t a = (size_t)k->swimmer[i], b = (size_t)k->swimmer[j];
  if (a == b) return 0;
  a = find(k->parent, a);
  b = find(k->parent, b);
  if (a != b) { /* the lower root wins: labels do not depend on the visit order */
    if (a < b) k->parent[b] = a;
    else k->parent[a] = b;
  }
  return 0;
}

ms_status ms__near_clusters(ms__near *nr, const double *pos, const double *radius,
                            const int *swimmer, double reach, int *label, size_t *nc) {
  for (size_t s = 0; s < nr->nswim; s++) nr->parent[s] = s;
  cluster_ctx k = {nr->parent, swimmer};
  ms_status st = ms__near_pairs(nr, pos, radius, reach, join, &k);
  if (st != MS_OK) return st;
  size_t count = 0;
  for (size_t s = 0; s < nr->nswim; s++) {
    size_t r = find(nr->parent, s);
    if (r == s) label[s] = (int)count++;
    else label[s] = label[r]; /* r < s: labelled already */
  }
  *nc = count;
  return MS_OK;
}
