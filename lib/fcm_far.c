/* The FCM flow between groups of particles by a tree of multipoles (see
 * fcm_far.h for the representation). */
#include "fcm_far.h"

#include "fcm_kernels.h"
#include "group_tree.h"
#include "harmonic.h"

#include <stdlib.h>
#include <string.h>

/* Multipoles only for nodes whose particles are all beyond this many
 * combined envelope widths of the target: there the erf and Gaussian
 * terms of the master function are below 1e-15 of the point forms. */
#define FAR_WIDTHS 8.0

/* A packed source: position, force, torque (zero at the forces level),
 * monopole variance sigma_Delta^2. */
#define SRC 10

/* Derivatives of order <= MS__HARM_PMAX + MS__HARM_DMAX = 15. */
#define MAX_T 816
_Static_assert(MAX_T == (MS__HARM_PMAX + MS__HARM_DMAX + 1) * (MS__HARM_PMAX + MS__HARM_DMAX + 2) *
                            (MS__HARM_PMAX + MS__HARM_DMAX + 3) / 6,
               "derivative scratch");
/* The traversal stack: 7 pending siblings per level of a tree at most
 * 64 levels deep (the build stops splitting at 1e-12 of the scene). */
#define STACK_MAX 512

struct ms__fcm_far {
  size_t n, ngmax;
  ms_fcm_level level;
  double eta;
  int order;
  double theta;
  unsigned mask;         /* pair blocks kept at this level */
  ms__fcm_width *w;      /* n */
  double *radius;        /* n */
  const ms__gtree *tree; /* of the evaluation under way */
  double *mom;           /* 2 ngmax nodes x 4 potentials x nm */
  ms__harm_plan plan;
  ms__fcm_far_stats stats;
  double *src;        /* n x SRC: the sources in tree order (pack_sources) */
  int cheaper;        /* ms__fcm_far_set_cheaper */
  double pairs_per_m; /* a multipole evaluation's cost in direct pairs */
};

/* The cost of one (target, node) multipole evaluation in direct pairs, by
 * operation counts: the derivatives' recurrence (about 14 flops each), the
 * pairing of 4 potentials (5 flops per moment and local coefficient) and
 * the flow's assembly (about 300), against a point-form pair of about 70
 * flops (forces: 40) or an 11 x 11 block (about 1500). Fixed numbers, so
 * that the choice, and the result, depend on the scene only. */
static double multipole_cost(const ms__harm_plan *pl, ms_fcm_level level) {
  const double m = 14.0 * (double)pl->nt + 5.0 * (double)(pl->nm * pl->nl) + 300.0;
  const double pair = level == MS_FCM_FORCES ? 40.0 : level == MS_FCM_TORQUES ? 70.0 : 1500.0;
  return m / pair;
}

void ms__fcm_far_destroy(ms__fcm_far *f) {
  if (!f) return;
  free(f->w);
  free(f->radius);
  free(f->mom);
  free(f->src);
  free(f);
}

ms_status ms__fcm_far_create(size_t n, const double *radii, size_t ngmax, ms_fcm_level level,
                             double eta, int order, double theta, ms__fcm_far **out, char *msg) {
  *out = NULL;
  if (n == 0 || ngmax == 0 || ngmax > n)
    return ms__fail(msg, MS_ERR_INVALID, "far field: %zu particles in up to %zu groups", n, ngmax);
  if (order < 0 || order > MS__HARM_PMAX)
    return ms__fail(msg, MS_ERR_INVALID, "far field: order %d not in [0, %d]", order, MS__HARM_PMAX);
  if (!(theta >= 0 && theta < 1))
    return ms__fail(msg, MS_ERR_INVALID, "far field: theta = %g not in [0, 1)", theta);
  if (level != MS_FCM_FORCES && level != MS_FCM_TORQUES && level != MS_FCM_FULL)
    return ms__fail(msg, MS_ERR_INVALID, "far field: level %d", (int)level);
  ms__fcm_far *f = calloc(1, sizeof *f);
  if (!f) return ms__fail(msg, MS_ERR_NOMEM, "far field: out of memory");
  f->n = n;
  f->ngmax = ngmax;
  f->level = level;
  f->eta = eta;
  f->order = order;
  f->theta = theta;
  f->mask = level == MS_FCM_FORCES    ? (MS__FCM_BLK(0, 0) | MS__FCM_BLK(1, 0))
            : level == MS_FCM_TORQUES ? (MS__FCM_BLK(0, 0) | MS__FCM_BLK(0, 1) |
                                         MS__FCM_BLK(1, 0) | MS__FCM_BLK(1, 1))
                                      : MS__FCM_ALL;
  /* V and Omega need the potentials' derivatives to order 2, the strain's
   * envelope correction (grad lap u) order 3 */
  ms__harm_plan_init(&f->plan, order, level == MS_FCM_FULL ? 3 : 2);
  f->pairs_per_m = multipole_cost(&f->plan, level);
  f->w = malloc(n * sizeof *f->w);
  f->radius = malloc(n * sizeof *f->radius);
  f->mom = malloc(2 * ngmax * 4 * f->plan.nm * sizeof *f->mom);
  f->src = malloc(SRC * n * sizeof *f->src);
  if (!f->w || !f->radius || !f->mom || !f->src) {
    ms__fcm_far_destroy(f);
    return ms__fail(msg, MS_ERR_NOMEM, "far field: out of memory for %zu particles", n);
  }
  for (size_t i = 0; i < n; i++) {
    f->radius[i] = radii[i];
    f->w[i] = ms__fcm_widths(radii[i]);
  }
  *out = f;
  return MS_OK;
}

ms__fcm_far_stats ms__fcm_far_last_stats(const ms__fcm_far *f) { return f->stats; }

void ms__fcm_far_set_cheaper(ms__fcm_far *f, int on) { f->cheaper = on != 0; }

/* The FCM dipole G = S + eps.tau/2 of particle i at the level. */
static void particle_dipole(const ms__fcm_far *f, size_t i, const double *torque,
                            const double *s5, double G[9]) {
  memset(G, 0, 9 * sizeof(double));
  if (f->level == MS_FCM_FULL && s5) ms__fcm_5_to_sym(s5 + 5 * i, G);
  if (f->level != MS_FCM_FORCES && torque) {
    const double *t = torque + 3 * i;
    G[1] += 0.5 * t[2]; /* G_de += eps_dek tau_k / 2 */
    G[2] -= 0.5 * t[1];
    G[3] -= 0.5 * t[2];
    G[5] += 0.5 * t[0];
    G[6] += 0.5 * t[1];
    G[7] -= 0.5 * t[0];
  }
}

/* Moments of the four potentials of node k about its centre. */
static void node_moments(const ms__fcm_far *f, size_t k, const double *pos, const double *force,
                         const double *torque, const double *s5, double *M) {
  const ms__gtree *t = f->tree;
  const ms__gtree_node *nd = &t->node[k];
  const int p = f->order;
  const size_t nm = f->plan.nm;
  memset(M, 0, 4 * nm * sizeof(double));
  for (size_t q = nd->p0; q < nd->p1; q++) {
    const size_t i = t->perm[q];
    const double *F = force + 3 * i;
    const double d[3] = {pos[3 * i] - nd->c[0], pos[3 * i + 1] - nd->c[1], pos[3 * i + 2] - nd->c[2]};
    double G[9], Q[9], dip[3];
    particle_dipole(f, i, torque, s5, G);
    for (int e = 0; e < 9; e++) Q[e] = -G[e];
    const double sd = f->w[i].d * f->w[i].d, sx = f->w[i].x * f->w[i].x;
    for (int a = 0; a < 3; a++) {
      ms__harm_add_charge(p, d, F[a], M + (size_t)a * nm);
      ms__harm_add_dipole(p, d, Q + 3 * a, M + (size_t)a * nm);
    }
    double *M4 = M + 3 * nm;
    ms__harm_add_charge(p, d, ms__dot3(d, F) + Q[0] + Q[4] + Q[8], M4);
    for (int b = 0; b < 3; b++)
      dip[b] = d[0] * Q[b] + d[1] * Q[3 + b] + d[2] * Q[6 + b] + sd * F[b];
    ms__harm_add_dipole(p, d, dip, M4);
    double Qx[9];
    for (int e = 0; e < 9; e++) Qx[e] = sx * Q[e];
    ms__harm_add_quadrupole(p, d, Qx, M4);
  }
}

/* Derivatives of a potential from its local coefficients L (gamma!). */
static inline double der1(const double *L, int a) {
  return L[ms__harm_index(a == 0, a == 1, a == 2)];
}
static inline double der2(const double *L, int a, int b) {
  int g[3] = {0, 0, 0};
  g[a]++;
  g[b]++;
  return (a == b ? 2.0 : 1.0) * L[ms__harm_index(g[0], g[1], g[2])];
}
static inline double der3(const double *L, int a, int b, int c) {
  int g[3] = {0, 0, 0};
  g[a]++;
  g[b]++;
  g[c]++;
  const double fact[4] = {1, 1, 2, 6};
  return fact[g[0]] * fact[g[1]] * fact[g[2]] * L[ms__harm_index(g[0], g[1], g[2])];
}

/* Flow sums of a target: u, grad u (W[3a+b] = d_a u_b), lap u, grad lap u
 * (GL[3a+b] = d_a lap u_b), all times 8 pi eta. */
typedef struct flow_acc {
  double u[3], W[9], lap[3], GL[9];
} flow_acc;

/* Adds node k's multipole flow at R = x - c. */
static void add_multipole(const ms__fcm_far *f, const double *M, const double R[3], flow_acc *a) {
  double t[MAX_T], L[4 * 20];
  ms__harm_evaluate(&f->plan, 4, M, R, t, L);
  const size_t nl = f->plan.nl;
  const double *P[4] = {L, L + nl, L + 2 * nl, L + 3 * nl};
  for (int i = 0; i < 3; i++) {
    double v = P[i][0] + der1(P[3], i);
    for (int j = 0; j < 3; j++) v -= R[j] * der1(P[j], i);
    a->u[i] += v;
    double l = 0.0;
    for (int j = 0; j < 3; j++) l += der2(P[j], i, j);
    a->lap[i] += -2.0 * l;
    for (int k = 0; k < 3; k++) {
      double w = der1(P[i], k) - der1(P[k], i) + der2(P[3], k, i);
      for (int j = 0; j < 3; j++) w -= R[j] * der2(P[j], k, i);
      a->W[3 * k + i] += w;
      if (f->level == MS_FCM_FULL) {
        double g = 0.0;
        for (int j = 0; j < 3; j++) g += der3(P[j], k, i, j);
        a->GL[3 * k + i] += -2.0 * g;
      }
    }
  }
}

/* out (V, Omega) += the point forms of particle j's force and torque at
 * R = x_i - x_j, |R|^2 = r2, beyond FAR_WIDTHS combined widths, where they
 * are the FCM couplings to 1e-15 (docs/swarm.md#far-field): the Stokeslet
 * with its envelope term s2 (F/r^3 - 3 (F.R) R / r^5), s2 the sum of the
 * two monopole variances, the rotlet (tau x R / r^3) and the vorticity of
 * both, (F x R) / r^3 and (3 (tau.R) R / r^5 - tau / r^3) / 2, all over
 * 8 pi eta. The dipole envelope terms vanish: the rotlet is harmonic and
 * the Stokeslet's correction is a potential flow. */
static inline void add_point_forms(const double R[3], double r2, double s2, const double *F,
                                   const double *T, double c8, double out[6]) {
  const double ir2 = 1.0 / r2, ir = sqrt(ir2), ir3 = ir * ir2, ir5 = ir3 * ir2;
  const double FR = F[0] * R[0] + F[1] * R[1] + F[2] * R[2];
  const double a = c8 * (ir + s2 * ir3), b = c8 * (FR * ir3 - 3.0 * s2 * FR * ir5), c = c8 * ir3;
  double u0 = a * F[0] + b * R[0], u1 = a * F[1] + b * R[1], u2 = a * F[2] + b * R[2];
  double w0 = c * (F[1] * R[2] - F[2] * R[1]), w1 = c * (F[2] * R[0] - F[0] * R[2]),
         w2 = c * (F[0] * R[1] - F[1] * R[0]);
  if (T) {
    const double TR = T[0] * R[0] + T[1] * R[1] + T[2] * R[2];
    const double d = 1.5 * c8 * TR * ir5, e = 0.5 * c;
    u0 += c * (T[1] * R[2] - T[2] * R[1]);
    u1 += c * (T[2] * R[0] - T[0] * R[2]);
    u2 += c * (T[0] * R[1] - T[1] * R[0]);
    w0 += d * R[0] - e * T[0];
    w1 += d * R[1] - e * T[1];
    w2 += d * R[2] - e * T[2];
  }
  out[0] += u0;
  out[1] += u1;
  out[2] += u2;
  out[3] += w0;
  out[4] += w1;
  out[5] += w2;
}

/* out (11: V, Omega, -E) += the couplings of particles perm[q0, q1) on
 * target i: the point forms beyond FAR_WIDTHS combined widths below the
 * full level, the exact pair blocks otherwise. */
static void add_pairs(const ms__fcm_far *f, size_t i, size_t q0, size_t q1, const double *pos,
                      const double *force, const double *torque, const double *s5, double out[11]) {
  const ms__gtree *t = f->tree;
  const double *T = f->level != MS_FCM_FORCES ? torque : NULL;
  const double sdi = f->w[i].d * f->w[i].d, c8 = 1.0 / (8.0 * M_PI * f->eta);
  const double xi[3] = {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]};
  const double w2 = FAR_WIDTHS * FAR_WIDTHS;
  double B[MS__FCM_NC * MS__FCM_NC], acc6[6] = {0, 0, 0, 0, 0, 0};
  for (size_t q = q0; q < q1; q++) {
    const double *sq = f->src + SRC * q;
    const double x[3] = {xi[0] - sq[0], xi[1] - sq[1], xi[2] - sq[2]};
    const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2], s2 = sdi + sq[9];
    if (f->level != MS_FCM_FULL && r2 >= w2 * s2) {
      add_point_forms(x, r2, s2, sq + 3, T ? sq + 6 : NULL, c8, acc6);
      continue;
    }
    const size_t j = t->perm[q];
    ms__fcm_pair_block(x, &f->w[i], &f->w[j], f->mask, f->eta, B);
    double src[11] = {0};
    for (int k = 0; k < 3; k++) src[k] = force[3 * j + k];
    if (T)
      for (int k = 0; k < 3; k++) src[3 + k] = T[3 * j + k];
    if (f->level == MS_FCM_FULL && s5)
      for (int k = 0; k < 5; k++) src[6 + k] = s5[5 * j + k];
    for (int r = 0; r < 11; r++) {
      double acc = 0.0;
      for (int c = 0; c < 11; c++) acc += B[MS__FCM_NC * r + c] * src[c];
      out[r] += acc;
    }
  }
  for (int k = 0; k < 6; k++) out[k] += acc6[k];
}

/* The sources in tree order, so that the pair sums read them in a row. */
static void pack_sources(ms__fcm_far *f, const double *pos, const double *force,
                         const double *torque) {
  const ms__gtree *t = f->tree;
  const int tq = f->level != MS_FCM_FORCES && torque;
  for (size_t q = 0; q < f->n; q++) {
    const size_t j = t->perm[q];
    double *sq = f->src + SRC * q;
    for (int k = 0; k < 3; k++) {
      sq[k] = pos[3 * j + k];
      sq[3 + k] = force[3 * j + k];
      sq[6 + k] = tq ? torque[3 * j + k] : 0.0;
    }
    sq[9] = f->w[j].d * f->w[j].d;
  }
}

/* out += the pairs of node nd's groups other than gi; returns their count. */
static size_t add_node_pairs(const ms__fcm_far *f, const ms__gtree_node *nd, size_t i, size_t gi,
                             const double *pos, const double *force, const double *torque,
                             const double *s5, double out[11]) {
  const ms__gtree *t = f->tree;
  size_t np = 0;
  for (size_t g = nd->g0; g < nd->g1; g++) {
    if (t->order[g] == gi) continue;
    add_pairs(f, i, t->gstart[g], t->gstart[g + 1], pos, force, torque, s5, out);
    np += t->gstart[g + 1] - t->gstart[g];
  }
  return np;
}

ms_status ms__fcm_far_eval(ms__fcm_far *f, const ms__gtree *t, const double *pos,
                           const int *group, const double *force, const double *torque,
                           const double *s5, double *vel, double *rot, double *e5, char *msg) {
  if (!t || !pos || !group || !force || !vel || !rot || (f->level == MS_FCM_FULL && !e5))
    return ms__fail(msg, MS_ERR_NULL, "far field: a required array is NULL");
  if (t->n != f->n || t->ng > f->ngmax)
    return ms__fail(msg, MS_ERR_SIZE, "far field: a tree of %zu particles in %zu groups, not %zu in <= %zu",
                    t->n, t->ng, f->n, f->ngmax);
  f->tree = t;
  pack_sources(f, pos, force, torque);
  const size_t nm = f->plan.nm, nn = t->nnodes, n = f->n;
  /* each node's moments are its own: any thread split gives the same bits */
  MS__OMP(parallel for schedule(dynamic, 4) if(nn >= 64))
  for (size_t k = 0; k < nn; k++)
    /* not for a node cheaper by pairs, nor the root of several groups (it
     * holds every target): never used */
    if (f->theta > 0 && !(f->cheaper && (double)(t->node[k].p1 - t->node[k].p0) <= f->pairs_per_m) &&
        !(k == 0 && t->ng > 1))
      node_moments(f, k, pos, force, torque, s5, f->mom + 4 * nm * k);
  size_t nmul = 0, npair = 0;
  const double th = f->theta, c8 = 1.0 / (8.0 * M_PI * f->eta);
  /* each target is summed alone, in the tree's fixed order */
  MS__OMP(parallel for schedule(dynamic, 16) reduction(+ : nmul, npair) if(n >= 256))
  for (size_t i = 0; i < n; i++) {
    const double *x = pos + 3 * i;
    const size_t gi = (size_t)group[i];
    flow_acc a;
    memset(&a, 0, sizeof a);
    double out[11] = {0};
    size_t stack[STACK_MAX], top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const ms__gtree_node *nd = &t->node[stack[--top]];
      const double R[3] = {x[0] - nd->c[0], x[1] - nd->c[1], x[2] - nd->c[2]};
      const double D = ms__norm3(R);
      const ms__fcm_width wn = ms__fcm_widths(nd->wmax);
      const double s = sqrt(f->w[i].d * f->w[i].d + wn.d * wn.d);
      const double npart = (double)(nd->p1 - nd->p0);
      /* a node cheaper pair by pair than by its moments is summed so (the
       * pairs are exact), whether or not its moments would be accepted */
      if (f->cheaper && npart <= f->pairs_per_m) {
        npair += add_node_pairs(f, nd, i, gi, pos, force, torque, s5, out);
        continue;
      }
      if (nd->rho < th * D && D - nd->rho >= FAR_WIDTHS * s) {
        add_multipole(f, f->mom + 4 * nm * (size_t)(nd - t->node), R, &a);
        nmul++;
        continue;
      }
      if (nd->nchild == 0) {
        npair += add_node_pairs(f, nd, i, gi, pos, force, torque, s5, out);
        continue;
      }
      /* children pushed last first, so they are visited in their order */
      for (int c = nd->nchild - 1; c >= 0; c--) stack[top++] = nd->child0 + (size_t)c;
    }
    const double sd = f->w[i].d * f->w[i].d, sx = f->w[i].x * f->w[i].x;
    double W[9];
    for (int k = 0; k < 3; k++) vel[3 * i + k] = out[k] + c8 * (a.u[k] + 0.5 * sd * a.lap[k]);
    for (int e = 0; e < 9; e++) W[e] = c8 * (a.W[e] + 0.5 * sx * a.GL[e]);
    rot[3 * i] = out[3] + 0.5 * (W[5] - W[7]);
    rot[3 * i + 1] = out[4] + 0.5 * (W[6] - W[2]);
    rot[3 * i + 2] = out[5] + 0.5 * (W[1] - W[3]);
    if (f->level == MS_FCM_FULL) {
      double E5[5];
      ms__fcm_sym_to5(W, E5);
      for (int k = 0; k < 5; k++) e5[5 * i + k] = out[6 + k] - E5[k];
    } else if (e5) {
      for (int k = 0; k < 5; k++) e5[5 * i + k] = 0.0;
    }
  }
  f->stats.multipoles = nmul;
  f->stats.pairs = npair;
  f->stats.nodes = nn;
  return MS_OK;
}
