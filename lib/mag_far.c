/* The magnetic field between groups of particles by a tree of multipoles
 * (see mag_far.h). */
#include "mag_far.h"

#include "harmonic.h"

#include <stdlib.h>
#include <string.h>

#define STACK_MAX 512 /* as in fcm_far.c: 7 pending siblings a level, 64 levels */

struct ms__mag_far {
  size_t n, ngmax;
  int order;
  double theta;
  double *mom; /* 2 ngmax nodes x nm */
  double *src; /* the magnetic particles in tree order: position, moment (6 each) */
  size_t *gm;  /* ngmax + 1: group place k's magnetic particles are src[gm[k] .. gm[k+1]) */
  ms__harm_plan plan;
  size_t nmul, npair;
  int cheaper;        /* ms__mag_far_set_cheaper */
  double pairs_per_m; /* a multipole evaluation's cost in direct pairs */
};

/* The cost of one (target, node) multipole evaluation in dipole pairs, by
 * operation counts: the derivatives' recurrence (about 14 flops each), the
 * pairing (4 flops per moment and local coefficient) and the assembly
 * (about 50), against about 90 flops for a dipole's field and gradient.
 * Fixed numbers, so that the choice depends on the scene only. */
static double multipole_cost(const ms__harm_plan *pl) {
  return (14.0 * (double)pl->nt + 4.0 * (double)(pl->nm * pl->nl) + 50.0) / 90.0;
}

void ms__mag_far_set_cheaper(ms__mag_far *m, int on) { m->cheaper = on != 0; }

void ms__mag_far_destroy(ms__mag_far *m) {
  if (!m) return;
  free(m->mom);
  free(m->src);
  free(m->gm);
  free(m);
}

ms_status ms__mag_far_create(size_t n, size_t ngmax, int order, double theta, ms__mag_far **out,
                             char *msg) {
  *out = NULL;
  if (n == 0 || ngmax == 0 || ngmax > n)
    return ms__fail(msg, MS_ERR_INVALID, "magnetic far field: %zu particles in up to %zu groups",
                    n, ngmax);
  if (order < 0 || order > MS__HARM_PMAX)
    return ms__fail(msg, MS_ERR_INVALID, "magnetic far field: order %d not in [0, %d]", order,
                    MS__HARM_PMAX);
  if (!(theta >= 0 && theta < 1))
    return ms__fail(msg, MS_ERR_INVALID, "magnetic far field: theta = %g not in [0, 1)", theta);
  ms__mag_far *m = calloc(1, sizeof *m);
  if (!m) return ms__fail(msg, MS_ERR_NOMEM, "magnetic far field: out of memory");
  m->n = n;
  m->ngmax = ngmax;
  m->order = order;
  m->theta = theta;
  ms__harm_plan_init(&m->plan, order, 2);
  m->pairs_per_m = multipole_cost(&m->plan);
  m->mom = malloc(2 * ngmax * m->plan.nm * sizeof *m->mom);
  m->src = malloc(6 * n * sizeof *m->src);
  m->gm = malloc((ngmax + 1) * sizeof *m->gm);
  if (!m->mom || !m->src || !m->gm) {
    ms__mag_far_destroy(m);
    return ms__fail(msg, MS_ERR_NOMEM, "magnetic far field: out of memory for %zu particles", n);
  }
  *out = m;
  return MS_OK;
}

void ms__mag_far_last_counts(const ms__mag_far *m, size_t *multipoles, size_t *pairs) {
  if (multipoles) *multipoles = m->nmul;
  if (pairs) *pairs = m->npair;
}

/* H and d_c H_b of the dipoles src[q0 .. q1) (position, moment) on a point
 * x (closed form of eq. 4's T_ij m_j and its gradient), added to h and g. */
static void add_dipoles(const double x[3], const double *src, size_t q0, size_t q1, double h[3],
                        double g[9]) {
  double h0 = 0, h1 = 0, h2 = 0, g00 = 0, g01 = 0, g02 = 0, g11 = 0, g12 = 0, g22 = 0;
  const double c4 = 1.0 / (4.0 * M_PI);
  for (size_t q = q0; q < q1; q++) {
    const double *y = src + 6 * q, *mj = y + 3;
    const double r0 = x[0] - y[0], r1 = x[1] - y[1], r2 = x[2] - y[2];
    const double rr = r0 * r0 + r1 * r1 + r2 * r2, ir2 = 1.0 / rr, ir3 = ir2 * sqrt(ir2) * c4;
    const double mr = mj[0] * r0 + mj[1] * r1 + mj[2] * r2, a = 3.0 * ir3 * ir2, b = 5.0 * mr * ir2;
    h0 += a * mr * r0 - mj[0] * ir3;
    h1 += a * mr * r1 - mj[1] * ir3;
    h2 += a * mr * r2 - mj[2] * ir3;
    /* d_c H_b = 3/r^5 (m_c r_b + m_b r_c + delta_bc m.r - 5 m.r r_b r_c / r^2): symmetric */
    g00 += a * (2.0 * mj[0] * r0 + mr - b * r0 * r0);
    g11 += a * (2.0 * mj[1] * r1 + mr - b * r1 * r1);
    g22 += a * (2.0 * mj[2] * r2 + mr - b * r2 * r2);
    g01 += a * (mj[0] * r1 + mj[1] * r0 - b * r0 * r1);
    g02 += a * (mj[0] * r2 + mj[2] * r0 - b * r0 * r2);
    g12 += a * (mj[1] * r2 + mj[2] * r1 - b * r1 * r2);
  }
  h[0] += h0;
  h[1] += h1;
  h[2] += h2;
  g[0] += g00;
  g[4] += g11;
  g[8] += g22;
  g[1] += g01;
  g[3] += g01;
  g[2] += g02;
  g[6] += g02;
  g[5] += g12;
  g[7] += g12;
}

ms_status ms__mag_far_eval(ms__mag_far *m, const ms__gtree *t, const double *pos,
                           const int *group, const double *moment, double *H, double *G,
                           char *msg) {
  if (!t || !pos || !group || !moment || !H || !G)
    return ms__fail(msg, MS_ERR_NULL, "magnetic far field: a required array is NULL");
  if (t->n != m->n || t->ng > m->ngmax)
    return ms__fail(msg, MS_ERR_SIZE,
                    "magnetic far field: a tree of %zu particles in %zu groups, not %zu in <= %zu",
                    t->n, t->ng, m->n, m->ngmax);
  const size_t nm = m->plan.nm, nn = t->nnodes, n = m->n;
  const int p = m->order;
  if (m->theta > 0) {
    MS__OMP(parallel for schedule(dynamic, 4) if(nn >= 64))
    for (size_t k = 0; k < nn; k++) {
      const ms__gtree_node *nd = &t->node[k];
      double *M = m->mom + nm * k;
      /* never used: a node cheaper by pairs, or the root of several groups
       * (it holds every target) */
      if ((m->cheaper && (double)(nd->p1 - nd->p0) <= m->pairs_per_m) || (k == 0 && t->ng > 1))
        continue;
      memset(M, 0, nm * sizeof(double));
      for (size_t q = nd->p0; q < nd->p1; q++) {
        const size_t i = t->perm[q];
        const double *mi = moment + 3 * i;
        if (mi[0] == 0.0 && mi[1] == 0.0 && mi[2] == 0.0) continue;
        const double d[3] = {pos[3 * i] - nd->c[0], pos[3 * i + 1] - nd->c[1],
                             pos[3 * i + 2] - nd->c[2]};
        const double dip[3] = {mi[0] / (4.0 * M_PI), mi[1] / (4.0 * M_PI), mi[2] / (4.0 * M_PI)};
        ms__harm_add_dipole(p, d, dip, M);
      }
    }
  }
  /* the magnetic particles in tree order, so that the pair sums read
   * them in a row and skip the others */
  size_t ns = 0;
  for (size_t k = 0; k < t->ng; k++) {
    m->gm[k] = ns;
    for (size_t q = t->gstart[k]; q < t->gstart[k + 1]; q++) {
      const size_t j = t->perm[q];
      const double *mj = moment + 3 * j;
      if (mj[0] == 0.0 && mj[1] == 0.0 && mj[2] == 0.0) continue;
      for (int e = 0; e < 3; e++) {
        m->src[6 * ns + e] = pos[3 * j + e];
        m->src[6 * ns + 3 + e] = mj[e];
      }
      ns++;
    }
  }
  m->gm[t->ng] = ns;
  size_t nmul = 0, npair = 0;
  const double th = m->theta;
  MS__OMP(parallel for schedule(dynamic, 16) reduction(+ : nmul, npair) if(n >= 256))
  for (size_t i = 0; i < n; i++) {
    const double *x = pos + 3 * i;
    const size_t gi = (size_t)group[i];
    double h[3] = {0, 0, 0}, g[9] = {0}, L[20], tt[ms__harm_count(MS__HARM_PMAX + 2)];
    size_t stack[STACK_MAX], top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const ms__gtree_node *nd = &t->node[stack[--top]];
      const double R[3] = {x[0] - nd->c[0], x[1] - nd->c[1], x[2] - nd->c[2]};
      /* a node cheaper pair by pair than by its moments is summed so */
      const int direct = m->cheaper && (double)(nd->p1 - nd->p0) <= m->pairs_per_m;
      if (!direct && nd->rho < th * ms__norm3(R)) {
        ms__harm_evaluate(&m->plan, 1, m->mom + nm * (size_t)(nd - t->node), R, tt, L);
        for (int b = 0; b < 3; b++) {
          int e[3] = {b == 0, b == 1, b == 2};
          h[b] -= L[ms__harm_index(e[0], e[1], e[2])];
          for (int a = 0; a < 3; a++) {
            int f[3] = {e[0], e[1], e[2]};
            f[a]++;
            g[3 * a + b] -= (a == b ? 2.0 : 1.0) * L[ms__harm_index(f[0], f[1], f[2])];
          }
        }
        nmul++;
        continue;
      }
      if (direct || nd->nchild == 0) {
        for (size_t k = nd->g0; k < nd->g1; k++) {
          if (t->order[k] == gi) continue;
          add_dipoles(x, m->src, m->gm[k], m->gm[k + 1], h, g);
          npair += m->gm[k + 1] - m->gm[k];
        }
        continue;
      }
      for (int c = nd->nchild - 1; c >= 0; c--) stack[top++] = nd->child0 + (size_t)c;
    }
    memcpy(H + 3 * i, h, sizeof h);
    memcpy(G + 9 * i, g, sizeof g);
  }
  m->nmul = nmul;
  m->npair = npair;
  return MS_OK;
}
