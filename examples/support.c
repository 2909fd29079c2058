/* Shared code of the example programs; see support.h. */
#include "support.h"
#include "threads.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void ex_config_default(ex_config *c) {
  *c = (ex_config){.field = MS_FIELD_PLANAR,
                   .level = MS_FCM_FULL,
                   .backend = MS_FLUID_UNBOUNDED,
                   .method = MS_METHOD_IMPLICIT,
                   .Mn = 10,
                   .Sp = 3,
                   .h0 = 1,
                   .N = 15,
                   .R = 6,
                   .R_over_L = 0,
                   .dt = 0,
                   .box = 0,
                   .grid_tol = 1e-4,
                   .penalty_scale = 1};
}

const ex_choice ex_field_choices[] = {
    {"planar", MS_FIELD_PLANAR}, {"rotating", MS_FIELD_ROTATING}, {NULL, 0}};
const ex_choice ex_level_choices[] = {
    {"forces", MS_FCM_FORCES}, {"torques", MS_FCM_TORQUES}, {"full", MS_FCM_FULL}, {NULL, 0}};
const ex_choice ex_backend_choices[] = {
    {"unbounded", MS_FLUID_UNBOUNDED},
    {"periodic", MS_FLUID_PERIODIC},
    {"ewald", MS_FLUID_PERIODIC_EWALD},
    {NULL, 0}};
const ex_choice ex_method_choices[] = {
    {"implicit", MS_METHOD_IMPLICIT}, {"explicit", MS_METHOD_EXPLICIT}, {NULL, 0}};

const char *ex_level_name(ms_fcm_level level) {
  return level == MS_FCM_FORCES ? "forces" : level == MS_FCM_TORQUES ? "torques" : "full";
}

static ms_status fail(const char *what, ms_status st, const char *detail) {
  fprintf(stderr, "%s: %s%s%s\n", what, ms_strerror(st), detail[0] ? ": " : "", detail);
  return st;
}

/* The fluid and the stepper of configuration c for the swimmer of s, the
 * stepper starting at time t0. */
static ms_status make_dynamics(const ex_config *c, ex_sim *s, double t0) {
  char msg[256] = "";
  ms_status st;
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = c->level;
  qp.backend = c->backend;
  if (ex_backend_periodic(c->backend)) {
    double side = c->box > 0 ? c->box : 8 * s->L;
    qp.box[0] = qp.box[1] = qp.box[2] = side;
    qp.grid_tol = c->grid_tol;
  }
  /* the swimmer's radii, beads then sphere, so that a refusal says why */
  double *radii = malloc(s->np * sizeof(double));
  if (!radii) return fail("fluid", MS_ERR_NOMEM, "");
  for (size_t i = 0; i < s->np; i++)
    radii[i] = i + 1 == s->np ? s->sp.sphere_radius : s->sp.bead_radius;
  st = ms_fluid_create_ex(&qp, s->np, radii, &s->fluid, msg, sizeof msg);
  free(radii);
  if (st != MS_OK) return fail("fluid", st, msg);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.method = c->method;
  tp.dt = c->dt;
  tp.penalty_scale = c->penalty_scale;
  tp.tol = c->tol;
  tp.t0 = t0;
  st = ms_stepper_create(&tp, &s->sw, 1, s->field, s->fluid, &s->st);
  if (st != MS_OK) {
    ms_stepper_params_check(&tp, msg, sizeof msg);
    return fail("stepper", st, msg);
  }
  return MS_OK;
}

ms_status ex_config_params(const ex_config *c, ms_swimmer_params *sp, ms_field_params *fp,
                           double *L) {
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.Mn = c->Mn;
  d.Sp = c->Sp;
  d.h0 = c->h0;
  d.n_beads = c->N;
  *L = c->N * (2 * d.bead_radius + d.link_length) - d.link_length;
  d.R_over_L = c->R_over_L > 0 ? c->R_over_L : c->R * d.bead_radius / *L;
  ms_field_params_default(fp);
  fp->kind = c->field;
  return ms_dimensionless_to_params(&d, sp, fp);
}

ms_status ex_sim_create(const ex_config *c, ex_sim *s) {
  *s = (ex_sim){0};
  ex_default_threads_for((size_t)c->N + 1);
  char msg[256] = "";
  ms_status st = ex_config_params(c, &s->sp, &s->fp, &s->L);
  if (st != MS_OK) return fail("parameters", st, "");
  st = ms_swimmer_create(&s->sp, &s->sw);
  if (st != MS_OK) {
    ms_swimmer_params_check(&s->sp, msg, sizeof msg);
    return fail("swimmer", st, msg);
  }
  const double origin[3] = {0, 0, 0}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ms_swimmer_place(s->sw, origin, id);
  s->np = ms_swimmer_n_particles(s->sw);
  st = ms_field_create(&s->fp, &s->field);
  if (st != MS_OK) return fail("field", st, "");
  s->T = ms_field_period(s->field);
  st = make_dynamics(c, s, 0.0);
  if (st != MS_OK) return st;
  double centre[3];
  ms_swimmer_sphere_centre(s->sw, centre);
  s->x_start = centre[0];
  return MS_OK;
}

ms_status ex_sim_switch(ex_sim *s, const ex_config *c) {
  double t = ms_stepper_time(s->st);
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  s->st = NULL;
  s->fluid = NULL;
  return make_dynamics(c, s, t);
}

void ex_sim_destroy(ex_sim *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  ms_swimmer_destroy(s->sw);
  *s = (ex_sim){0};
}

typedef struct progress {
  double last_print, t0, T;
  ex_sim *sim;
} progress;

static ms_status show_progress(double t, double t_end, uint64_t steps, void *user) {
  progress *p = user;
  if (p->sim->quiet) return MS_OK;
  double w = ex_now();
  if (w - p->last_print < 0.5 && t < t_end) return MS_OK;
  p->last_print = w;
  fprintf(stderr, "\r  t = %.3f periods, %llu steps   ", (t - p->t0) / p->T,
          (unsigned long long)steps);
  fflush(stderr);
  return MS_OK;
}

ms_status ex_sim_period(ex_sim *s, double *U) {
  progress prog = {ex_now(), 0, s->T, s};
  if (!s->quiet) ms_stepper_set_progress(s->st, show_progress, &prog);
  double t_end = ms_stepper_time(s->st) + s->T;
  ms_status st = s->traj ? ms_trajectory_advance(s->traj, t_end) : ms_stepper_advance(s->st, t_end);
  ms_stepper_set_progress(s->st, NULL, NULL);
  if (st != MS_OK) {
    fprintf(stderr, "\nstopped at t = %.6g: %s: %s\n", ms_stepper_time(s->st), ms_strerror(st),
            s->traj ? ms_trajectory_last_error(s->traj) : ms_stepper_last_error(s->st));
    return st;
  }
  double c[3];
  ms_swimmer_sphere_centre(s->sw, c);
  *U = -(c[0] - s->x_start) / (s->T * s->L * s->fp.omega);
  s->x_start = c[0];
  return MS_OK;
}

unsigned ex_output_formats(const char *file) {
  size_t n = strlen(file);
  const char *end = n >= 4 ? file + n - 4 : "";
  if (!strcmp(end, ".xyz")) return MS_TRAJ_XYZ;
  if (!strcmp(end, ".pvd") || !strcmp(end, ".vtp")) return MS_TRAJ_VTP;
  return MS_TRAJ_XYZ | MS_TRAJ_VTP;
}

ms_status ex_sim_converge(ex_sim *s, int min_periods, int max_periods, double tol, double *U,
                          double *U_prev, int *periods, int *converged) {
  double u = 0, up = 0;
  *converged = 0;
  int p;
  for (p = 1; p <= max_periods; p++) {
    up = u;
    ms_status st = ex_sim_period(s, &u);
    if (st != MS_OK) return st;
    if (!s->quiet) fprintf(stderr, "\r  period %d: U = %.7f                    \n", p, u);
    if (p >= min_periods && fabs(u - up) <= tol * fabs(u)) {
      *converged = 1;
      break;
    }
  }
  *U = u;
  *U_prev = up;
  *periods = p > max_periods ? max_periods : p;
  return MS_OK;
}
