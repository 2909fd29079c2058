/* The applied field H(t): eqs. (23) and (26), or the caller's function. */
#include "internal.h"

#include <magswim/field.h>

#include <stdlib.h>
#include <string.h>

struct ms_field {
  ms_field_params p;
};

ms_status ms_field_params_default(ms_field_params *p) {
  if (!p) return MS_ERR_NULL;
  memset(p, 0, sizeof *p);
  p->kind = MS_FIELD_PLANAR;
  p->H0 = 1.0;
  p->h0 = 1.0;
  p->omega = 1.0;
  p->phase = 0.0;
  p->mu0 = 1.0;
  return MS_OK;
}

static ms_status field_check(const ms_field_params *p, char *msg) {
  if (p->kind != MS_FIELD_PLANAR && p->kind != MS_FIELD_ROTATING && p->kind != MS_FIELD_CALLBACK)
    return ms__fail(msg, MS_ERR_INVALID, "field kind %d is not planar, rotating or callback",
                    (int)p->kind);
  const double v[5] = {p->H0, p->h0, p->omega, p->phase, p->mu0};
  const char *names[5] = {"H0", "h0", "omega", "phase", "mu0"};
  for (int i = 0; i < 5; i++)
    if (!isfinite(v[i])) return ms__fail(msg, MS_ERR_NONFINITE, "field %s is not finite", names[i]);
  if (!(p->mu0 > 0)) return ms__fail(msg, MS_ERR_INVALID, "field mu0 = %g must be > 0", p->mu0);
  if (!(p->omega > 0))
    return ms__fail(msg, MS_ERR_INVALID, "field omega = %g must be > 0", p->omega);
  if (!isfinite(2.0 * M_PI / p->omega))
    return ms__fail(msg, MS_ERR_INVALID, "field omega = %g is so small its period overflows",
                    p->omega);
  if (p->kind == MS_FIELD_CALLBACK) {
    if (!p->callback) return ms__fail(msg, MS_ERR_NULL, "callback field without a callback");
    return MS_OK;
  }
  if (!(p->H0 > 0)) return ms__fail(msg, MS_ERR_INVALID, "field H0 = %g must be > 0", p->H0);
  if (!(p->h0 >= 0)) return ms__fail(msg, MS_ERR_INVALID, "field h0 = %g must be >= 0", p->h0);
  return MS_OK;
}

ms_status ms_field_create(const ms_field_params *p, ms_field **out) {
  if (out) *out = NULL;
  if (!p || !out) return MS_ERR_NULL;
  ms_status st = field_check(p, NULL);
  if (st != MS_OK) return st;
  ms_field *f = calloc(1, sizeof *f);
  if (!f) return MS_ERR_NOMEM;
  f->p = *p;
  *out = f;
  return MS_OK;
}

void ms_field_destroy(ms_field *f) { free(f); }

ms_status ms_field_eval(const ms_field *f, double t, double H[3]) {
  if (!f || !H) return MS_ERR_NULL;
  if (!isfinite(t)) return MS_ERR_NONFINITE;
  const ms_field_params *p = &f->p;
  double h[3];
  switch (p->kind) {
  case MS_FIELD_CALLBACK: {
    ms_status st = p->callback(t, h, p->user);
    if (st != MS_OK) return MS_ERR_CALLBACK;
    if (!ms__finite3(h)) return MS_ERR_NONFINITE;
    break;
  }
  case MS_FIELD_ROTATING: {
    double ph = p->omega * t + p->phase;
    h[0] = -p->H0;
    h[1] = -p->H0 * p->h0 * cos(ph);
    h[2] = -p->H0 * p->h0 * sin(ph);
    break;
  }
  default: {
    double ph = p->omega * t + p->phase;
    h[0] = -p->H0;
    h[1] = -p->H0 * p->h0 * cos(ph);
    h[2] = 0.0;
    break;
  }
  }
  /* extreme but finite H0, h0 or omega t can still overflow: never hand out Inf or NaN */
  if (!ms__finite3(h)) return MS_ERR_NONFINITE;
  memcpy(H, h, sizeof h);
  return MS_OK;
}

ms_status ms_field_get_params(const ms_field *f, ms_field_params *out) {
  if (!f || !out) return MS_ERR_NULL;
  *out = f->p;
  return MS_OK;
}

double ms_field_period(const ms_field *f) {
  if (!f || !(f->p.omega > 0)) return 0.0;
  return 2.0 * M_PI / f->p.omega;
}

ms_status ms_field_params_check(const ms_field_params *p, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = p ? field_check(p, buf) : ms__fail(buf, MS_ERR_NULL, "field params are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}
