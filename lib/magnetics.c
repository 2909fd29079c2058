/* Mutually induced point dipoles and their forces (eqs. 3-5, docs/model.md#magnetics).
 *
 * Eqs. (3)-(4) for the magnetic beads read m = alpha (H + T m), with
 * alpha_n = (4/3) pi chi_n a_n^3 and T the dipole-dipole blocks
 * T_nq = (3 rh rh - I) / (4 pi r^3). We solve the symmetrically scaled form
 *     (I - S T S) y = S H,   m = S y,   S = diag(sqrt(alpha_n)),
 * whose unit diagonal makes both the Cholesky factorisation and conjugate
 * gradients insensitive to unequal chi and a. See docs/magnetics.md. */
#include "magnetics.h"

#include "lapack.h"

#include <float.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

struct ms__mag {
  size_t np;           /* particles */
  size_t nm;           /* magnetic beads (chi > 0), packed */
  size_t nblk;         /* independent blocks (1, or one per group without cross coupling) */
  size_t *blk;         /* nblk + 1: block b is packed beads blk[b] .. blk[b+1]-1 */
  size_t *idx;         /* nm: particle index of packed bead i */
  double *rad;         /* nm: radius */
  double *sq;          /* nm: sqrt(alpha) */
  ms__mag_params par;
  int use_dense;       /* which solver the parameters select for this scene */
  /* packed workspaces, 3 nm each */
  double *x;   /* positions */
  double *y;   /* scaled solution of the last success (warm start) */
  double *w;   /* trial solution */
  double *b, *r, *p, *q, *z;
  double *f;   /* forces */
  double *acc; /* row sums of the pair loops on threads */
  int have_y;
  double Hy[3]; /* field of the last success */
  /* dense workspace (only when the dense solver can be chosen) */
  double *A;
  int *ipiv, *iwork;
  double *work;
  int lwork;
  /* results over all particles, 3 np each */
  double *mom, *htot;
  ms__mag_solver last_solver;
  int last_iter;
  int last_indef;
  char msg[MS_MSG_LEN];
};

void ms__mag_params_default(ms__mag_params *p) {
  if (!p) return;
  p->solver = MS__MAG_AUTO;
  /* Measured (examples/bench_forces.c, docs/magnetics.md): up to 45 beads the
   * dense solve costs the same as warm-started CG within 5% and is exact; at
   * 60 it is 13% slower, at 90 30%, at 240 2.2x (M^3 against ~7 M^2/2 pairs). */
  p->dense_max = 64;
  /* Forces are bilinear in m: a relative residual of 1e-12 keeps them within
   * ~1e-11 of the exact solve, far below any integrator's tolerance, and CG
   * reaches it in ~10 iterations cold, ~6 warm, for chi ~ 1 (kappa(B) ~ 1.3). */
  p->iter_tol = 1e-12;
  p->iter_max = 500;
  p->cross_coupling = 1;
  /* eps / rcond bounds the relative error of the solve: sqrt(eps) keeps at
   * least half the digits; a physical chi ~ 1 scene has rcond ~ 0.5. */
  p->rcond_min = 1.4901161193847656e-08;
}

static ms_status check_params(const ms__mag_params *p, char *msg) {
  if (p->solver != MS__MAG_AUTO && p->solver != MS__MAG_DENSE && p->solver != MS__MAG_ITERATIVE)
    return ms__fail(msg, MS_ERR_INVALID, "magnetics solver = %d is not AUTO, DENSE or ITERATIVE",
                    (int)p->solver);
  if (!isfinite(p->iter_tol) || !isfinite(p->rcond_min))
    return ms__fail(msg, MS_ERR_NONFINITE, "magnetics iter_tol or rcond_min is not finite");
  if (!(p->iter_tol > 0 && p->iter_tol < 1))
    return ms__fail(msg, MS_ERR_INVALID, "magnetics iter_tol = %g must be in (0, 1)", p->iter_tol);
  if (p->iter_max < 1)
    return ms__fail(msg, MS_ERR_INVALID, "magnetics iter_max = %d must be >= 1", p->iter_max);
  if (p->cross_coupling != 0 && p->cross_coupling != 1)
    return ms__fail(msg, MS_ERR_INVALID, "magnetics cross_coupling = %d must be 0 or 1",
                    p->cross_coupling);
  if (!(p->rcond_min >= 0 && p->rcond_min < 1))
    return ms__fail(msg, MS_ERR_INVALID, "magnetics rcond_min = %g must be in [0, 1)",
                    p->rcond_min);
  return MS_OK;
}

typedef struct gkey {
  int group;
  size_t index;
} gkey;

static int gkey_cmp(const void *a, const void *b) {
  const gkey *u = a, *v = b;
  if (u->group != v->group) return u->group < v->group ? -1 : 1;
  return u->index < v->index ? -1 : (u->index > v->index);
}

void ms__mag_destroy(ms__mag *m) {
  if (!m) return;
  free(m->blk);
  free(m->idx);
  free(m->rad);
  free(m->sq);
  free(m->x);
  free(m->A);
  free(m->ipiv);
  free(m->iwork);
  free(m->work);
  free(m->mom);
  free(m->htot);
  free(m);
}

ms_status ms__mag_create(size_t np, const double *radius, const double *chi, const int *group,
                         const ms__mag_params *p, ms__mag **out) {
  if (!out) return MS_ERR_NULL;
  *out = NULL;
  if (!radius || !chi || !p) return MS_ERR_NULL;
  /* A scene always has particles: np = 0 is a miscount, not an empty scene. */
  if (np == 0) return MS_ERR_INVALID;
  if (np > SIZE_MAX / (16 * sizeof(double))) return MS_ERR_SIZE;
  char msg[MS_MSG_LEN];
  ms_status st = check_params(p, msg);
  if (st != MS_OK) return st;
  size_t nm = 0;
  for (size_t i = 0; i < np; i++) {
    if (!isfinite(radius[i]) || !isfinite(chi[i])) return MS_ERR_NONFINITE;
    if (!(radius[i] > 0) || !(chi[i] >= 0)) return MS_ERR_INVALID;
    if (chi[i] > 0) nm++;
  }
  /* Without cross coupling the groups need labels. */
  if (!p->cross_coupling && !group && nm > 0) return MS_ERR_NULL;

  ms__mag *m = calloc(1, sizeof *m);
  if (!m) return MS_ERR_NOMEM;
  m->np = np;
  m->nm = nm;
  m->par = *p;
  m->last_solver = MS__MAG_AUTO;
  size_t nalloc = nm ? nm : 1;
  gkey *keys = malloc(nalloc * sizeof *keys);
  m->blk = malloc((nalloc + 1) * sizeof *m->blk);
  m->idx = malloc(nalloc * sizeof *m->idx);
  m->rad = malloc(nalloc * sizeof *m->rad);
  m->sq = malloc(nalloc * sizeof *m->sq);
  m->x = calloc(10 * 3 * nalloc, sizeof(double)); /* x y w b r p q z f acc */
  m->mom = calloc(3 * np, sizeof(double));
  m->htot = calloc(3 * np, sizeof(double));
  if (!keys || !m->blk || !m->idx || !m->rad || !m->sq || !m->x || !m->mom || !m->htot) {
    free(keys);
    ms__mag_destroy(m);
    return MS_ERR_NOMEM;
  }
  size_t v = 3 * nalloc;
  m->y = m->x + v;
  m->w = m->x + 2 * v;
  m->b = m->x + 3 * v;
  m->r = m->x + 4 * v;
  m->p = m->x + 5 * v;
  m->q = m->x + 6 * v;
  m->z = m->x + 7 * v;
  m->f = m->x + 8 * v;
  m->acc = m->x + 9 * v;

  size_t k = 0;
  for (size_t i = 0; i < np; i++) {
    if (chi[i] > 0) {
      keys[k].group = (p->cross_coupling || !group) ? 0 : group[i];
      keys[k].index = i;
      k++;
    }
  }
  /* Order by group so that each uncoupled group is one contiguous block. */
  if (!p->cross_coupling && nm > 1) qsort(keys, nm, sizeof *keys, gkey_cmp);
  size_t nb = 0, bmax = 0;
  for (size_t i = 0; i < nm; i++) {
    size_t j = keys[i].index;
    m->idx[i] = j;
    m->rad[i] = radius[j];
    m->sq[i] = sqrt(4.0 / 3.0 * M_PI * chi[j] * radius[j] * radius[j] * radius[j]); /* eq. 3 */
    if (i == 0 || keys[i].group != keys[i - 1].group) m->blk[nb++] = i;
  }
  m->blk[nb] = nm;
  m->nblk = nb;
  for (size_t b = 0; b < nb; b++)
    if (m->blk[b + 1] - m->blk[b] > bmax) bmax = m->blk[b + 1] - m->blk[b];
  free(keys);
  for (size_t i = 0; i < nm; i++)
    if (!(m->sq[i] > 0) || !isfinite(m->sq[i])) { /* chi a^3 underflow or overflow */
      ms__mag_destroy(m);
      return MS_ERR_INVALID;
    }

  m->use_dense = p->solver == MS__MAG_DENSE || (p->solver == MS__MAG_AUTO && bmax <= p->dense_max);
  if (m->use_dense && bmax > 0) {
    if (bmax > (size_t)INT_MAX / 3 || 3 * bmax > SIZE_MAX / (3 * bmax * sizeof(double))) {
      ms__mag_destroy(m);
      return MS_ERR_SIZE;
    }
    int n3 = (int)(3 * bmax);
    m->A = malloc((size_t)n3 * (size_t)n3 * sizeof(double));
    m->ipiv = malloc((size_t)n3 * sizeof(int));
    m->iwork = malloc((size_t)n3 * sizeof(int));
    if (!m->A || !m->ipiv || !m->iwork) {
      ms__mag_destroy(m);
      return MS_ERR_NOMEM;
    }
    /* Workspace query for dsytrf; dpocon needs 3 n, dsycon 2 n. */
    double wq = 0;
    int lw = -1, info = 0;
    dsytrf_("L", &n3, m->A, &n3, m->ipiv, &wq, &lw, &info);
    double want = (info == 0 && isfinite(wq) && wq > 0) ? wq : n3;
    if (want < 3.0 * n3) want = 3.0 * n3;
    if (want > (double)INT_MAX) {
      ms__mag_destroy(m);
      return MS_ERR_SIZE;
    }
    m->lwork = (int)want;
    m->work = malloc((size_t)m->lwork * sizeof(double));
    if (!m->work) {
      ms__mag_destroy(m);
      return MS_ERR_NOMEM;
    }
  }
  m->msg[0] = '\0';
  *out = m;
  return MS_OK;
}

/* Pair sums over a block on threads (ms__pair_tiles, internal.h: the
 * serial bits for any thread count). The row sums of i over j > i, a local
 * variable of the serial loop, live in acc between tiles and are added to
 * row i after all pairs, as the serial loop adds them after the j < i ones.
 * Blocks from MAG_OMP_MIN beads: a pair costs ~10 ns here, 70 times less
 * than an FCM pair, so the threshold is higher. Measured on 2 idle cores
 * with the threshold removed, speed-up of a CG solve with its forces: 0.4
 * for 32 beads, 0.5 for 64, 0.9 for 128, 1.5 for 256 and 512. */
#define MAG_OMP_MIN 256

typedef struct mag_ctx {
  const double *x, *mu;
  double *out, *acc;
  double c;
} mag_ctx;

static void field_tile(void *ctx, size_t i0, size_t i1, size_t j0, size_t j1) {
  const mag_ctx *t = ctx;
  const double c = t->c, *x = t->x, *mu = t->mu;
  double *hout = t->out;
  for (size_t i = i0; i < i1; i++) {
    const double *xi = x + 3 * i, *mi = mu + 3 * i;
    double *a = t->acc + 3 * i;
    double hx = a[0], hy = a[1], hz = a[2];
    for (size_t j = j0 > i + 1 ? j0 : i + 1; j < j1; j++) {
      const double *xj = x + 3 * j, *mj = mu + 3 * j;
      double d0 = xi[0] - xj[0], d1 = xi[1] - xj[1], d2 = xi[2] - xj[2];
      double r2 = d0 * d0 + d1 * d1 + d2 * d2;
      double ir2 = 1.0 / r2;
      double g = c * ir2 * sqrt(ir2); /* 1 / (4 pi r^3) */
      double dj = 3.0 * ir2 * (d0 * mj[0] + d1 * mj[1] + d2 * mj[2]);
      double di = 3.0 * ir2 * (d0 * mi[0] + d1 * mi[1] + d2 * mi[2]);
      hx += g * (dj * d0 - mj[0]);
      hy += g * (dj * d1 - mj[1]);
      hz += g * (dj * d2 - mj[2]);
      hout[3 * j] += g * (di * d0 - mi[0]);
      hout[3 * j + 1] += g * (di * d1 - mi[1]);
      hout[3 * j + 2] += g * (di * d2 - mi[2]);
    }
    a[0] = hx;
    a[1] = hy;
    a[2] = hz;
  }
}

/* Induced field at every bead of block [s, e) from the moments mu:
 * hout_i = sum_{j != i} T_ij mu_j (the sum in eq. 4), each pair once. */
static void induced_field(const ms__mag *m, size_t s, size_t e, const double *mu, double *hout) {
  memset(hout + 3 * s, 0, 3 * (e - s) * sizeof(double));
  memset(m->acc + 3 * s, 0, 3 * (e - s) * sizeof(double));
  mag_ctx t = {m->x, mu, hout, m->acc, 1.0 / (4.0 * M_PI)};
  ms__pair_tiles(s, e, MAG_OMP_MIN, field_tile, &t);
  for (size_t k = 3 * s; k < 3 * e; k++) hout[k] += m->acc[k];
}

/* out = (I - S T S) v on block [s, e); uses z as scratch. */
static void apply_B(const ms__mag *m, size_t s, size_t e, const double *v, double *out) {
  double *z = m->z;
  for (size_t i = s; i < e; i++)
    for (int k = 0; k < 3; k++) z[3 * i + k] = m->sq[i] * v[3 * i + k];
  induced_field(m, s, e, z, out);
  for (size_t i = s; i < e; i++)
    for (int k = 0; k < 3; k++) out[3 * i + k] = v[3 * i + k] - m->sq[i] * out[3 * i + k];
}

/* sum over the block [s, e) of a . b */
static double dot_range(const double *a, const double *b, size_t s, size_t e) {
  return ms__dot(3 * (e - s), a + 3 * s, b + 3 * s);
}

/* Conjugate gradients on block [s, e), from the warm start in w. The true
 * residual is recomputed at apparent convergence, so that drift of the
 * recursive residual cannot end the iteration early. */
static ms_status solve_cg(ms__mag *m, size_t s, size_t e, int *iters) {
  double *w = m->w, *b = m->b, *r = m->r, *p = m->p, *q = m->q;
  double bn = sqrt(dot_range(b, b, s, e));
  if (bn == 0) {
    for (size_t i = 3 * s; i < 3 * e; i++) w[i] = 0;
    return MS_OK;
  }
  double tol = m->par.iter_tol * bn;
  int it = 0;
  for (;;) {
    apply_B(m, s, e, w, q);
    for (size_t i = 3 * s; i < 3 * e; i++) r[i] = b[i] - q[i];
    double rr = dot_range(r, r, s, e);
    if (!isfinite(rr)) return ms__fail(m->msg, MS_ERR_NONFINITE, "magnetic CG residual is not finite");
    if (sqrt(rr) <= tol) break;
    if (it >= m->par.iter_max)
      return ms__fail(m->msg, MS_ERR_NOCONV,
                      "magnetic CG: relative residual %.3g > iter_tol %.3g after %d iterations",
                      sqrt(rr) / bn, m->par.iter_tol, it);
    for (size_t i = 3 * s; i < 3 * e; i++) p[i] = r[i];
    while (it < m->par.iter_max) {
      apply_B(m, s, e, p, q);
      double pq = dot_range(p, q, s, e);
      it++;
      if (!(pq > 0))
        return ms__fail(m->msg, MS_ERR_NOCONV,
                        "magnetic CG: p.Bp = %.3g <= 0, the dipole system is not positive "
                        "definite (chi too large for this configuration); use the dense solver",
                        pq);
      double al = rr / pq;
      for (size_t i = 3 * s; i < 3 * e; i++) {
        w[i] += al * p[i];
        r[i] -= al * q[i];
      }
      double rn = dot_range(r, r, s, e);
      if (sqrt(rn) <= tol) break;
      double be = rn / rr;
      for (size_t i = 3 * s; i < 3 * e; i++) p[i] = r[i] + be * p[i];
      rr = rn;
    }
  }
  *iters += it;
  return MS_OK;
}

/* Assembles the lower triangle of I - S T S for block [s, e) into A
 * (column-major, leading dimension n3) and returns its 1-norm. */
static double assemble(ms__mag *m, size_t s, size_t e, int n3) {
  double *A = m->A, *cs = m->z; /* column sums of |B| in z */
  const double c = 1.0 / (4.0 * M_PI);
  size_t ld = (size_t)n3;
  for (int i = 0; i < n3; i++) cs[i] = 1.0;
  for (size_t i = s; i < e; i++) {
    size_t ci = 3 * (i - s);
    for (int a = 0; a < 3; a++)
      for (int bb = a; bb < 3; bb++) A[(ci + bb) + (ci + a) * ld] = (a == bb) ? 1.0 : 0.0;
    for (size_t j = i + 1; j < e; j++) {
      size_t cj = 3 * (j - s);
      double d[3] = {m->x[3 * j] - m->x[3 * i], m->x[3 * j + 1] - m->x[3 * i + 1],
                     m->x[3 * j + 2] - m->x[3 * i + 2]};
      double ir2 = 1.0 / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      double g = c * ir2 * sqrt(ir2) * m->sq[i] * m->sq[j];
      for (int a = 0; a < 3; a++)
        for (int bb = 0; bb < 3; bb++) {
          /* row cj+a (bead j), column ci+bb (bead i): -s_i s_j T_ji */
          double t = -g * (3.0 * ir2 * d[a] * d[bb] - (a == bb ? 1.0 : 0.0));
          A[(cj + a) + (ci + bb) * ld] = t;
          cs[ci + bb] += fabs(t);
          cs[cj + a] += fabs(t);
        }
    }
  }
  double nrm = 0;
  for (int i = 0; i < n3; i++)
    if (cs[i] > nrm) nrm = cs[i];
  return nrm;
}

/* Dense symmetric solve of block [s, e): Cholesky, or Bunch-Kaufman when
 * the system is indefinite; the solution replaces w. */
static ms_status solve_dense(ms__mag *m, size_t s, size_t e, int *indef) {
  int n3 = (int)(3 * (e - s)), one = 1, info = 0;
  double *rhs = m->w + 3 * s;
  for (int i = 0; i < n3; i++) rhs[i] = m->b[3 * s + (size_t)i];
  double anorm = assemble(m, s, e, n3), rcond = 0;
  /* B = I - E with |E|_1 = anorm - 1 (unit diagonal, zero within a bead's
   * block): if that is < 1 the Neumann series bounds |B^-1|_1 <= 1/(2 - anorm),
   * so rcond >= (2 - anorm)/anorm without the O(n^2) estimator, which costs
   * twice the factorisation at swimmer sizes. */
  double rbound = anorm < 2 ? (2 - anorm) / anorm : 0;
  dpotrf_("L", &n3, m->A, &n3, &info);
  if (info == 0) {
    rcond = rbound;
    if (rbound < m->par.rcond_min)
      dpocon_("L", &n3, m->A, &n3, &anorm, &rcond, m->work, m->iwork, &info);
    if (info == 0 && rcond >= m->par.rcond_min) dpotrs_("L", &n3, &one, m->A, &n3, rhs, &n3, &info);
  } else if (info > 0) {
    /* Not positive definite: the induced dipoles are past the polarisation
     * catastrophe of a point-dipole cluster; the stationary point still
     * exists unless B is singular. */
    *indef = 1;
    assemble(m, s, e, n3);
    info = 0;
    dsytrf_("L", &n3, m->A, &n3, m->ipiv, m->work, &m->lwork, &info);
    if (info > 0)
      return ms__fail(m->msg, MS_ERR_LINALG,
                      "magnetic dipole system is singular (dsytrf pivot %d is zero)", info);
    if (info == 0) dsycon_("L", &n3, m->A, &n3, m->ipiv, &anorm, &rcond, m->work, m->iwork, &info);
    if (info == 0 && rcond >= m->par.rcond_min)
      dsytrs_("L", &n3, &one, m->A, &n3, m->ipiv, rhs, &n3, &info);
  }
  if (info != 0)
    return ms__fail(m->msg, MS_ERR_LINALG, "magnetic dense solve: LAPACK info = %d", info);
  if (!(rcond >= m->par.rcond_min))
    return ms__fail(m->msg, MS_ERR_LINALG,
                    "magnetic dipole system is singular to working precision: rcond %.3g < "
                    "rcond_min %.3g (chi too large for this configuration)",
                    rcond, m->par.rcond_min);
  return MS_OK;
}

static void force_tile(void *ctx, size_t i0, size_t i1, size_t j0, size_t j1) {
  const mag_ctx *t = ctx;
  const double c = t->c, *x = t->x, *mu = t->mu;
  double *f = t->out;
  for (size_t i = i0; i < i1; i++) {
    const double *xi = x + 3 * i, *mi = mu + 3 * i;
    double *a = t->acc + 3 * i;
    double fx = a[0], fy = a[1], fz = a[2];
    for (size_t j = j0 > i + 1 ? j0 : i + 1; j < j1; j++) {
      const double *xj = x + 3 * j, *mj = mu + 3 * j;
      double d0 = xi[0] - xj[0], d1 = xi[1] - xj[1], d2 = xi[2] - xj[2];
      double ir2 = 1.0 / (d0 * d0 + d1 * d1 + d2 * d2);
      double ir = sqrt(ir2);
      double k = c * ir2 * ir2 * ir; /* 3 mu0 / (4 pi r^5) */
      double mid = d0 * mi[0] + d1 * mi[1] + d2 * mi[2];
      double mjd = d0 * mj[0] + d1 * mj[1] + d2 * mj[2];
      double mm = mi[0] * mj[0] + mi[1] * mj[1] + mi[2] * mj[2];
      double rad = mm - 5.0 * mid * mjd * ir2;
      double g0 = k * (mid * mj[0] + mjd * mi[0] + rad * d0);
      double g1 = k * (mid * mj[1] + mjd * mi[1] + rad * d1);
      double g2 = k * (mid * mj[2] + mjd * mi[2] + rad * d2);
      fx += g0;
      fy += g1;
      fz += g2;
      f[3 * j] -= g0;
      f[3 * j + 1] -= g1;
      f[3 * j + 2] -= g2;
    }
    a[0] = fx;
    a[1] = fy;
    a[2] = fz;
  }
}

/* Force on bead i from bead j, eq. (5) with m held fixed, added to fi and
 * subtracted from fj (Newton's third law, docs/model.md#magnetics). */
static void pair_forces(const ms__mag *m, const double *mu, double mu0, double *f) {
  for (size_t b = 0; b < m->nblk; b++) {
    size_t s = m->blk[b], e = m->blk[b + 1];
    memset(m->acc + 3 * s, 0, 3 * (e - s) * sizeof(double));
    mag_ctx t = {m->x, mu, f, m->acc, 3.0 * mu0 / (4.0 * M_PI)};
    ms__pair_tiles(s, e, MAG_OMP_MIN, force_tile, &t);
    for (size_t k = 3 * s; k < 3 * e; k++) f[k] += m->acc[k];
  }
}

ms_status ms__mag_forces(ms__mag *m, const double *pos, const double H[3], double mu0,
                         double *force) {
  return ms__mag_forces_ext(m, pos, H, NULL, NULL, mu0, force);
}

ms_status ms__mag_forces_ext(ms__mag *m, const double *pos, const double H[3], const double *Hext,
                             const double *Gext, double mu0, double *force) {
  if (!m) return MS_ERR_NULL;
  if (!pos || !H || !force) return ms__fail(m->msg, MS_ERR_NULL, "magnetics: NULL argument");
  if (!ms__finite3(H)) return ms__fail(m->msg, MS_ERR_NONFINITE, "applied field H is not finite");
  if (!isfinite(mu0)) return ms__fail(m->msg, MS_ERR_NONFINITE, "mu0 is not finite");
  if (!(mu0 > 0)) return ms__fail(m->msg, MS_ERR_INVALID, "mu0 = %g must be > 0", mu0);
  for (size_t i = 0; i < m->np; i++)
    if (!ms__finite3(pos + 3 * i))
      return ms__fail(m->msg, MS_ERR_NONFINITE, "position of particle %zu is not finite", i);
  const size_t nm = m->nm;
  for (size_t i = 0; i < nm; i++)
    for (int k = 0; k < 3; k++) m->x[3 * i + k] = pos[3 * m->idx[i] + k];
  /* Point dipoles of touching beads are outside the model (docs/model.md#magnetics);
   * only pairs that interact are checked. */
  for (size_t b = 0; b < m->nblk; b++)
    for (size_t i = m->blk[b]; i < m->blk[b + 1]; i++)
      for (size_t j = i + 1; j < m->blk[b + 1]; j++) {
        double d[3] = {m->x[3 * i] - m->x[3 * j], m->x[3 * i + 1] - m->x[3 * j + 1],
                       m->x[3 * i + 2] - m->x[3 * j + 2]};
        double r2 = ms__dot3(d, d), sum = m->rad[i] + m->rad[j];
        if (r2 <= sum * sum) {
          size_t u = m->idx[i] < m->idx[j] ? m->idx[i] : m->idx[j];
          size_t v = m->idx[i] < m->idx[j] ? m->idx[j] : m->idx[i];
          return ms__fail(m->msg, MS_ERR_OVERLAP,
                          "magnetic beads %zu and %zu touch or overlap: distance %.6g <= "
                          "a_%zu + a_%zu = %.6g",
                          u, v, sqrt(r2), u, v, sum);
        }
      }

  int dense = m->par.solver == MS__MAG_DENSE ||
              (m->par.solver == MS__MAG_AUTO && m->use_dense);
  int iters = 0, indef = 0;
  for (size_t i = 0; i < nm; i++)
    for (int k = 0; k < 3; k++) {
      m->b[3 * i + k] = m->sq[i] * (H[k] + (Hext ? Hext[3 * m->idx[i] + k] : 0.0));
      /* warm start: the last solution plus the non-interacting response to
       * the change of field; on the first call the non-interacting moments */
      m->w[3 * i + k] = m->have_y ? m->y[3 * i + k] + m->sq[i] * (H[k] - m->Hy[k]) : m->b[3 * i + k];
    }
  for (size_t b = 0; b < m->nblk; b++) {
    ms_status st = dense ? solve_dense(m, m->blk[b], m->blk[b + 1], &indef)
                         : solve_cg(m, m->blk[b], m->blk[b + 1], &iters);
    if (st != MS_OK) return st;
  }
  /* moments m = S y (into p), then forces into f */
  double *mu = m->p;
  for (size_t i = 0; i < nm; i++)
    for (int k = 0; k < 3; k++) mu[3 * i + k] = m->sq[i] * m->w[3 * i + k];
  memset(m->f, 0, 3 * nm * sizeof(double));
  pair_forces(m, mu, mu0, m->f);
  if (Gext) /* eq. (5) in the external field: mu0 (m . grad) H_ext */
    for (size_t i = 0; i < nm; i++) {
      const double *g = Gext + 9 * m->idx[i];
      for (int b = 0; b < 3; b++)
        m->f[3 * i + b] += mu0 * (mu[3 * i] * g[b] + mu[3 * i + 1] * g[3 + b] + mu[3 * i + 2] * g[6 + b]);
    }
  if (!ms__all_finite(mu, 3 * nm) || !ms__all_finite(m->f, 3 * nm))
    return ms__fail(m->msg, MS_ERR_NONFINITE,
                    "magnetic moments or forces overflow (field %g too strong?)", ms__norm3(H));

  /* Success: commit. Non-magnetic entries of mom and htot stay zero. */
  memset(force, 0, 3 * m->np * sizeof(double));
  for (size_t i = 0; i < nm; i++) {
    size_t j = m->idx[i];
    for (int k = 0; k < 3; k++) {
      force[3 * j + k] = m->f[3 * i + k];
      m->mom[3 * j + k] = mu[3 * i + k];
      m->htot[3 * j + k] = m->w[3 * i + k] / m->sq[i]; /* eq. (3): H_tot = m / alpha */
    }
  }
  memcpy(m->y, m->w, 3 * nm * sizeof(double));
  m->have_y = 1;
  for (int k = 0; k < 3; k++) m->Hy[k] = H[k];
  m->last_solver = nm == 0 ? MS__MAG_AUTO : (dense ? MS__MAG_DENSE : MS__MAG_ITERATIVE);
  m->last_iter = iters;
  m->last_indef = indef;
  m->msg[0] = '\0';
  return MS_OK;
}

const double *ms__mag_moments(const ms__mag *m) { return m ? m->mom : NULL; }

const double *ms__mag_total_field(const ms__mag *m) { return m ? m->htot : NULL; }

double ms__mag_energy(const ms__mag *m, const double H[3], double mu0) {
  if (!m || !H) return NAN;
  double e = 0;
  for (size_t i = 0; i < m->nm; i++) e += ms__dot3(m->mom + 3 * m->idx[i], H);
  return -0.5 * mu0 * e;
}

ms__mag_solver ms__mag_last_solver(const ms__mag *m) { return m ? m->last_solver : MS__MAG_AUTO; }

int ms__mag_last_iterations(const ms__mag *m) { return m ? m->last_iter : 0; }

int ms__mag_last_indefinite(const ms__mag *m) { return m ? m->last_indef : 0; }

size_t ms__mag_warm_pieces(ms__mag *m, void *ptr[3], size_t bytes[3]) {
  int dense = m->par.solver == MS__MAG_DENSE || (m->par.solver == MS__MAG_AUTO && m->use_dense);
  if (dense || m->nm == 0) return 0;
  ptr[0] = m->y;
  bytes[0] = 3 * m->nm * sizeof(double);
  ptr[1] = m->Hy;
  bytes[1] = sizeof m->Hy;
  ptr[2] = &m->have_y;
  bytes[2] = sizeof m->have_y;
  return 3;
}

int ms__mag_warm_valid(const ms__mag *m) {
  if (m->have_y != 0 && m->have_y != 1) return 0;
  if (!ms__finite3(m->Hy)) return 0;
  for (size_t i = 0; i < 3 * m->nm; i++)
    if (!isfinite(m->y[i])) return 0;
  return 1;
}

const char *ms__mag_error(const ms__mag *m) { return m ? m->msg : "magnetics handle is NULL"; }
