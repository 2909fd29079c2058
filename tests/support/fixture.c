/* The tests' scene fixture; see fixture.h. */
#include "fixture.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void tf_spec_default(tf_spec *s) {
  memset(s, 0, sizeof *s);
  ms_dimensionless_default(&s->d);
  s->sphere_radius = 2.0;
  ms_field_params_default(&s->field);
  s->n_swimmers = 1;
  ms_fluid_params_default(&s->fluid);
  ms_stepper_params_default(&s->stepper);
}

void tf_spec_soft(tf_spec *s) {
  s->d.Mn = 1.0;
  s->d.Sp = 6.0;
}

void tf_scene_free(tf_scene *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  ms_swimmer_destroy(s->sw[0]);
  ms_swimmer_destroy(s->sw[1]);
  memset(s, 0, sizeof *s);
}

static ms_status failed(tf_scene *s, ms_status st, const char *what, char *msg, size_t len) {
  if (msg && len && !msg[0]) snprintf(msg, len, "%s: %s", what, ms_strerror(st));
  tf_scene_free(s);
  return st;
}

ms_status tf_scene_make(const tf_spec *spec, tf_scene *s, char *msg, size_t len) {
  memset(s, 0, sizeof *s);
  if (msg && len) msg[0] = '\0';
  if (spec->n_swimmers < 1 || spec->n_swimmers > 2)
    return failed(s, MS_ERR_INVALID, "one or two swimmers", msg, len);
  s->fp = spec->field;
  ms_status st = ms_dimensionless_to_params(&spec->d, &s->sp, &s->fp);
  if (st != MS_OK) return failed(s, st, "parameters", msg, len);
  if (spec->sphere_radius > 0) s->sp.sphere_radius = spec->sphere_radius;
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const size_t n = spec->n_swimmers;
  for (size_t k = 0; k < n; k++) {
    if ((st = ms_swimmer_create(&s->sp, &s->sw[k])) != MS_OK)
      return failed(s, st, "swimmer", msg, len);
    if ((st = ms_swimmer_place(s->sw[k], spec->centre[k], id)) != MS_OK)
      return failed(s, st, "place", msg, len);
  }
  s->np = ms_swimmer_n_particles(s->sw[0]);
  if ((st = ms_swimmer_params_derived(&s->sp, &s->L, NULL)) != MS_OK)
    return failed(s, st, "derived", msg, len);
  if ((st = ms_field_create(&s->fp, &s->field)) != MS_OK) return failed(s, st, "field", msg, len);
  s->T = ms_field_period(s->field);
  ms_fluid_params qp = spec->fluid;
  qp.viscosity = spec->d.viscosity;
  if ((st = ms_fluid_create_for_swimmers(&qp, s->sw, n, &s->fluid)) != MS_OK)
    return failed(s, st, "fluid", msg, len);
  ms_stepper_params tp = spec->stepper;
  if (spec->steps_per_period > 0) tp.dt = s->T / spec->steps_per_period;
  if (spec->t_pre > 0) {
    ms_stepper_params pre;
    ms_stepper_params_default(&pre);
    pre.tol = 0; /* fixed steps */
    pre.dt = spec->t_pre / 300;
    st = ms_stepper_create_ex(&pre, s->sw, n, s->field, s->fluid, &s->st, msg, len);
    if (st == MS_OK) st = ms_stepper_advance(s->st, spec->t_pre);
    if (st != MS_OK) return failed(s, st, "run-in", msg, len);
    ms_stepper_destroy(s->st);
    s->st = NULL;
    tp.t0 = spec->t_pre;
  }
  st = ms_stepper_create_ex(&tp, s->sw, n, s->field, s->fluid, &s->st, msg, len);
  if (st != MS_OK) return failed(s, st, "stepper", msg, len);
  return MS_OK;
}

unsigned char *tf_state_bytes(const ms_stepper *st, size_t *len) {
  *len = ms_stepper_state_size(st);
  unsigned char *b = *len ? malloc(*len) : NULL;
  if (b && ms_stepper_save(st, b, *len) != MS_OK) {
    free(b);
    b = NULL;
  }
  return b;
}

uint64_t tf_fnv1a(const unsigned char *p, size_t n) {
  uint64_t h = 14695981039346656037ULL;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}
