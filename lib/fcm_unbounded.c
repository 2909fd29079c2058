/* Unbounded FCM backend: pair sums of the couplings of fcm_kernels.c
 * (eqs. 12-18, docs/model.md#closed-forms). Each unordered pair is evaluated once and
 * applied both ways through the symmetry block(j <- i) = block(i <- j)^T of
 * the grand mobility in the (V, Omega, -E) / (F, tau, S) pairing.
 *
 * Full level: the stresslets solve M_SS s = Einf - M_SU (F, tau), the
 * condition (16) that the Xi-averaged strain rate of every particle
 * vanishes. M_SS is the Gram matrix of the stresslet force densities under
 * the Stokes operator, hence positive definite for distinct centres: dense
 * Cholesky up to dense_max particles, preconditioned CG (matrix-free,
 * warm-started) above. */
#include "fcm_unbounded.h"

#include "fcm_kernels.h"
#include "lapack.h"
#include "workspace.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

struct ms__unbounded {
  size_t n;
  double eta;
  ms_fcm_level level;
  double tol;
  int iter_max;
  int dense; /* full level with dense workspaces */
  ms__fcm_width *w;
  double *self; /* 3n: V/F, Omega/tau, -E/S self mobilities */
  double *xu, *yu; /* 6n */
  double *xs, *ys; /* 5n */
  double *b, *cr, *cz, *cp, *cq; /* 5n */
  double *D; /* 5n x 5n, M_SS */
  double *W; /* 5n x 6n, M_SU (ld 5n) */
  int last_iter;
  ms__wksp wk; /* every array above */
};

static const int g_off[3] = {0, 3, 6}; /* offsets of the groups in an 11-vector */
static const int g_size[3] = {3, 3, 5};

void ms__unbounded_destroy(ms__unbounded *u) {
  if (!u) return;
  ms__wksp_release(&u->wk);
  free(u);
}

ms_status ms__unbounded_create(const ms_fluid_params *p, size_t n, const double *radii,
                               ms__unbounded **out, char *msg) {
  *out = NULL;
  ms__unbounded *u = calloc(1, sizeof *u);
  if (!u) return ms__fail(msg, MS_ERR_NOMEM, "unbounded fluid: out of memory");
  u->n = n;
  u->eta = p->viscosity;
  u->level = p->level;
  u->tol = p->stresslet_tol;
  u->iter_max = p->stresslet_iter_max;
  u->dense = p->level == MS_FCM_FULL && n <= p->dense_max;
  const size_t nn = u->dense ? n * n : 0; /* the dense workspaces, full level up to dense_max */
  const ms__wksp_item items[] = {
      MS__WK(u->w, n),      MS__WK(u->self, 3 * n), MS__WK(u->xu, 6 * n), MS__WK(u->yu, 6 * n),
      MS__WK(u->xs, 5 * n), MS__WK(u->ys, 5 * n),   MS__WK(u->b, 5 * n),  MS__WK(u->cr, 5 * n),
      MS__WK(u->cz, 5 * n), MS__WK(u->cp, 5 * n),   MS__WK(u->cq, 5 * n), MS__WK(u->D, 25 * nn),
      MS__WK(u->W, 30 * nn)};
  if (ms__wksp_reserve(&u->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(u);
    return ms__fail(msg, MS_ERR_NOMEM, "unbounded fluid: out of memory for %zu particles", n);
  }
  for (size_t i = 0; i < n; i++) {
    u->w[i] = ms__fcm_widths(radii[i]);
    ms__fcm_self(radii[i], u->eta, u->self + 3 * i);
  }
  *out = u;
  return MS_OK;
}

int ms__unbounded_has_dense(const ms__unbounded *u) {
  return u->level != MS_FCM_FULL || u->dense;
}

int ms__unbounded_last_iterations(const ms__unbounded *u) { return u->last_iter; }

/* Masks of the levels. FORCES keeps V<-F and Omega<-F (the monopoles'
 * vorticity) for i <- j and j <- i alike; TORQUES the whole (F, tau) block. */
#define BLK_UU                                                                      \
  (MS__FCM_BLK(0, 0) | MS__FCM_BLK(0, 1) | MS__FCM_BLK(1, 0) | MS__FCM_BLK(1, 1))
#define BLK_FORCES (MS__FCM_BLK(0, 0) | MS__FCM_BLK(1, 0))
#define BLK_SU (MS__FCM_BLK(2, 0) | MS__FCM_BLK(2, 1))
#define BLK_US (MS__FCM_BLK(0, 2) | MS__FCM_BLK(1, 2))
#define BLK_SS MS__FCM_BLK(2, 2)

static inline const double *gvec_c(const double *u6, const double *s5, size_t i, int g) {
  return g < 2 ? u6 + 6 * i + 3 * g : s5 + 5 * i;
}
static inline double *gvec(double *u6, double *s5, size_t i, int g) {
  return g < 2 ? u6 + 6 * i + 3 * g : s5 + 5 * i;
}

/* ---- Threads: the pair sums below accumulate each output row over j in
 * ascending order (j < i through the transposed blocks, then j > i), and
 * ms__pair_tiles (internal.h) runs them on threads with the serial bits;
 * each pair block is still evaluated once. Sums over at least PAIR_OMP_MIN
 * particles start threads. Measured on 2 idle cores with the threshold
 * removed, speed-up of a solve: 0.8-1.0 for 8-12 particles, 0.9-1.3 for 16
 * (one swimmer: not worth the risk), 1.2-1.3 for 20, 1.3-1.4 for 24, 1.5
 * for 32. */
#define PAIR_OMP_MIN 24

typedef struct pair_ctx {
  const ms__unbounded *u;
  const double *pos;
  unsigned fwd, rev;
  const double *xu, *xs;
  double *yu, *ys;
} pair_ctx;

/* pair_apply on the pairs i < j with i in [i0, i1), j in [j0, j1). */
static void pair_tile(void *c, size_t i0, size_t i1, size_t j0, size_t j1) {
  const pair_ctx *p = c;
  const ms__unbounded *u = p->u;
  const double *pos = p->pos, *xu = p->xu, *xs = p->xs;
  double *yu = p->yu, *ys = p->ys;
  const unsigned fwd = p->fwd, rev = p->rev, need = fwd | ms__fcm_mask_transpose(rev);
  double B[MS__FCM_NC * MS__FCM_NC];
  for (size_t i = i0; i < i1; i++)
    for (size_t j = j0 > i + 1 ? j0 : i + 1; j < j1; j++) {
      const double x[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                           pos[3 * i + 2] - pos[3 * j + 2]};
      ms__fcm_pair_block(x, &u->w[i], &u->w[j], need, u->eta, B);
      for (int rg = 0; rg < 3; rg++)
        for (int cg = 0; cg < 3; cg++) {
          const double *Bb = B + MS__FCM_NC * g_off[rg] + g_off[cg];
          if (fwd & MS__FCM_BLK(rg, cg)) {
            double *y = gvec(yu, ys, i, rg);
            const double *v = gvec_c(xu, xs, j, cg);
            for (int r = 0; r < g_size[rg]; r++)
              for (int c = 0; c < g_size[cg]; c++) y[r] += Bb[MS__FCM_NC * r + c] * v[c];
          }
          if (rev & MS__FCM_BLK(cg, rg)) { /* y_j[cg] += B[rg][cg]^T x_i[rg] */
            double *y = gvec(yu, ys, j, cg);
            const double *v = gvec_c(xu, xs, i, rg);
            for (int r = 0; r < g_size[rg]; r++)
              for (int c = 0; c < g_size[cg]; c++) y[c] += Bb[MS__FCM_NC * r + c] * v[r];
          }
        }
    }
}

/* y += sum over pairs: for (rg, cg) in fwd, y_i[rg] += B_ij[rg][cg] x_j[cg];
 * for (rg, cg) in rev, y_j[rg] += B_ji[rg][cg] x_i[cg] with
 * B_ji[rg][cg] = B_ij[cg][rg]^T. Arrays of unused groups may be NULL. */
static void pair_apply(const ms__unbounded *u, const double *pos, unsigned fwd, unsigned rev,
                       const double *xu, const double *xs, double *yu, double *ys) {
  pair_ctx c = {u, pos, fwd, rev, xu, xs, yu, ys};
  ms__pair_tiles(0, u->n, PAIR_OMP_MIN, pair_tile, &c);
}

typedef struct full_ctx {
  const ms__unbounded *u;
  const double *pos, *xu;
  double *yu, *M, *D, *W;
} full_ctx;

/* assemble_full on the pairs i < j with i in [i0, i1), j in [j0, j1); the
 * self terms of row i with the tile that holds column i, before its pairs
 * j > i. */
static void full_tile(void *c, size_t i0, size_t i1, size_t j0, size_t j1) {
  const full_ctx *p = c;
  const ms__unbounded *u = p->u;
  const double *pos = p->pos, *xu = p->xu;
  double *yu = p->yu, *M = p->M, *D = p->D, *W = p->W;
  const size_t n = u->n, ls = 5 * n, lu = 6 * n;
  double B[MS__FCM_NC * MS__FCM_NC];
  for (size_t i = i0; i < i1; i++) {
    if (j0 <= i) {
      for (int k = 0; k < 5; k++) D[(5 * i + k) * (ls + 1)] = u->self[3 * i + 2];
      for (int k = 0; k < 6; k++) {
        double m = u->self[3 * i + k / 3];
        if (M) M[(6 * i + k) * (lu + 1)] = m;
        else yu[6 * i + k] += m * xu[6 * i + k];
      }
    }
    for (size_t j = j0 > i + 1 ? j0 : i + 1; j < j1; j++) {
      const double x[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                           pos[3 * i + 2] - pos[3 * j + 2]};
      ms__fcm_pair_block(x, &u->w[i], &u->w[j], MS__FCM_ALL, u->eta, B);
      for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) {
          double v = B[MS__FCM_NC * r + c];
          if (M) {
            M[(6 * i + r) + lu * (6 * j + c)] = v;
            M[(6 * j + c) + lu * (6 * i + r)] = v;
          } else {
            yu[6 * i + r] += v * xu[6 * j + c];
            yu[6 * j + c] += v * xu[6 * i + r];
          }
        }
      for (int k = 0; k < 5; k++) {
        for (int c = 0; c < 6; c++) {
          W[(5 * i + k) + ls * (6 * j + c)] = B[MS__FCM_NC * (6 + k) + c];
          W[(5 * j + k) + ls * (6 * i + c)] = B[MS__FCM_NC * c + 6 + k];
        }
        for (int l = 0; l < 5; l++) {
          double v = B[MS__FCM_NC * (6 + k) + 6 + l];
          D[(5 * i + k) + ls * (5 * j + l)] = v;
          D[(5 * j + l) + ls * (5 * i + k)] = v;
        }
      }
    }
  }
}

/* Full level, dense: assembles M_SS into D, M_SU into W and either adds
 * M_UU xu to yu (xu != NULL) or writes M_UU into M (6n x 6n, whose entries
 * between non-coupled groups the caller has zeroed). Self terms included. */
static void assemble_full(const ms__unbounded *u, const double *pos, const double *xu,
                          double *yu, double *M, double *D, double *W) {
  const size_t n = u->n, ls = 5 * n, lu = 6 * n;
  memset(D, 0, ls * ls * sizeof(double));
  memset(W, 0, ls * lu * sizeof(double));
  full_ctx c = {u, pos, xu, yu, M, D, W};
  if (!M) {
    ms__pair_tiles(0, n, PAIR_OMP_MIN, full_tile, &c);
    return;
  }
  /* the matrix: every entry is written once, rows go to threads freely */
  MS__OMP(parallel for schedule(dynamic, 1) if(n >= PAIR_OMP_MIN))
  for (size_t i = 0; i < n; i++) full_tile(&c, i, i + 1, 0, n);
}

/* q = M_SS v (matrix-free). */
static void ss_apply(ms__unbounded *u, const double *pos, const double *v, double *q) {
  for (size_t i = 0; i < u->n; i++)
    for (int k = 0; k < 5; k++) q[5 * i + k] = u->self[3 * i + 2] * v[5 * i + k];
  pair_apply(u, pos, BLK_SS, BLK_SS, NULL, v, NULL, q);
}

/* Jacobi-preconditioned CG on M_SS s = b from the warm start in s. The
 * preconditioner is the exact self term, which takes out the a^3 scaling
 * between beads and the large sphere. Convergence is judged on the true
 * residual |b - M s| <= tol |b|, re-checked (and CG restarted) whenever the
 * recursive residual claims it. */
static ms_status cg_solve(ms__unbounded *u, const double *pos, double *s, char *msg) {
  const size_t m = 5 * u->n;
  double *r = u->cr, *z = u->cz, *pv = u->cp, *q = u->cq;
  const double bn = sqrt(ms__dot(m, u->b, u->b));
  u->last_iter = 0;
  if (bn == 0.0) {
    memset(s, 0, m * sizeof(double));
    return MS_OK;
  }
  int it = 0;
  double rel = INFINITY;
  while (it <= u->iter_max) {
    /* (re)start from the true residual */
    ss_apply(u, pos, s, q);
    for (size_t k = 0; k < m; k++) r[k] = u->b[k] - q[k];
    rel = sqrt(ms__dot(m, r, r)) / bn;
    if (rel <= u->tol) {
      u->last_iter = it;
      return MS_OK;
    }
    if (it == u->iter_max) break;
    for (size_t k = 0; k < m; k++) {
      z[k] = r[k] / u->self[3 * (k / 5) + 2];
      pv[k] = z[k];
    }
    double rz = ms__dot(m, r, z);
    while (it < u->iter_max) {
      ss_apply(u, pos, pv, q);
      double pq = ms__dot(m, pv, q);
      if (!(pq > 0.0))
        return ms__fail(msg, MS_ERR_LINALG,
                        "stresslet CG: matrix not positive definite (p.Mp = %g at iteration %d; "
                        "coincident particles?)",
                        pq, it);
      double alpha = rz / pq;
      for (size_t k = 0; k < m; k++) {
        s[k] += alpha * pv[k];
        r[k] -= alpha * q[k];
      }
      it++;
      if (sqrt(ms__dot(m, r, r)) <= u->tol * bn) break; /* confirmed by the restart */
      for (size_t k = 0; k < m; k++) z[k] = r[k] / u->self[3 * (k / 5) + 2];
      double rz1 = ms__dot(m, r, z);
      double beta = rz1 / rz;
      rz = rz1;
      for (size_t k = 0; k < m; k++) pv[k] = z[k] + beta * pv[k];
    }
  }
  u->last_iter = it;
  return ms__fail(msg, MS_ERR_NOCONV,
                  "stresslet CG: relative residual %.3g after %d iterations (tol %.3g)", rel, it,
                  u->tol);
}

ms_status ms__unbounded_factor(const ms__unbounded *u, double *D, char *msg) {
  const int ls = (int)(5 * u->n);
  int info = 0;
  dpotrf_("L", &ls, D, &ls, &info);
  if (info != 0)
    return ms__fail(msg, MS_ERR_LINALG,
                    "stresslet matrix: Cholesky failed at row %d of %d (particle %d: coincident "
                    "centres?)",
                    info, ls, info > 0 ? (info - 1) / 5 : -1);
  /* Coincident centres with equal radii make M_SS singular, but round-off
   * can leave a tiny positive pivot: refuse pivots below 1e-12 of their own
   * diagonal (the self term), where the stresslets would be amplified 1e12. */
  for (int k = 0; k < ls; k++) {
    double l = D[(size_t)k * (size_t)(ls + 1)];
    if (!(l * l >= 1e-12 * u->self[3 * (k / 5) + 2]))
      return ms__fail(msg, MS_ERR_LINALG,
                      "stresslet matrix nearly singular at particle %d (pivot %.3g of its self "
                      "term): nearly coincident centres?",
                      k / 5, l * l / u->self[3 * (k / 5) + 2]);
  }
  return MS_OK;
}

ms_status ms__unbounded_solve(ms__unbounded *u, const double *pos, const double *force,
                              const double *torque, const double *Einf, double *s5, double *vel,
                              double *rot, char *msg) {
  const size_t n = u->n;
  for (size_t i = 0; i < n; i++)
    for (int k = 0; k < 3; k++) {
      u->xu[6 * i + k] = force[3 * i + k];
      u->xu[6 * i + 3 + k] = torque ? torque[3 * i + k] : 0.0;
    }
  memset(u->yu, 0, 6 * n * sizeof(double));
  u->last_iter = 0;

  if (u->level != MS_FCM_FULL) {
    unsigned mask = u->level == MS_FCM_FORCES ? BLK_FORCES : BLK_UU;
    pair_apply(u, pos, mask, mask, u->xu, NULL, u->yu, NULL);
    for (size_t i = 0; i < n; i++)
      for (int k = 0; k < 6; k++) u->yu[6 * i + k] += u->self[3 * i + k / 3] * u->xu[6 * i + k];
    memset(s5, 0, 5 * n * sizeof(double));
  } else {
    double e5[5] = {0, 0, 0, 0, 0};
    if (Einf) ms__fcm_sym_to5(Einf, e5);
    if (u->dense) {
      /* (16): M_SU x + M_SS s = Einf, then V = M_UU x + M_US s */
      assemble_full(u, pos, u->xu, u->yu, NULL, u->D, u->W);
      const int ls = (int)(5 * n), lu = (int)(6 * n), one = 1;
      const double pone = 1.0, mone = -1.0;
      for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 5; k++) u->b[5 * i + k] = e5[k];
      dgemv_("N", &ls, &lu, &mone, u->W, &ls, u->xu, &one, &pone, u->b, &one);
      ms_status st = ms__unbounded_factor(u, u->D, msg);
      if (st != MS_OK) return st;
      int info = 0;
      dpotrs_("L", &ls, &one, u->D, &ls, u->b, &ls, &info);
      if (info != 0) return ms__fail(msg, MS_ERR_LINALG, "stresslet solve: dpotrs info %d", info);
      memcpy(s5, u->b, 5 * n * sizeof(double));
      dgemv_("T", &ls, &lu, &pone, u->W, &ls, s5, &one, &pone, u->yu, &one);
    } else {
      memset(u->ys, 0, 5 * n * sizeof(double));
      pair_apply(u, pos, BLK_UU | BLK_SU, BLK_UU | BLK_SU, u->xu, NULL, u->yu, u->ys);
      for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 6; k++) u->yu[6 * i + k] += u->self[3 * i + k / 3] * u->xu[6 * i + k];
        for (int k = 0; k < 5; k++) u->b[5 * i + k] = e5[k] - u->ys[5 * i + k];
      }
      ms_status st = cg_solve(u, pos, s5, msg);
      if (st != MS_OK) return st;
      pair_apply(u, pos, BLK_US, BLK_US, NULL, s5, u->yu, NULL);
    }
  }

  for (size_t i = 0; i < n; i++)
    for (int k = 0; k < 3; k++) {
      double adv = 0.0; /* Faxen: the Delta-average of Einf x is Einf Y */
      if (Einf)
        for (int l = 0; l < 3; l++) adv += Einf[3 * k + l] * pos[3 * i + l];
      vel[3 * i + k] = u->yu[6 * i + k] + adv;
      rot[3 * i + k] = u->yu[6 * i + 3 + k];
    }
  return MS_OK;
}

/* M (holding M_UU) <- M_UU - M_US M_SS^-1 M_SU from the factor L in D:
 * W <- L^-1 M_SU (W is overwritten), then M <- M - W^T W (upper), mirrored. */
void ms__unbounded_eliminate(const ms__unbounded *u, const double *D, double *W, double *M) {
  const size_t lu = 6 * u->n;
  const int ls = (int)(5 * u->n), lui = (int)lu;
  const double pone = 1.0, mone = -1.0;
  dtrsm_("L", "L", "N", "N", &ls, &lui, &pone, D, &ls, W, &ls);
  dsyrk_("U", "T", &lui, &ls, &mone, W, &ls, &pone, M, &lui);
  for (size_t c = 0; c < lu; c++)
    for (size_t r = c + 1; r < lu; r++) M[r + lu * c] = M[c + lu * r];
}

ms_status ms__unbounded_mobility(ms__unbounded *u, const double *pos, double *M, char *msg) {
  const size_t n = u->n, lu = 6 * n;
  if (u->level == MS_FCM_FULL && !u->dense)
    return ms__fail(msg, MS_ERR_STATE, "unbounded mobility: no dense workspace above dense_max");
  memset(M, 0, lu * lu * sizeof(double));
  if (u->level != MS_FCM_FULL) {
    const unsigned mask = u->level == MS_FCM_FORCES ? BLK_FORCES : BLK_UU;
    /* every entry is written once: rows can go to threads in any order */
    MS__OMP(parallel for schedule(dynamic, 1) if(n >= PAIR_OMP_MIN))
    for (size_t i = 0; i < n; i++) {
      double B[MS__FCM_NC * MS__FCM_NC];
      for (int k = 0; k < 6; k++) M[(6 * i + k) * (lu + 1)] = u->self[3 * i + k / 3];
      for (size_t j = i + 1; j < n; j++) {
        const double x[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                             pos[3 * i + 2] - pos[3 * j + 2]};
        ms__fcm_pair_block(x, &u->w[i], &u->w[j], mask | ms__fcm_mask_transpose(mask), u->eta,
                           B);
        for (int rg = 0; rg < 2; rg++)
          for (int cg = 0; cg < 2; cg++)
            for (int r = 0; r < 3; r++)
              for (int c = 0; c < 3; c++) {
                double v = B[MS__FCM_NC * (3 * rg + r) + 3 * cg + c];
                if (mask & MS__FCM_BLK(rg, cg)) M[(6 * i + 3 * rg + r) + lu * (6 * j + 3 * cg + c)] = v;
                if (mask & MS__FCM_BLK(cg, rg)) M[(6 * j + 3 * cg + c) + lu * (6 * i + 3 * rg + r)] = v;
              }
      }
    }
    return MS_OK;
  }
  assemble_full(u, pos, NULL, NULL, M, u->D, u->W);
  ms_status st = ms__unbounded_factor(u, u->D, msg);
  if (st != MS_OK) return st;
  ms__unbounded_eliminate(u, u->D, u->W, M);
  return MS_OK;
}

void ms__unbounded_assemble_full(const ms__unbounded *u, const double *pos, double *Muu,
                                 double *D, double *W) {
  const size_t lu = 6 * u->n;
  memset(Muu, 0, lu * lu * sizeof(double));
  assemble_full(u, pos, NULL, NULL, Muu, D, W);
}

void ms__unbounded_velocity_at(const ms__unbounded *u, const double *pos, const double *force,
                               const double *torque, const double *s5, const double *Einf,
                               size_t m, const double *points, double *out) {
  const ms__fcm_width point = {0.0, 0.0};
  unsigned mask = MS__FCM_BLK(0, 0);
  if (u->level >= MS_FCM_TORQUES && torque) mask |= MS__FCM_BLK(0, 1);
  if (u->level == MS_FCM_FULL) mask |= MS__FCM_BLK(0, 2);
  /* each point is independent: any split over threads gives the serial
   * bits; threads from the couplings of the pair sums' threshold (24^2 / 2) */
  MS__OMP(parallel for schedule(static) if(m * u->n >= PAIR_OMP_MIN * PAIR_OMP_MIN / 2))
  for (size_t p = 0; p < m; p++) {
    double B[MS__FCM_NC * MS__FCM_NC];
    double v[3] = {0, 0, 0};
    for (size_t j = 0; j < u->n; j++) {
      const double x[3] = {points[3 * p] - pos[3 * j], points[3 * p + 1] - pos[3 * j + 1],
                           points[3 * p + 2] - pos[3 * j + 2]};
      ms__fcm_pair_block(x, &point, &u->w[j], mask, u->eta, B);
      for (int r = 0; r < 3; r++) {
        double acc = 0.0;
        for (int c = 0; c < 3; c++) acc += B[MS__FCM_NC * r + c] * force[3 * j + c];
        if (mask & MS__FCM_BLK(0, 1))
          for (int c = 0; c < 3; c++) acc += B[MS__FCM_NC * r + 3 + c] * torque[3 * j + c];
        if (mask & MS__FCM_BLK(0, 2))
          for (int c = 0; c < 5; c++) acc += B[MS__FCM_NC * r + 6 + c] * s5[5 * j + c];
        v[r] += acc;
      }
    }
    for (int r = 0; r < 3; r++) {
      double adv = 0.0;
      if (Einf)
        for (int l = 0; l < 3; l++) adv += Einf[3 * r + l] * points[3 * p + l];
      out[3 * p + r] = v[r] + adv;
    }
  }
}
