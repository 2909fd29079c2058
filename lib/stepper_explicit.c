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

ms_status ms__step_explicit(ms_stepper *s, double h) {
  size_t np = s->np;
  double len_err;
  ms_status st = ms__stepper_forces(s, s->pos, s->axes, s->t, &len_err);
  if (st != MS_OK) return st;
  /* V^k, Omega^k into the trial buffers first: s->vel keeps the last
   * reported velocities until the step is accepted */
  double *v = s->xpos, *w = s->w; /* 3np each (w has 6np) */
  double c0 = ms__clock();
  st = ms_fluid_solve(s->fluid, s->pos, s->force, s->torque, v, w);
  s->prof[MS__P_MOBILITY] += ms__clock() - c0;
  if (st != MS_OK) return ms__fail(s->msg, st, "fluid solve: %s", ms_fluid_last_error(s->fluid));

  /* as in the implicit method, a step more than twice the last restarts */
  int first = s->last_h == 0.0 || h > 2.0 * s->last_h;
  double r = first ? 0.0 : h / s->last_h;
  double g = (1 + r) / (1 + 2 * r);        /* overall factor */
  double cy = (1 + r), cym = r * r / (1 + r); /* coefficients of y^k, y^{k-1} */
  double cf = (1 + r), cfm = r;               /* of f^k, f^{k-1} */
  for (size_t i = 0; i < 3 * np; i++) {
    s->tpos[i] = first ? s->pos[i] + h * v[i]
                       : g * (cy * s->pos[i] - cym * s->prev_pos[i] +
                              h * (cf * v[i] - cfm * s->prev_vel[i]));
  }
  for (size_t i = 0; i < np; i++) {
    const double *A = s->axes + 9 * i, *Ap = s->prev_axes + 9 * i;
    double *out = s->taxes + 9 * i;
    for (int a = 0; a < 3; a++) {
      double f[3], fp[3];
      ms__cross3(w + 3 * i, A + 3 * a, f);
      ms__cross3(s->prev_rot + 3 * i, Ap + 3 * a, fp);
      for (int k = 0; k < 3; k++) {
        int j = 3 * a + k;
        out[j] = first ? A[j] + h * f[k]
                       : g * (cy * A[j] - cym * Ap[j] + h * (cf * f[k] - cfm * fp[k]));
      }
    }
    ms__orthonormalise(out);
  }
  double new_err = ms__elastica_length_error(s->scene.nlinks, s->scene.links, s->tpos, s->taxes,
                                             s->scene.radius);
  st = ms__stepper_check_state(s, s->tpos, s->taxes, new_err);
  if (st != MS_OK) return st;
  memcpy(s->prev_pos, s->pos, 3 * np * sizeof(double));
  memcpy(s->prev_axes, s->axes, 9 * np * sizeof(double));
  memcpy(s->prev_vel, v, 3 * np * sizeof(double));
  memcpy(s->prev_rot, w, 3 * np * sizeof(double));
  memcpy(s->vel, v, 3 * np * sizeof(double));
  memcpy(s->rot, w, 3 * np * sizeof(double));
  ms__stepper_accept(s, s->tpos, s->taxes, h, new_err);
  return MS_OK;
}
