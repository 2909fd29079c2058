/* The mobility applied without a matrix (mobility.h): freeze keeps the
 * configuration, apply solves the fluid there (the periodic backend, whose
 * dense matrix would cost 6n solves), and the Newton-matrix forms are those
 * of another mobility, frozen at the same configuration. For the periodic
 * fluid that one is the unbounded fluid's: it differs by the smooth flows of
 * the images, which leaves the Newton iteration a contraction, and the
 * residual, which decides convergence, is exact. */
#include "mobility.h"
#include "workspace.h"

#include <stdlib.h>
#include <string.h>

typedef struct solve {
  ms__mobility base;
  ms_fluid *f;            /* borrowed */
  ms__mobility *newton;   /* owned: the matrix forms */
  ms_fluid *aux;          /* owned, may be NULL: the fluid `newton` was made for */
  double *pos;            /* 3n: the frozen configuration */
  double *F, *T, *V, *O;  /* 3n each: x and y unpacked */
  ms__wksp wk;
} solve;

static void solve_destroy(ms__mobility *m) {
  solve *s = (solve *)m;
  ms__mobility_destroy(s->newton);
  ms_fluid_destroy(s->aux);
  ms__wksp_release(&s->wk);
  free(s);
}

static ms_status solve_freeze(ms__mobility *m, const double *pos) {
  solve *s = (solve *)m;
  ms_status st = ms__mobility_freeze(s->newton, pos);
  if (st != MS_OK) return ms__fail(m->msg, st, "%s", ms__mobility_error(s->newton));
  memcpy(s->pos, pos, 3 * m->n * sizeof(double));
  return MS_OK;
}

static ms_status solve_apply(ms__mobility *m, const double *x, double *y) {
  solve *s = (solve *)m;
  ms__unpack6(m->n, x, s->F, s->T);
  ms_status st = ms_fluid_solve(s->f, s->pos, s->F, s->T, s->V, s->O);
  if (st != MS_OK) return ms__fail(m->msg, st, "fluid solve: %s", ms_fluid_last_error(s->f));
  ms__pack6(m->n, s->V, s->O, y);
  return MS_OK;
}

static ms_status solve_single(ms__mobility *m, const float **out) {
  solve *s = (solve *)m;
  ms_status st = ms__mobility_matrix_single(s->newton, out);
  return st == MS_OK ? st : ms__fail(m->msg, st, "%s", ms__mobility_error(s->newton));
}

static ms_status solve_double(ms__mobility *m, const double **out) {
  solve *s = (solve *)m;
  ms_status st = ms__mobility_matrix_double(s->newton, out);
  return st == MS_OK ? st : ms__fail(m->msg, st, "%s", ms__mobility_error(s->newton));
}

static const ms__mobility_ops solve_ops = {"matrix-free by fluid solves", solve_freeze,
                                           solve_apply, solve_single, solve_double,
                                           solve_destroy};

ms_status ms__mobility_solve_create(ms_fluid *f, ms__mobility *newton, ms_fluid *aux,
                                    ms__mobility **out) {
  *out = NULL;
  const size_t n = ms_fluid_n_particles(f);
  solve *s = calloc(1, sizeof *s);
  if (!s || newton->n != n) {
    free(s);
    ms__mobility_destroy(newton);
    ms_fluid_destroy(aux);
    return s ? MS_ERR_SIZE : MS_ERR_NOMEM;
  }
  s->base.ops = &solve_ops;
  s->base.n = n;
  s->f = f;
  s->newton = newton;
  s->aux = aux;
  const ms__wksp_item items[] = {MS__WK(s->pos, 3 * n), MS__WK(s->F, 3 * n), MS__WK(s->T, 3 * n),
                                 MS__WK(s->V, 3 * n), MS__WK(s->O, 3 * n)};
  if (ms__wksp_reserve(&s->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    solve_destroy(&s->base);
    return MS_ERR_NOMEM;
  }
  *out = &s->base;
  return MS_OK;
}
