/* The paper's explicit stiffly stable second-order scheme (its ref. [22];
 * docs/model.md#integration): for dy/dt = f,
 *   y^{k+1} = (4 y^k - y^{k-1})/3 + (2h/3)(2 f^k - f^{k-1}),
 * written here for a step ratio w = h_k / h_{k-1} (w = 1 gives the above):
 *   y^{k+1} = [(1+w) y^k - w^2/(1+w) y^{k-1} + h((1+w) f^k - w f^{k-1})] (1+w)/(1+2w).
 * Started with one Euler step. Applied to positions (19) and to each body
 * axis (20-22), f = Omega x axis, then re-orthonormalised. */
#include "elastica.h"
#include "stepper_internal.h"

#include <string.h>

/* The new state from the state (y, axes) with velocities (v, w), the
 * previous step's (yp, axesp, vp, wp) and the step ratio r = h / h_prev
 * (first: an Euler step). */
static void advance(size_t np, double h, int first, double r, const double *y, const double *A0,
                    const double *v, const double *w, const double *yp, const double *Ap0,
                    const double *vp, const double *wp, double *y1, double *A1) {
  double g = (1 + r) / (1 + 2 * r);           /* overall factor */
  double cy = (1 + r), cym = r * r / (1 + r); /* coefficients of y^k, y^{k-1} */
  double cf = (1 + r), cfm = r;               /* of f^k, f^{k-1} */
  for (size_t i = 0; i < 3 * np; i++) {
    y1[i] = first ? y[i] + h * v[i] : g * (cy * y[i] - cym * yp[i] + h * (cf * v[i] - cfm * vp[i]));
  }
  for (size_t i = 0; i < np; i++) {
    const double *A = A0 + 9 * i, *Ap = Ap0 + 9 * i;
    double *out = A1 + 9 * i;
    for (int a = 0; a < 3; a++) {
      double f[3], fp[3];
      ms__cross3(w + 3 * i, A + 3 * a, f);
      ms__cross3(wp + 3 * i, Ap + 3 * a, fp);
      for (int k = 0; k < 3; k++) {
        int j = 3 * a + k;
        out[j] = first ? A[j] + h * f[k]
                       : g * (cy * A[j] - cym * Ap[j] + h * (cf * f[k] - cfm * fp[k]));
      }
    }
    ms__orthonormalise(out);
  }
}

ms_status ms__step_explicit(ms_stepper *s, double h) {
  ms__state *st = &s->st;
  ms__rhs *rhs = &s->rhs;
  const ms__stepper_scene *sc = &s->scene;
  const size_t np = sc->np;
  double len_err;
  ms_status e = ms__stepper_forces(s, st->pos, st->axes, st->t, rhs->force, rhs->torque, &len_err);
  if (e != MS_OK) return e;
  /* V^k, Omega^k: st->vel keeps the last reported velocities until the
   * step is accepted */
  double c0 = ms__clock();
  e = ms_fluid_solve(sc->fluid, st->pos, rhs->force, rhs->torque, rhs->vel, rhs->rot);
  ms__prof_add(&s->prof, MS__P_MOBILITY, c0);
  if (e != MS_OK) return ms__fail(s->msg, e, "fluid solve: %s", ms_fluid_last_error(sc->fluid));
  /* as in the implicit method, a step more than twice the last restarts */
  int first = st->last_h == 0.0 || h > 2.0 * st->last_h;
  double r = first ? 0.0 : h / st->last_h;
  advance(np, h, first, r, st->pos, st->axes, rhs->vel, rhs->rot, st->prev_pos, st->prev_axes,
          st->prev_vel, st->prev_rot, s->exp.pos, s->exp.axes);
  double new_err = ms__elastica_length_error(sc->sc.nlinks, sc->sc.links, s->exp.pos, s->exp.axes,
                                             sc->sc.radius);
  e = ms__stepper_check_state(s, s->exp.pos, s->exp.axes, new_err);
  if (e != MS_OK) return e;
  memcpy(st->prev_pos, st->pos, 3 * np * sizeof(double));
  memcpy(st->prev_axes, st->axes, 9 * np * sizeof(double));
  memcpy(st->prev_vel, rhs->vel, 3 * np * sizeof(double));
  memcpy(st->prev_rot, rhs->rot, 3 * np * sizeof(double));
  memcpy(st->vel, rhs->vel, 3 * np * sizeof(double));
  memcpy(st->rot, rhs->rot, 3 * np * sizeof(double));
  ms__stepper_accept(s, s->exp.pos, s->exp.axes, h, new_err);
  return MS_OK;
}
