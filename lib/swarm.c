/* The clustered path: clusters stepped apart, coupled by sampled far
 * fields extrapolated in time (swarm.h, docs/swarm.md#stepping). */
#include "swarm.h"

#include "fcm_far.h"
#include "fcm_kernels.h"
#include "fcm_unbounded.h"
#include "fluid_internal.h"
#include "lapack.h"
#include "group_tree.h"
#include "harmonic.h"
#include "mag_far.h"
#include "near_pairs.h"
#include "stepper_internal.h"
#include "swimmer_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HMAX 4 /* samples kept: extrapolation of order <= 3 */
/* The coupling error of an interval with fixed steps (tol = 0) and no
 * coupling_tol: the default adaptive tol's. */
#define MS_SWARM_TOL_FIXED 3e-5

typedef struct cluster {
  struct ms__swarm *owner;
  size_t nsw, np;
  ms_swimmer **sw; /* its swimmers, borrowed */
  size_t *gidx;    /* np: the scene index of each of its particles */
  ms_fluid *fluid;
  ms_stepper *st;
  void *save; /* its state at the start of an interval */
  size_t save_len;
  double *f, *tq, *m, *S9, *vel, *rot; /* np x 3, 3, 3, 9, 3, 3 */
  double *cpos;                        /* np x 3: its positions (full level) */
  ms_status status;                    /* of its part of the last parallel loop */
} cluster;

struct ms__swarm {
  ms_stepper_params sp;
  ms_path_params wp;
  ms_fluid_params fp;
  const ms_field *field;
  size_t nswim, np;
  ms_swimmer **sw;
  size_t *first;   /* nswim + 1 */
  double *radius;  /* np */
  int *swimmer_of; /* np */
  int *group;      /* np: the cluster of each particle */
  int *label;      /* nswim: the cluster of each swimmer */
  size_t ncl;
  cluster *cl;
  double t, period;
  double h_next; /* the next coupling interval (the controller's) */
  double h_max;  /* coupling_interval periods (INFINITY for 0) */
  double tol;    /* the coupling error an interval may make */
  double min_radius;
  uint64_t rejected; /* intervals taken again smaller */
  /* the samples: scene arrays */
  double *pos, *force, *torque, *mom, *s5;
  double *vel, *rot, *e5, *H, *G;
  double *s6; /* 6np: the newest sample packed as the history */
  int nh;    /* samples in the history */
  int q_cur; /* the extrapolation order of the interval under way */
  double th[HMAX];
  double *hw[HMAX], *hH[HMAX], *hG[HMAX]; /* 6np, 3np, 9np each */
  ms__gtree *tree;
  ms__fcm_far *far;
  ms__mag_far *mfar;
  ms__near *near;
  double *Muu, *D, *W, *b; /* full level: the largest cluster's mobility blocks */
  ms_path_profile prof;
  size_t c0, c1; /* the clusters this process advances (ms__swarm_distribute) */
  ms__swarm_share_fn share;
  void *share_ctx;
  char msg[MS_MSG_LEN];
};

static void cluster_free(cluster *c) {
  ms__stepper_free(c->st);
  ms_fluid_destroy(c->fluid);
  free(c->sw);
  free(c->gidx);
  free(c->save);
  double *b[] = {c->f, c->tq, c->m, c->S9, c->vel, c->rot, c->cpos};
  for (size_t k = 0; k < sizeof b / sizeof b[0]; k++) free(b[k]);
  memset(c, 0, sizeof *c);
}

void ms__swarm_destroy(ms__swarm *w) {
  if (!w) return;
  for (size_t c = 0; c < w->ncl; c++) cluster_free(&w->cl[c]);
  free(w->cl);
  ms__gtree_destroy(w->tree);
  ms__fcm_far_destroy(w->far);
  ms__mag_far_destroy(w->mfar);
  ms__near_destroy(w->near);
  double *b[] = {w->radius, w->pos, w->force, w->torque, w->mom, w->s5, w->vel, w->rot,
                 w->e5,     w->H,   w->G,     w->Muu,    w->D,   w->W,  w->b, w->s6};
  for (size_t k = 0; k < sizeof b / sizeof b[0]; k++) free(b[k]);
  for (int k = 0; k < HMAX; k++) {
    free(w->hw[k]);
    free(w->hH[k]);
    free(w->hG[k]);
  }
  free(w->sw);
  free(w->first);
  free(w->swimmer_of);
  free(w->group);
  free(w->label);
  free(w);
}

/* Lagrange weights c[0..q] of the samples h0 .. h0 + q of the history
 * for the value at t. */
static void lagrange(const ms__swarm *w, int h0, int q, double t, double c[HMAX]) {
  for (int k = 0; k <= q; k++) {
    double v = 1.0;
    for (int j = 0; j <= q; j++)
      if (j != k) v *= (t - w->th[h0 + j]) / (w->th[h0 + k] - w->th[h0 + j]);
    c[k] = v;
  }
}

/* Weights of the interval under way (order q_cur from the newest sample);
 * returns the samples used. */
static int weights(const ms__swarm *w, double t, double c[HMAX]) {
  lagrange(w, 0, w->q_cur, t, c);
  return w->q_cur + 1;
}

/* The forcing of a cluster (ms__ext_fn): the extrapolated samples at its
 * particles. */
static ms_status cluster_forcing(void *ctx, double t, double *wv, double *H, double *G) {
  const cluster *c = ctx;
  const ms__swarm *w = c->owner;
  double cw[HMAX] = {0};
  const int q = weights(w, t, cw);
  for (size_t k = 0; k < c->np; k++) {
    const size_t i = c->gidx[k];
    for (int e = 0; wv && e < 6; e++) {
      double v = 0.0;
      for (int h = 0; h < q; h++) v += cw[h] * w->hw[h][6 * i + e];
      wv[6 * k + e] = v;
    }
    for (int e = 0; H && e < 3; e++) {
      double v = 0.0;
      for (int h = 0; h < q; h++) v += cw[h] * w->hH[h][3 * i + e];
      H[3 * k + e] = v;
    }
    for (int e = 0; G && e < 9; e++) {
      double v = 0.0;
      for (int h = 0; h < q; h++) v += cw[h] * w->hG[h][9 * i + e];
      G[9 * k + e] = v;
    }
  }
  return MS_OK;
}

static ms_status make_cluster(ms__swarm *w, size_t id, cluster *c) {
  c->owner = w;
  c->nsw = 0;
  for (size_t s = 0; s < w->nswim; s++) c->nsw += (size_t)w->label[s] == id;
  c->sw = malloc((c->nsw ? c->nsw : 1) * sizeof(ms_swimmer *)); /* never 0: labels are dense */
  if (!c->sw) return ms__fail(w->msg, MS_ERR_NOMEM, "cluster %zu: out of memory", id);
  size_t k = 0;
  c->np = 0;
  for (size_t s = 0; s < w->nswim; s++)
    if ((size_t)w->label[s] == id) {
      c->sw[k++] = w->sw[s];
      c->np += w->first[s + 1] - w->first[s];
    }
  const size_t n = c->np ? c->np : 1; /* never 0: a swimmer has particles */
  c->gidx = malloc(n * sizeof *c->gidx);
  c->f = malloc(3 * n * sizeof(double));
  c->tq = malloc(3 * n * sizeof(double));
  c->m = malloc(3 * n * sizeof(double));
  c->S9 = malloc(9 * n * sizeof(double));
  c->vel = malloc(3 * n * sizeof(double));
  c->rot = malloc(3 * n * sizeof(double));
  c->cpos = malloc(3 * n * sizeof(double));
  if (!c->gidx || !c->f || !c->tq || !c->m || !c->S9 || !c->vel || !c->rot || !c->cpos)
    return ms__fail(w->msg, MS_ERR_NOMEM, "cluster %zu: out of memory", id);
  k = 0;
  for (size_t s = 0; s < w->nswim; s++)
    if ((size_t)w->label[s] == id)
      for (size_t i = w->first[s]; i < w->first[s + 1]; i++) c->gidx[k++] = i;
  char m[MS_MSG_LEN] = "";
  ms_status st = ms_fluid_create_for_swimmers(&w->fp, c->sw, c->nsw, &c->fluid);
  if (st != MS_OK) return ms__fail(w->msg, st, "cluster %zu: its fluid: %s", id, ms_strerror(st));
  const ms__create_opts o = {cluster_forcing, c, 0};
  st = ms__stepper_create_dense(&w->sp, &o, c->sw, c->nsw, w->field, c->fluid, &c->st, m);
  if (st != MS_OK) return ms__fail(w->msg, st, "cluster %zu: %s", id, m);
  c->save_len = ms_stepper_state_size(c->st);
  c->save = malloc(c->save_len);
  return c->save ? MS_OK : ms__fail(w->msg, MS_ERR_NOMEM, "cluster %zu: out of memory", id);
}

static double *alloc0(size_t n, int *fail) {
  double *p = calloc(n ? n : 1, sizeof(double));
  if (!p) *fail = 1;
  return p;
}

/* Positions of the scene from the swimmers. */
static void gather_positions(ms__swarm *w) {
  for (size_t s = 0; s < w->nswim; s++)
    ms_swimmer_get_positions(w->sw[s], w->pos + 3 * w->first[s],
                             3 * (w->first[s + 1] - w->first[s]));
}

/* Full level: the clusters' stresslets also answer the strain rate of the
 * others' flow (eq. 16 with the far -E rows e5 on the right): the change
 * -M_SS^-1 e5 of its stresslets moves the cluster's own particles by
 * -M_US M_SS^-1 e5, added to the far flow (docs/swarm.md#stepping). */
static ms_status strain_response(ms__swarm *w) {
  for (size_t c = 0; c < w->ncl; c++) {
    cluster *cl = &w->cl[c];
    const ms__unbounded *u = ms__fluid_unbounded(cl->fluid);
    for (size_t k = 0; k < cl->np; k++)
      memcpy(cl->cpos + 3 * k, w->pos + 3 * cl->gidx[k], 3 * sizeof(double));
    ms__unbounded_assemble_full(u, cl->cpos, w->Muu, w->D, w->W);
    ms_status st = ms__unbounded_factor(u, w->D, w->msg);
    if (st != MS_OK) return st;
    const int ls = (int)(5 * cl->np), lu = (int)(6 * cl->np), one = 1;
    for (size_t k = 0; k < cl->np; k++)
      for (int e = 0; e < 5; e++) w->b[5 * k + e] = -w->e5[5 * cl->gidx[k] + e];
    int info = 0;
    dpotrs_("L", &ls, &one, w->D, &ls, w->b, &ls, &info);
    if (info != 0) return ms__fail(w->msg, MS_ERR_LINALG, "cluster %zu: stresslet solve", c);
    const double pone = 1.0, zero = 0.0;
    double *dy = w->Muu; /* scratch: 6 np_c */
    dgemv_("T", &ls, &lu, &pone, w->W, &ls, w->b, &one, &zero, dy, &one);
    for (size_t k = 0; k < cl->np; k++)
      for (int e = 0; e < 3; e++) {
        w->vel[3 * cl->gidx[k] + e] += dy[6 * k + e];
        w->rot[3 * cl->gidx[k] + e] += dy[6 * k + 3 + e];
      }
  }
  return MS_OK;
}

/* The first cluster whose part of the last parallel loop failed, ncl if
 * none: each thread writes its clusters' status, so no lock is needed (a
 * named OpenMP critical section is a global symbol of the library). */
static size_t first_failed(const ms__swarm *w) {
  for (size_t c = 0; c < w->ncl; c++)
    if (w->cl[c].status != MS_OK) return c;
  return w->ncl;
}

/* The sample at the clusters' current time: each cluster's forces, torques,
 * moments (and stresslets at the full level) at its state, then the far
 * fields they give the other clusters, into the scene arrays (vel, rot, H,
 * G); the history is not touched (commit appends them). */
static ms_status sample(ms__swarm *w) {
  double c0 = ms__clock();
  gather_positions(w);
  const int full = w->fp.level == MS_FCM_FULL;
  MS__OMP(parallel for schedule(dynamic, 1) if(w->ncl > 1))
  for (size_t c = w->c0; c < w->c1; c++) {
    cluster *cl = &w->cl[c];
    ms_evaluation ev = {cl->f, cl->tq, cl->m, NULL, NULL, full ? cl->S9 : NULL};
    cl->status = ms_stepper_evaluate(cl->st, &ev, cl->np);
  }
  size_t first_bad = first_failed(w);
  ms_status first_st = first_bad < w->ncl ? w->cl[first_bad].status : MS_OK;
  if (first_st != MS_OK)
    ms__fail(w->msg, first_st, "cluster %zu at t = %.17g: %s", first_bad, w->t,
             ms_stepper_last_error(w->cl[first_bad].st));
  for (size_t c = w->c0; c < w->c1 && first_st == MS_OK; c++) {
    const cluster *cl = &w->cl[c];
    for (size_t k = 0; k < cl->np; k++) {
      const size_t i = cl->gidx[k];
      for (int e = 0; e < 3; e++) {
        w->force[3 * i + e] = cl->f[3 * k + e];
        w->torque[3 * i + e] = cl->tq[3 * k + e];
        w->mom[3 * i + e] = cl->m[3 * k + e];
      }
      if (full) ms__fcm_sym_to5(cl->S9 + 9 * k, w->s5 + 5 * i);
    }
  }
  double *const arrays[4] = {w->force, w->torque, w->mom, w->s5};
  if (w->share) first_st = w->share(w->share_ctx, first_st, w->msg, arrays);
  if (first_st != MS_OK) return first_st;
  double c1 = ms__clock();
  w->prof.sample += c1 - c0;
  ms_status st = ms__gtree_build(w->tree, w->pos, w->radius, w->group, w->ncl);
  if (st == MS_OK)
    st = ms__fcm_far_eval(w->far, w->tree, w->pos, w->group, w->force, w->torque, w->s5, w->vel,
                          w->rot, full ? w->e5 : NULL, w->msg);
  if (st == MS_OK && w->sp.magnetic_cross_coupling)
    st = ms__mag_far_eval(w->mfar, w->tree, w->pos, w->group, w->mom, w->H, w->G, w->msg);
  if (st == MS_OK && full) st = strain_response(w);
  if (st != MS_OK) {
    char why[MS_MSG_LEN];
    snprintf(why, sizeof why, "%s", w->msg);
    w->prof.far += ms__clock() - c1;
    return ms__fail(w->msg, st, "far field at t = %.17g: %s", w->t, why);
  }
  w->prof.far += ms__clock() - c1;
  return MS_OK;
}

/* The sample appended to the history at time t. */
static void commit(ms__swarm *w, double t) {
  /* shift the history and append */
  if (w->nh == HMAX) w->nh--;
  double *ow = w->hw[HMAX - 1], *oH = w->hH[HMAX - 1], *oG = w->hG[HMAX - 1];
  for (int k = HMAX - 1; k > 0; k--) {
    w->hw[k] = w->hw[k - 1];
    w->hH[k] = w->hH[k - 1];
    w->hG[k] = w->hG[k - 1];
    w->th[k] = w->th[k - 1];
  }
  w->hw[0] = ow;
  w->hH[0] = oH;
  w->hG[0] = oG;
  w->th[0] = t;
  ms__pack6(w->np, w->vel, w->rot, ow);
  if (w->sp.magnetic_cross_coupling) {
    memcpy(oH, w->H, 3 * w->np * sizeof(double));
    memcpy(oG, w->G, 9 * w->np * sizeof(double));
  }
  w->nh++;
  w->prof.couplings++;
}

/* The coupling error of an interval [t0, t0 + h] of order q: the flow an
 * extrapolation of order q through the samples h0 .. h0 + q of the history
 * gives at t_end against the flow sam (6 per particle: the velocities,
 * then the rotation rates, as the history). The extrapolation of order q
 * errs as (t - t0)^(q+1), so the positions it moved err by about 1/(q+2)
 * of the end difference times h: in bead radii for a velocity (the
 * smallest radius), in radians for a rotation rate, as the steppers' tol. */
static double order_error(const ms__swarm *w, int h0, int q, double t_end, double h,
                          const double *sam) {
  double cw[HMAX] = {0};
  lagrange(w, h0, q, t_end, cw);
  double worst = 0.0;
  for (size_t i = 0; i < w->np; i++)
    for (int e = 0; e < 6; e++) {
      double v = 0.0;
      for (int k = 0; k <= q; k++) v += cw[k] * w->hw[h0 + k][6 * i + e];
      const double d = fabs(v - sam[6 * i + e]) / (e < 3 ? w->min_radius : 1.0);
      if (d > worst) worst = d;
    }
  return worst * h / (q + 2);
}

/* The controller's factor for the next interval from this one's error,
 * 0.9 (tol / err)^(1/(q+2)), in [0.2, 2]. */
static double interval_factor(double err, double tol, int q) {
  if (!(err > 0)) return 2.0;
  double f = 0.9 * pow(tol / err, 1.0 / (q + 2));
  return f < 0.2 ? 0.2 : f > 2.0 ? 2.0 : f;
}

/* The order of the next interval, from the history just committed (the
 * newest sample against the extrapolations of every order through the
 * older ones, as if the last interval had been taken at that order): the
 * order, at most `extrapolation`, whose controller allows the longest
 * next interval, the lower one on a tie. Samples whose history is not
 * smooth in time (the start's initial layer, where the clusters' forces
 * relax fast) favour a low order, smooth ones a high one. A function of
 * the history only, so a restored checkpoint picks the same order; *f
 * is the controller's factor at that order. */
static int choose_order(const ms__swarm *w, double *f) {
  int best = 0;
  *f = 2.0;
  if (w->nh < 2) return 0;
  const double h = w->th[0] - w->th[1];
  const int qmax = w->nh - 2 < w->wp.extrapolation ? w->nh - 2 : w->wp.extrapolation;
  for (int q = 0; q <= qmax; q++) {
    const double fq = interval_factor(order_error(w, 1, q, w->th[0], h, w->hw[0]), w->tol, q);
    if (q == 0 || fq > *f) {
      best = q;
      *f = fq;
    }
  }
  return best;
}

/* The scene's flat arrays that the clustering needs: particle offsets,
 * radii, owners and positions (the caller frees them). */
static ms_status flatten(ms_swimmer *const *sw, size_t nswim, size_t **first, double **radius,
                         int **owner, double **pos) {
  *first = malloc((nswim + 1) * sizeof **first);
  if (!*first) return MS_ERR_NOMEM;
  (*first)[0] = 0;
  for (size_t s = 0; s < nswim; s++) (*first)[s + 1] = (*first)[s] + sw[s]->np;
  const size_t n = (*first)[nswim];
  *radius = malloc(n * sizeof **radius);
  *owner = malloc(n * sizeof **owner);
  *pos = malloc(3 * n * sizeof **pos);
  if (!*radius || !*owner || !*pos) return MS_ERR_NOMEM;
  for (size_t s = 0; s < nswim; s++) {
    ms_swimmer_get_positions(sw[s], *pos + 3 * (*first)[s], 3 * sw[s]->np);
    for (size_t i = (*first)[s]; i < (*first)[s + 1]; i++) {
      (*radius)[i] = ms__swimmer_radius(sw[s], i - (*first)[s]);
      (*owner)[i] = (int)s;
    }
  }
  return MS_OK;
}

/* The bytes of a cluster's fluid: the unbounded backend's vectors, and its
 * dense stresslet workspaces at the full level up to dense_max. */
static double fluid_bytes(const ms_fluid_params *fp, double n) {
  double b = 100.0 * sizeof(double) * n;
  if (fp->level == MS_FCM_FULL && n <= (double)fp->dense_max) b += 55.0 * sizeof(double) * n * n;
  return b;
}

/* The path's own arrays per particle: the samples and their history
 * (4 x 18 + 6), the scene arrays (about 40), the clusters' copies (24),
 * the tree, the far fields' packed sources and the near pairs (bounded by
 * 100): 250 doubles; and the far fields' moments, 2 nodes a cluster, 5
 * potentials (4 of the flow, 1 magnetic) of ms__harm_count(order) each. */
#define MS_SWARM_DOUBLES_PER_PARTICLE 250.0
#define MS_SWARM_MOMENTS_PER_CLUSTER 10.0

ms_status ms__swarm_plan(const ms_stepper_params *sp, const ms_path_params *wp,
                         const ms_fluid_params *fp, ms_swimmer *const *swimmers, size_t nswim,
                         size_t *ncl, size_t *largest, double *bytes, char *msg) {
  size_t *first = NULL;
  double *radius = NULL, *pos = NULL;
  int *owner = NULL, *label = malloc(nswim * sizeof *label);
  size_t *cnp = NULL;
  ms_swimmer **members = NULL;
  ms__near *near = NULL;
  ms_status st = label ? flatten(swimmers, nswim, &first, &radius, &owner, &pos) : MS_ERR_NOMEM;
  if (st == MS_OK) st = ms__near_create(first[nswim], nswim, &near);
  if (st == MS_OK) {
    st = ms__near_clusters(near, pos, radius, owner, wp->cluster_reach, label, ncl);
    if (st != MS_OK) ms__fail(msg, st, "clustered path: a position is not finite");
  }
  if (st == MS_OK) {
    cnp = calloc(*ncl, sizeof *cnp);
    members = malloc(nswim * sizeof(ms_swimmer *));
    if (!cnp || !members) st = MS_ERR_NOMEM;
  }
  if (st == MS_OK) {
    const double n = (double)first[nswim];
    *bytes = (MS_SWARM_DOUBLES_PER_PARTICLE * n +
              MS_SWARM_MOMENTS_PER_CLUSTER * (double)*ncl * (double)ms__harm_count(wp->order)) *
             sizeof(double);
    /* the shell: the whole scene's state and right-hand side */
    ms_stepper_params shell = *sp;
    shell.method = MS_METHOD_EXPLICIT;
    *bytes += ms__stepper_dense_bytes(&shell, fp, swimmers, nswim);
    *largest = 0;
    for (size_t c = 0; c < *ncl; c++) {
      size_t k = 0;
      for (size_t s = 0; s < nswim; s++)
        if ((size_t)label[s] == c) {
          members[k++] = swimmers[s];
          cnp[c] += swimmers[s]->np;
        }
      if (cnp[c] > *largest) *largest = cnp[c];
      *bytes += ms__stepper_dense_bytes(sp, fp, members, k) + fluid_bytes(fp, (double)cnp[c]);
    }
  }
  if (st == MS_ERR_NOMEM) ms__fail(msg, st, "clustered path: out of memory");
  ms__near_destroy(near);
  free(first);
  free(radius);
  free(pos);
  free(owner);
  free(label);
  free(cnp);
  free(members);
  return st;
}

ms_status ms__swarm_create(const ms_stepper_params *sp, const ms_path_params *wp,
                           ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                           const ms_fluid_params *fp, ms__swarm **out, char *msg) {
  *out = NULL;
  ms__swarm *w = calloc(1, sizeof *w);
  if (!w) return ms__fail(msg, MS_ERR_NOMEM, "clustered path: out of memory");
  w->sp = *sp;
  w->wp = *wp;
  w->fp = *fp;
  w->field = field;
  w->nswim = nswim;
  w->period = ms_field_period(field);
  w->t = sp->t0;
  w->sw = malloc(nswim * sizeof(ms_swimmer *));
  w->label = malloc(nswim * sizeof *w->label);
  ms_status st = MS_OK;
  if (!w->sw || !w->label ||
      flatten(swimmers, nswim, &w->first, &w->radius, &w->swimmer_of, &w->pos) != MS_OK)
    goto nomem;
  memcpy(w->sw, swimmers, nswim * sizeof(ms_swimmer *));
  w->np = w->first[nswim];
  const size_t n = w->np;
  int fail = 0;
  w->force = alloc0(3 * n, &fail);
  w->torque = alloc0(3 * n, &fail);
  w->mom = alloc0(3 * n, &fail);
  w->s5 = alloc0(5 * n, &fail);
  w->vel = alloc0(3 * n, &fail);
  w->rot = alloc0(3 * n, &fail);
  w->e5 = alloc0(5 * n, &fail);
  w->H = alloc0(3 * n, &fail);
  w->G = alloc0(9 * n, &fail);
  w->s6 = alloc0(6 * n, &fail);
  for (int k = 0; k < HMAX; k++) {
    w->hw[k] = alloc0(6 * n, &fail);
    w->hH[k] = alloc0(3 * n, &fail);
    w->hG[k] = alloc0(9 * n, &fail);
  }
  w->group = malloc(n * sizeof *w->group);
  if (fail || !w->group) goto nomem;
  if (ms__near_create(n, nswim, &w->near) != MS_OK) goto nomem;
  st = ms__near_clusters(w->near, w->pos, w->radius, w->swimmer_of, wp->cluster_reach, w->label,
                         &w->ncl);
  if (st != MS_OK) {
    ms__fail(msg, st, "clustered path: a position is not finite");
    ms__swarm_destroy(w);
    return st;
  }
  for (size_t i = 0; i < n; i++) w->group[i] = w->label[w->swimmer_of[i]];
  w->c1 = w->ncl;
  w->min_radius = INFINITY;
  for (size_t i = 0; i < n; i++)
    if (w->radius[i] < w->min_radius) w->min_radius = w->radius[i];
  /* the first interval: the clusters' first step (dt, or T/1000), a 64th
   * of it with adaptive steps: with one sample the extrapolation is of
   * order 0, and a straight start's initial layer changes the flow fast
   * (measured, 16 swimmers: a first interval of T/1000 erred 500 times
   * over the default tol and was taken again 1/250 as long); the
   * controller doubles it in a few intervals where it can */
  w->h_max = wp->coupling_interval > 0 ? wp->coupling_interval * w->period : INFINITY;
  w->h_next = sp->dt > 0 ? sp->dt : w->period / 1000.0;
  if (sp->tol > 0) w->h_next /= 64.0;
  if (w->h_next > w->h_max) w->h_next = w->h_max;
  w->tol = wp->coupling_tol > 0 ? wp->coupling_tol : sp->tol > 0 ? sp->tol : MS_SWARM_TOL_FIXED;
  w->cl = calloc(w->ncl, sizeof *w->cl);
  if (!w->cl) goto nomem;
  for (size_t c = 0; c < w->ncl && st == MS_OK; c++) st = make_cluster(w, c, &w->cl[c]);
  if (st == MS_OK && fp->level == MS_FCM_FULL) {
    size_t big = 0;
    for (size_t c = 0; c < w->ncl; c++)
      if (w->cl[c].np > big) big = w->cl[c].np;
    w->Muu = alloc0(36 * big * big, &fail);
    w->D = alloc0(25 * big * big, &fail);
    w->W = alloc0(30 * big * big, &fail);
    w->b = alloc0(5 * big, &fail);
    if (fail) goto nomem;
  }
  if (st == MS_OK) st = ms__gtree_create(n, w->ncl, &w->tree);
  if (st == MS_OK)
    st = ms__fcm_far_create(n, w->radius, w->ncl, fp->level, fp->viscosity, wp->order, wp->theta,
                            &w->far, w->msg);
  if (st == MS_OK) st = ms__mag_far_create(n, w->ncl, wp->order, wp->theta, &w->mfar, w->msg);
  if (st == MS_OK) {
    /* moments only where they are cheaper than the pairs they stand for */
    ms__fcm_far_set_cheaper(w->far, 1);
    ms__mag_far_set_cheaper(w->mfar, 1);
  }
  if (st == MS_OK) st = sample(w);
  if (st == MS_OK) commit(w, w->t);
  if (st != MS_OK) {
    ms__fail(msg, st, "clustered path: %s", w->msg[0] ? w->msg : ms_strerror(st));
    ms__swarm_destroy(w);
    return st;
  }
  *out = w;
  return MS_OK;
nomem:
  ms__swarm_destroy(w);
  return ms__fail(msg, MS_ERR_NOMEM, "clustered path: out of memory");
}

static void restore_all(ms__swarm *w) {
  for (size_t c = w->c0; c < w->c1; c++)
    ms_stepper_restore(w->cl[c].st, w->cl[c].save, w->cl[c].save_len);
}

/* Advances every cluster to t_end from the last sample; on failure puts
 * them all back. */
static ms_status advance_clusters(ms__swarm *w, double t_end) {
  double c0 = ms__clock();
  for (size_t c = w->c0; c < w->c1; c++) {
    ms_status st = ms_stepper_save(w->cl[c].st, w->cl[c].save, w->cl[c].save_len);
    if (st != MS_OK) return ms__fail(w->msg, st, "cluster %zu: save failed", c);
  }
  double c1 = ms__clock();
  w->prof.other += c1 - c0;
  MS__OMP(parallel for schedule(dynamic, 1) if(w->ncl > 1))
  for (size_t c = w->c0; c < w->c1; c++)
    w->cl[c].status = ms__stepper_advance_dense(w->cl[c].st, t_end);
  size_t first_bad = first_failed(w);
  ms_status first_st = first_bad < w->ncl ? w->cl[first_bad].status : MS_OK;
  if (first_st != MS_OK)
    ms__fail(w->msg, first_st, "cluster %zu: %s", first_bad,
             ms_stepper_last_error(w->cl[first_bad].st));
  if (w->share) first_st = w->share(w->share_ctx, first_st, w->msg, NULL);
  if (first_st != MS_OK) restore_all(w);
  w->prof.clusters += ms__clock() - c1;
  return first_st;
}

/* Contacts between clusters (within one, its stepper checks). */
static ms_status check_contacts(ms__swarm *w) {
  size_t i, j;
  gather_positions(w);
  if (ms__near_first_contact(w->near, w->pos, w->radius, &i, &j) && w->group[i] != w->group[j])
    return ms__fail(w->msg, MS_ERR_OVERLAP,
                    "particles %zu (swimmer %d) and %zu (swimmer %d) of different clusters touch "
                    "at t = %.17g",
                    i, w->swimmer_of[i], j, w->swimmer_of[j], w->t);
  return MS_OK;
}

double ms__swarm_next(const ms__swarm *w) {
  return w->h_next;
}

ms_status ms__swarm_step(ms__swarm *w, double t_limit) {
  w->msg[0] = '\0';
  const double t0 = w->t, h_min = 1e-12 * w->period;
  double h = w->h_next;
  while (1) {
    const int limited = t0 + h >= t_limit;
    const double t_end = limited ? t_limit : t0 + h, hh = t_end - t0;
    ms_status st = advance_clusters(w, t_end);
    if (st != MS_OK) return st;
    w->t = t_end;
    double c0 = ms__clock();
    st = check_contacts(w);
    w->prof.other += ms__clock() - c0;
    if (st == MS_OK) st = sample(w);
    if (st != MS_OK) {
      restore_all(w);
      w->t = t0;
      gather_positions(w);
      return st;
    }
    ms__pack6(w->np, w->vel, w->rot, w->s6);
    const int q = w->q_cur;
    const double err = order_error(w, 0, q, t_end, hh, w->s6), f = interval_factor(err, w->tol, q);
    if (err <= w->tol || hh <= h_min) {
      commit(w, t_end);
      double fn;
      w->q_cur = choose_order(w, &fn);
      if (!limited || fn < 1) w->h_next = hh * fn > w->h_max ? w->h_max : hh * fn;
      return MS_OK;
    }
    /* too large a coupling error: the interval again, smaller */
    restore_all(w);
    w->t = t0;
    w->rejected++;
    h = hh * (f < 0.9 ? f : 0.9);
  }
}

/* ---- The path's state for the checkpoints: its own part (the clusters'
 * labels, time, controller, history), then every cluster's saved state,
 * each after its length. */

static size_t own_doubles(const ms__swarm *w) {
  return 2 + w->nswim + 5 + HMAX + (size_t)HMAX * 18 * w->np;
}

size_t ms__swarm_state_bytes(const ms__swarm *w) {
  size_t n = own_doubles(w) * sizeof(double);
  for (size_t c = 0; c < w->ncl; c++) n += sizeof(double) + w->cl[c].save_len;
  return n;
}

/* The own part as doubles, written to (load = 0) or read from b. */
static void own_copy(ms__swarm *w, double *b, int load) {
  size_t k = 0;
#define MS__SW(x) \
  do {            \
    if (load)     \
      (x) = b[k]; \
    else          \
      b[k] = (x); \
    k++;          \
  } while (0)
  double nh = (double)w->nh, rejected = (double)w->rejected, couplings = (double)w->prof.couplings;
  MS__SW(w->t);
  MS__SW(w->h_next);
  MS__SW(nh);
  MS__SW(rejected);
  MS__SW(couplings);
  for (int h = 0; h < HMAX; h++) MS__SW(w->th[h]);
  for (int h = 0; h < HMAX; h++) {
    for (size_t i = 0; i < 6 * w->np; i++) MS__SW(w->hw[h][i]);
    for (size_t i = 0; i < 3 * w->np; i++) MS__SW(w->hH[h][i]);
    for (size_t i = 0; i < 9 * w->np; i++) MS__SW(w->hG[h][i]);
  }
#undef MS__SW
  if (load) {
    w->nh = (int)nh;
    w->rejected = (uint64_t)rejected;
    w->prof.couplings = (uint64_t)couplings;
  }
}

void ms__swarm_save(const ms__swarm *w, unsigned char *b) {
  ms__swarm *v = (ms__swarm *)w; /* own_copy reads only when saving */
  double head[2] = {(double)w->ncl, (double)w->nswim};
  memcpy(b, head, sizeof head);
  for (size_t s = 0; s < w->nswim; s++) {
    double l = w->label[s];
    memcpy(b + (2 + s) * sizeof(double), &l, sizeof l);
  }
  double *own = malloc((own_doubles(w) - 2 - w->nswim) * sizeof(double));
  size_t off = (2 + w->nswim) * sizeof(double);
  if (own) { /* the checkpoint calls may allocate (stepper.h) */
    own_copy(v, own, 0);
    memcpy(b + off, own, (own_doubles(w) - 2 - w->nswim) * sizeof(double));
    free(own);
  }
  off = own_doubles(w) * sizeof(double);
  for (size_t c = 0; c < w->ncl; c++) {
    double len = (double)w->cl[c].save_len;
    memcpy(b + off, &len, sizeof len);
    off += sizeof len;
    ms_stepper_save(w->cl[c].st, b + off, w->cl[c].save_len);
    off += w->cl[c].save_len;
  }
}

ms_status ms__swarm_load(ms__swarm *w, const unsigned char *b, char *msg) {
  double head[2];
  memcpy(head, b, sizeof head);
  int same = head[0] == (double)w->ncl && head[1] == (double)w->nswim;
  for (size_t s = 0; same && s < w->nswim; s++) {
    double l;
    memcpy(&l, b + (2 + s) * sizeof(double), sizeof l);
    same = l == (double)w->label[s];
  }
  if (!same)
    return ms__fail(msg, MS_ERR_FORMAT,
                    "checkpoint is of another scene: its clusters of swimmers differ from this "
                    "stepper's");
  const size_t nown = own_doubles(w) - 2 - w->nswim;
  double *own = malloc(nown * sizeof(double));
  if (!own) return ms__fail(msg, MS_ERR_NOMEM, "checkpoint: out of memory");
  memcpy(own, b + (2 + w->nswim) * sizeof(double), nown * sizeof(double));
  const double nh = own[2], h_next = own[1];
  ms_status st = nh >= 1 && nh <= HMAX && h_next > 0 && isfinite(h_next) && isfinite(own[0])
                     ? MS_OK
                     : ms__fail(msg, MS_ERR_FORMAT, "checkpoint: impossible coupling history");
  /* the clusters one by one, all put back if one is refused */
  size_t off = own_doubles(w) * sizeof(double), done = 0;
  for (size_t c = 0; c < w->ncl && st == MS_OK; c++) {
    cluster *cl = &w->cl[c];
    double len;
    memcpy(&len, b + off, sizeof len);
    off += sizeof len;
    if (len != (double)cl->save_len) {
      st = ms__fail(msg, MS_ERR_FORMAT, "checkpoint: cluster %zu's state has another size", c);
      break;
    }
    ms_stepper_save(cl->st, cl->save, cl->save_len);
    st = ms_stepper_restore(cl->st, b + off, cl->save_len);
    if (st != MS_OK) {
      ms__fail(msg, st, "checkpoint: cluster %zu: %s", c, ms_stepper_last_error(cl->st));
      break;
    }
    done = c + 1;
    off += cl->save_len;
  }
  if (st == MS_OK) {
    own_copy(w, own, 1);
    double f;
    w->q_cur = choose_order(w, &f); /* as at the commit that saved it */
  } else {
    for (size_t c = 0; c < done; c++)
      ms_stepper_restore(w->cl[c].st, w->cl[c].save, w->cl[c].save_len);
  }
  gather_positions(w);
  free(own);
  return st;
}

double ms__swarm_time(const ms__swarm *w) {
  return w->t;
}
const char *ms__swarm_error(const ms__swarm *w) {
  return w->msg;
}
size_t ms__swarm_n_clusters(const ms__swarm *w) {
  return w->ncl;
}
ms_path_profile ms__swarm_get_profile(const ms__swarm *w) {
  return w->prof;
}

void ms__swarm_sync(const ms__swarm *w, ms_stepper *top) {
  ms__state *st = &top->st;
  st->t = w->t;
  st->steps = st->rhs_evals = st->jac_builds = st->rejected = 0;
  double total = top->prof.t[MS__P_TOTAL];
  memset(&top->prof, 0, sizeof top->prof);
  top->prof.t[MS__P_TOTAL] = total;
  for (size_t c = 0; c < w->ncl; c++) {
    const cluster *cl = &w->cl[c];
    const ms__state *cs = &cl->st->st;
    st->steps += cs->steps;
    st->rhs_evals += cs->rhs_evals;
    st->jac_builds += cs->jac_builds;
    st->rejected += cs->rejected;
    if (cs->max_len_err > st->max_len_err) st->max_len_err = cs->max_len_err;
    if (cs->max_rotation > st->max_rotation) st->max_rotation = cs->max_rotation;
    if (cs->max_tension > st->max_tension) st->max_tension = cs->max_tension;
    for (size_t k = 0; k < cl->np; k++)
      for (int e = 0; e < 3; e++) {
        st->vel[3 * cl->gidx[k] + e] = cs->vel[3 * k + e];
        st->rot[3 * cl->gidx[k] + e] = cs->rot[3 * k + e];
      }
    for (int p = 0; p < MS__P_TOTAL; p++) top->prof.t[p] += cl->st->prof.t[p];
  }
  st->rejected += w->rejected;
  st->h_next = w->h_next;
  ms__scene_gather(&top->scene, st->pos, st->axes);
}

void ms__swarm_distribute(ms__swarm *w, size_t c0, size_t c1, ms__swarm_share_fn share, void *ctx) {
  w->c0 = c0;
  w->c1 = c1;
  w->share = share;
  w->share_ctx = ctx;
}
const int *ms__swarm_labels(const ms__swarm *w) {
  return w->label;
}
ms_stepper *ms__swarm_cluster(const ms__swarm *w, size_t c) {
  return w->cl[c].st;
}
