/* The Newton iteration (newton.h). */
#include "newton.h"

#include "workspace.h"

#include <stdlib.h>
#include <string.h>

struct ms__newton {
  size_t n;
  double *unit;
  double *res, *du, *u_try, *res_try;
  int iterations, rebuilds;
  ms__wksp wk;
};

ms_status ms__newton_create(size_t n, const double *unit, ms__newton **out) {
  *out = NULL;
  ms__newton *nw = calloc(1, sizeof *nw);
  if (!nw) return MS_ERR_NOMEM;
  nw->n = n;
  const ms__wksp_item items[] = {MS__WK(nw->unit, n), MS__WK(nw->res, n), MS__WK(nw->du, n),
                                 MS__WK(nw->u_try, n), MS__WK(nw->res_try, n)};
  if (ms__wksp_reserve(&nw->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(nw);
    return MS_ERR_NOMEM;
  }
  memcpy(nw->unit, unit, n * sizeof(double));
  *out = nw;
  return MS_OK;
}

void ms__newton_destroy(ms__newton *nw) {
  if (!nw) return;
  ms__wksp_release(&nw->wk);
  free(nw);
}

int ms__newton_iterations(const ms__newton *nw) { return nw->iterations; }
int ms__newton_rebuilds(const ms__newton *nw) { return nw->rebuilds; }

/* max_i |v_i| / unit_i, NaN winning. */
static double update_norm(const ms__newton *nw, const double *v) {
  double m = 0.0;
  for (size_t i = 0; i < nw->n; i++) {
    double x = fabs(v[i]) / nw->unit[i];
    if (!(x <= m)) m = x;
  }
  return m;
}

double ms__newton_distance(const ms__newton *nw, const double *a, const double *b) {
  double m = 0.0;
  for (size_t i = 0; i < nw->n; i++) {
    double x = fabs(a[i] - b[i]) / nw->unit[i];
    if (!(x <= m)) m = x;
  }
  return m;
}

static double res_norm(const ms__newton *nw, const double *v) {
  double m = 0.0;
  for (size_t i = 0; i < nw->n; i++) {
    double x = v[i] / nw->unit[i];
    m += x * x;
  }
  return sqrt(m);
}

ms_status ms__newton_solve(ms__newton *nw, const ms__newton_params *p, const ms__newton_sys *sys,
                           double *u) {
  const size_t n = nw->n;
  nw->iterations = nw->rebuilds = 0;
  ms_status st = sys->setup(sys->ctx, u, 0);
  if (st != MS_OK) return st;
  st = sys->residual(sys->ctx, u, nw->res);
  if (st != MS_OK) return st;
  double rnorm = res_norm(nw, nw->res), prev = INFINITY;
  int since = 0;
  for (int it = 0; it < p->max_iter * (1 + p->rebuilds); it++) {
    sys->solve(sys->ctx, nw->res, nw->du);
    nw->iterations++;
    double lambda = 1.0, tnorm = INFINITY;
    int accepted = 0;
    for (int ls = 0; ls < 8; ls++, lambda *= 0.5) {
      for (size_t i = 0; i < n; i++) nw->u_try[i] = u[i] - lambda * nw->du[i];
      if (sys->residual(sys->ctx, nw->u_try, nw->res_try) == MS_OK) {
        tnorm = res_norm(nw, nw->res_try);
        if (tnorm <= (1 - 1e-4 * lambda) * rnorm || tnorm == 0.0) {
          accepted = 1;
          break;
        }
      }
    }
    double full = update_norm(nw, nw->du), nrm = lambda * full;
    if (accepted) {
      memcpy(u, nw->u_try, n * sizeof(double));
      memcpy(nw->res, nw->res_try, n * sizeof(double));
      rnorm = tnorm;
      if (nrm < p->tol) return MS_OK;
    } else if (full < p->tol) {
      return MS_OK; /* the whole update is below tolerance: the residual is at round-off */
    }
    since++;
    if (!accepted || (since > 1 && nrm > p->stall * prev) || since >= p->max_iter) {
      if (nw->rebuilds == p->rebuilds) break;
      nw->rebuilds++;
      st = sys->setup(sys->ctx, u, 1);
      if (st != MS_OK) return st;
      since = 0;
      prev = INFINITY;
      continue;
    }
    prev = nrm;
  }
  return MS_ERR_NOCONV;
}
