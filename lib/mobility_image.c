/* The periodic mobility as the unbounded one plus a lagged image correction
 * (mobility.h, docs/fcm_periodic.md "Time stepping"):
 *   M_periodic(x) ~ M_unbounded(x) + C,
 * M_unbounded from the closed forms at every freeze, C = M_periodic -
 * M_unbounded (the flow of the periodic images and the zero-volume-flux
 * frame) from 6n unit solves of a periodic fluid, refreshed only when the
 * configuration has moved far enough for C to drift by the budget. C
 * depends on the relative positions only (the box is translation
 * invariant) and varies on the scale of the distance to the nearest
 * images. Between refreshes C is extrapolated along the secant through the
 * last two (the configuration's projection on the step between them), so
 * its error is of second order in the displacement. The error is measured
 * at each refresh (the largest entry of the new C minus the extrapolated
 * one, relative to the self term of its block, per squared largest
 * relative displacement; per displacement before there is a secant); the
 * next refresh comes when that rate predicts half the budget (the factor
 * covers a rate that grows between refreshes).
 *
 * It serves as the Newton matrix of the matrix-free periodic mobility
 * (mobility_solve.c), whose residual stays the periodic fluid's own solve:
 * the lag costs Newton iterations, never accuracy. apply is M x (tests). */
#include "fluid_internal.h"
#include "lapack.h"
#include "mobility.h"
#include "workspace.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct image {
  ms__mobility base;
  ms_fluid *f;     /* the periodic fluid of the unit solves */
  int own_f;       /* f is destroyed with the mobility */
  ms_fluid *aux;   /* owned: the unbounded fluid of the same particles */
  double *M;       /* 6n x 6n: M_unbounded + C at the frozen configuration */
  float *Mf;       /* its single-precision copy */
  double *C;       /* 6n x 6n: the image correction at ref */
  double *Mp;      /* 6n x 6n: scratch (the periodic matrix at a refresh) */
  double *ref;     /* 3n: the configuration of the last refresh */
  double *Cp, *refp; /* the refresh before: C and its configuration */
  int have_prev;
  double *scale;   /* 6n: per row or column, the self term's radius power */
  double budget;   /* per entry, relative to its block's self term */
  double rate;     /* drift of C per unit of displacement; < 0: not yet measured */
  double first;    /* the displacement that makes the second refresh */
  ms__image_stats stats;
  int have_C;
  int order; /* of the rate: drift per dx (1) or per dx^2 (2, the secant's) */
  ms__wksp wk;
} image;

static void image_destroy(ms__mobility *m) {
  image *g = (image *)m;
  if (g->own_f) ms_fluid_destroy(g->f);
  ms_fluid_destroy(g->aux);
  ms__wksp_release(&g->wk);
  free(g);
}

/* The largest displacement of a particle from ref once the mean
 * displacement (a translation of the whole scene, which leaves C as it
 * is) is taken out. */
static double displacement(const image *g, const double *pos) {
  const size_t n = g->base.n;
  double mean[3] = {0, 0, 0}, dmax = 0;
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) mean[d] += (pos[3 * i + d] - g->ref[3 * i + d]) / (double)n;
  for (size_t i = 0; i < n; i++) {
    double s = 0;
    for (int d = 0; d < 3; d++) {
      double e = pos[3 * i + d] - g->ref[3 * i + d] - mean[d];
      s += e * e;
    }
    if (s > dmax) dmax = s;
  }
  return sqrt(dmax);
}

/* The secant coefficient of pos along the last step between refreshes:
 * s = <d, D> / <D, D>, d = pos - ref and D = ref - refp, mean translations
 * taken out; 0 without two refreshes. */
static double secant(const image *g, const double *pos) {
  if (!g->have_prev) return 0;
  const size_t n = g->base.n;
  double md[3] = {0, 0, 0}, mD[3] = {0, 0, 0}, dD = 0, DD = 0;
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) {
      md[d] += (pos[3 * i + d] - g->ref[3 * i + d]) / (double)n;
      mD[d] += (g->ref[3 * i + d] - g->refp[3 * i + d]) / (double)n;
    }
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) {
      double a = pos[3 * i + d] - g->ref[3 * i + d] - md[d];
      double b = g->ref[3 * i + d] - g->refp[3 * i + d] - mD[d];
      dD += a * b;
      DD += b * b;
    }
  return DD > 0 ? dD / DD : 0;
}

/* C = M_periodic(pos) - M_unbounded(pos), M_unbounded in g->M; returns the
 * largest change of C's entries relative to their self terms. */
static ms_status refresh(image *g, const double *pos, double *drift) {
  const size_t lu = 6 * g->base.n;
  ms_status st = ms__fluid_mobility_matrix(g->f, pos, g->Mp);
  if (st != MS_OK)
    return ms__fail(g->base.msg, st, "periodic matrix: %s", ms_fluid_last_error(g->f));
  double worst = 0, sc = secant(g, pos);
  for (size_t c = 0; c < lu; c++)
    for (size_t r = 0; r < lu; r++) {
      size_t k = r + lu * c;
      double cn = g->Mp[k] - g->M[k], est = g->C[k] + sc * (g->C[k] - g->Cp[k]);
      double rel = fabs(cn - est) * g->scale[r] * g->scale[c];
      if (rel > worst) worst = rel;
      g->Cp[k] = g->C[k];
      g->C[k] = cn;
    }
  *drift = worst;
  memcpy(g->refp, g->ref, 3 * g->base.n * sizeof(double));
  memcpy(g->ref, pos, 3 * g->base.n * sizeof(double));
  g->have_prev = g->stats.refreshes > 0;
  g->stats.refreshes++;
  return MS_OK;
}

static ms_status image_freeze(ms__mobility *m, const double *pos) {
  image *g = (image *)m;
  const size_t lu = 6 * m->n;
  ms_status st = ms__fluid_mobility_matrix(g->aux, pos, g->M);
  if (st != MS_OK)
    return ms__fail(m->msg, st, "unbounded matrix: %s", ms_fluid_last_error(g->aux));
  double dx = g->have_C ? displacement(g, pos) : 0;
  int due = !g->have_C || (g->rate < 0 ? dx >= g->first
                                        : g->rate * (g->order == 2 ? dx * dx : dx) >=
                                              0.5 * g->budget);
  if (due) {
    double drift = 0;
    g->have_C = 0;
    st = refresh(g, pos, &drift);
    if (st != MS_OK) {
      memset(g->C, 0, lu * lu * sizeof(double));
      g->rate = -1;
      return st;
    }
    /* the first refresh measures nothing (C was zero); later ones the
     * rate over the displacement since the last: first order (the second
     * refresh) or second order (the secant's error) */
    if (g->stats.refreshes > 1 && dx > 0) {
      g->rate = g->stats.refreshes > 2 ? drift / (dx * dx) : drift / dx;
      g->order = g->stats.refreshes > 2 ? 2 : 1;
      if (drift > g->stats.worst_drift) g->stats.worst_drift = drift;
    }
    g->have_C = 1;
    for (size_t k = 0; k < lu * lu; k++) g->M[k] += g->C[k];
  } else {
    double sc = secant(g, pos);
    for (size_t k = 0; k < lu * lu; k++) g->M[k] += g->C[k] + sc * (g->C[k] - g->Cp[k]);
  }
  g->stats.freezes++;
  return MS_OK;
}

static ms_status image_apply(ms__mobility *m, const double *x, double *y) {
  image *g = (image *)m;
  const int n = (int)(6 * m->n), one = 1;
  const double alpha = 1.0, beta = 0.0;
  dgemv_("N", &n, &n, &alpha, g->M, &n, x, &one, &beta, y, &one);
  return MS_OK;
}

static ms_status image_single(ms__mobility *m, const float **out) {
  image *g = (image *)m;
  const size_t lu = 6 * m->n;
  for (size_t k = 0; k < lu * lu; k++) g->Mf[k] = (float)g->M[k];
  *out = g->Mf;
  return MS_OK;
}

static ms_status image_double(ms__mobility *m, const double **out) {
  *out = ((image *)m)->M;
  return MS_OK;
}

static const ms__mobility_ops image_ops = {"unbounded plus lagged images", image_freeze,
                                           image_apply, image_single, image_double,
                                           image_destroy};

ms_status ms__mobility_image_create(ms_fluid *f, int own_f, ms_fluid *aux, double budget,
                                    ms__mobility **out) {
  *out = NULL;
  const size_t n = ms_fluid_n_particles(f), lu = 6 * n;
  image *g = calloc(1, sizeof *g);
  if (!g || ms_fluid_n_particles(aux) != n) {
    free(g);
    if (own_f) ms_fluid_destroy(f);
    ms_fluid_destroy(aux);
    return g ? MS_ERR_SIZE : MS_ERR_NOMEM;
  }
  g->base.ops = &image_ops;
  g->base.n = n;
  g->f = f;
  g->own_f = own_f;
  g->aux = aux;
  g->budget = budget;
  g->rate = -1;
  const ms__wksp_item items[] = {MS__WK(g->M, lu * lu),  MS__WK(g->Mf, lu * lu),
                                 MS__WK(g->C, lu * lu),  MS__WK(g->Mp, lu * lu),
                                 MS__WK(g->ref, 3 * n), MS__WK(g->scale, lu),
                                 MS__WK(g->Cp, lu * lu), MS__WK(g->refp, 3 * n)};
  if (ms__wksp_reserve(&g->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    image_destroy(&g->base);
    return MS_ERR_NOMEM;
  }
  /* entry (r, c) relative to its block's self term, as scale[r] scale[c]:
   * 6 pi eta a (V from F) and 8 pi eta a^3 (rotation from torque) exactly
   * for equal radii; the cross blocks get sqrt(48) pi eta a^2 for 8 pi eta
   * a^2, and pairs of unequal radii the geometric mean of their scales */
  ms_fluid_params p;
  ms_fluid_get_params(f, &p);
  const double *radii = ms__fluid_radii(f);
  double amin = radii[0];
  for (size_t i = 0; i < n; i++) {
    double a = radii[i];
    if (a < amin) amin = a;
    for (int d = 0; d < 3; d++) {
      g->scale[6 * i + d] = sqrt(6 * M_PI * p.viscosity * a);
      g->scale[6 * i + 3 + d] = sqrt(8 * M_PI * p.viscosity * a * a * a);
    }
  }
  /* before any rate is known: a tenth of the smallest radius */
  g->first = 0.1 * amin;
  *out = &g->base;
  return MS_OK;
}

void ms__mobility_image_stats(const ms__mobility *m, ms__image_stats *s) {
  *s = m->ops == &image_ops ? ((const image *)m)->stats : (ms__image_stats){0};
}
