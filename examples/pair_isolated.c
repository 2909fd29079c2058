/* The isolated swimmer the pairs are compared with, and the far-field
 * predictions from its period means; see pair.h. */
#include "pair.h"

#include <math.h>
#include <stdlib.h>

void pair_config_default(pair_config *c) {
  *c = (pair_config){
      .iso_min_periods = 4, .iso_max_periods = 12, .iso_converge = 1e-4, .iso_samples = 200,
      .path = MS_PATH_AUTO};
  ex_config_default(&c->swimmer);
  c->swimmer.tol = 3e-5;
}

void pair_point_default(pair_point *p) {
  *p = (pair_point){.layout = PAIR_SIDE,
                    .coupling = 1,
                    .sep0 = 20,
                    .straight = 1,
                    .pre_periods = 3,
                    .window = 4,
                    .trace = NULL};
}

const char *pair_field_name(ms_field_kind f) {
  return f == MS_FIELD_ROTATING ? "rotating" : "planar";
}

const char *pair_layout_name(pair_layout l) {
  return l == PAIR_CONSECUTIVE ? "consecutive" : "side";
}

void pair_isolated_free(pair_isolated *iso) {
  free(iso->pos);
  free(iso->axes);
  iso->pos = iso->axes = NULL;
}

ms_status pair_isolated_run(const pair_config *c, ms_field_kind field, pair_isolated *iso) {
  *iso = (pair_isolated){0};
  double w0 = ex_now();
  ex_config ec = c->swimmer;
  ec.field = field;
  ex_sim s;
  ms_status st = ex_sim_create(&ec, &s);
  if (st != MS_OK) {
    ex_sim_destroy(&s);
    return st;
  }
  s.quiet = 1;
  const size_t np = s.np;
  double *force = malloc(3 * np * sizeof(double)), *torque = malloc(3 * np * sizeof(double));
  double *S = malloc(9 * np * sizeof(double)), *pos = malloc(3 * np * sizeof(double));
  double *axes = malloc(9 * np * sizeof(double));
  if (!force || !torque || !S || !pos || !axes) {
    st = MS_ERR_NOMEM;
    goto done;
  }
  double U, U_prev;
  int periods, converged;
  st = ex_sim_converge(&s, c->iso_min_periods, c->iso_max_periods, c->iso_converge, &U, &U_prev,
                       &periods, &converged);
  if (st != MS_OK) goto done;
  if (!converged) {
    fprintf(stderr, "pair: the isolated %s swimmer did not converge to %g in %d periods\n",
            pair_field_name(field), c->iso_converge, periods);
    st = MS_ERR_NOCONV;
    goto done;
  }
  /* One more period at K equally spaced true states (the stepper lands on
   * each): the trapezoid rule is exact for the harmonics of G^T below K. */
  const int K = c->iso_samples;
  const double T = s.T, t_start = ms_stepper_time(s.st);
  double c0[3], c1[3];
  ms_swimmer_sphere_centre(s.sw, c0);
  ms_farfield_mean m = {0};
  for (int k = 0; k <= K && st == MS_OK; k++) {
    double t = k == K ? t_start + T : t_start + k * (T / K);
    if (k > 0) st = ms_stepper_advance(s.st, t);
    ms_evaluation ev = {.force = force, .torque = torque, .stresslet = S};
    double GT[9];
    if (st == MS_OK) st = ms_stepper_evaluate(s.st, &ev, np);
    if (st == MS_OK) st = ms_swimmer_get_positions(s.sw, pos, 3 * np);
    /* (A1) about the tethered sphere, the last particle */
    if (st == MS_OK)
      st = ms_farfield_total(np, pos, force, torque, S, pos + 3 * (np - 1), GT, NULL);
    if (st == MS_OK) st = ms_farfield_mean_add_trapezoid(&m, t, GT);
  }
  if (st != MS_OK) {
    fprintf(stderr, "pair: isolated %s swimmer, sampling: %s: %s\n", pair_field_name(field),
            ms_strerror(st), ms_stepper_last_error(s.st));
    goto done;
  }
  ms_swimmer_sphere_centre(s.sw, c1);
  double Gbar[9];
  st = ms_farfield_mean_get(&m, Gbar, NULL);
  if (st == MS_OK) st = ms_farfield_split(Gbar, iso->GS, iso->GA, NULL); /* (A2), (A3) */
  if (st == MS_OK) st = ms_swimmer_get_positions(s.sw, pos, 3 * np);
  if (st == MS_OK) st = ms_swimmer_get_axes(s.sw, axes, 9 * np);
  if (st != MS_OK) goto done;
  ms_fluid_params qp;
  ms_fluid_get_params(s.fluid, &qp);
  iso->field = field;
  iso->sp = s.sp;
  iso->fp = s.fp;
  iso->eta = qp.viscosity;
  iso->L = s.L;
  iso->T = T;
  iso->np = np;
  iso->U_inf = -(c1[0] - c0[0]) / (T * s.L * s.fp.omega);
  iso->U_conv = U;
  iso->periods = periods;
  iso->t = ms_stepper_time(s.st);
  iso->pos = pos;
  iso->axes = axes;
  pos = axes = NULL;
  iso->wall_s = ex_now() - w0;
done:
  free(force);
  free(torque);
  free(S);
  free(pos);
  free(axes);
  ex_sim_destroy(&s);
  return st;
}

double pair_pred_repulsion(const pair_isolated *iso, double s) {
  double v;
  if (ms_farfield_repulsion(iso->GS, iso->eta, s, &v) != MS_OK) return NAN;
  return v / (iso->L * iso->fp.omega);
}

double pair_pred_precession(const pair_isolated *iso, double s) {
  double v;
  if (ms_farfield_precession(iso->GA, iso->eta, s, &v) != MS_OK) return NAN;
  return -v / (iso->L * iso->fp.omega); /* farfield.h: U_perp = -v / (L omega) */
}

double pair_pred_difference(const pair_isolated *iso, double s) {
  double v;
  if (ms_farfield_consecutive(iso->GS, iso->eta, s, &v) != MS_OK) return NAN;
  /* the rear swimmer (at +d) is moved by v along x, the front one by -v:
   * U_rear - U_front = (-v - v) / (L omega) */
  return -2 * v / (iso->L * iso->fp.omega);
}
