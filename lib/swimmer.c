/* Swimmer parameters, the Mn/Sp mapping (eqs. 24, 25) and the geometry. */
#include "internal.h"
#include "swimmer_internal.h"

#include <stdlib.h>
#include <string.h>

/* Filament length L = N (2a + l) - l (Sec. III A). */
static double filament_length(int n, double a, double l) { return n * (2 * a + l) - l; }

ms_status ms_swimmer_params_default(ms_swimmer_params *p) {
  if (!p) return MS_ERR_NULL;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  return ms_dimensionless_to_params(&d, p, NULL);
}

ms_status ms_dimensionless_default(ms_dimensionless *d) {
  if (!d) return MS_ERR_NULL;
  memset(d, 0, sizeof *d);
  d->Mn = 10.0;
  d->Sp = 3.0;
  d->h0 = 1.0;
  d->C_over_kappa = 1.0;
  d->n_beads = 15;
  d->bead_radius = 1.0;
  d->link_length = 0.2;
  d->R_over_L = 6.0 / filament_length(15, 1.0, 0.2);
  d->chi = 1.0;
  d->viscosity = 1.0;
  d->mu0 = 1.0;
  d->omega = 1.0;
  return MS_OK;
}

static int straight_touching(const ms_swimmer_params *p, size_t np, const double centre[3],
                             const double frame[9], size_t *pi);
static double chain_span(const ms_swimmer_params *p);
static const double identity_frame[9];

static ms_status check_swimmer(const ms_swimmer_params *p, char *msg) {
  if (p->n_beads < 1 || p->n_beads > MS_MAX_BEADS)
    return ms__fail(msg, MS_ERR_INVALID, "n_beads = %d must be in [1, %d]", p->n_beads,
                    MS_MAX_BEADS);
  const double v[6] = {p->bead_radius, p->link_length, p->sphere_radius,
                       p->chi,         p->kappa,       p->twist_modulus};
  const char *names[6] = {"bead_radius", "link_length", "sphere_radius",
                          "chi",         "kappa",       "twist_modulus"};
  for (int i = 0; i < 6; i++)
    if (!isfinite(v[i]))
      return ms__fail(msg, MS_ERR_NONFINITE, "swimmer %s is not finite", names[i]);
  for (int i = 0; i < 6; i++) {
    int may_be_zero = (i == 3 || i == 5); /* chi and C */
    if (may_be_zero ? !(v[i] >= 0) : !(v[i] > 0))
      return ms__fail(msg, MS_ERR_INVALID, "swimmer %s = %g must be %s", names[i], v[i],
                      may_be_zero ? ">= 0" : "> 0");
  }
  /* the straight chain must fit in doubles with room to move: its span, and
   * the link stiffness 12 kappa / l^3 the force units divide by */
  double span = (p->n_beads - 1) * (2 * p->bead_radius + p->link_length) + p->bead_radius +
                p->link_length + p->sphere_radius;
  if (!(span < 1e150))
    return ms__fail(msg, MS_ERR_INVALID, "swimmer of span %g is too large (sizes up to ~1e150)",
                    span);
  double shear = 12.0 * p->kappa / (p->link_length * p->link_length * p->link_length);
  if (!isfinite(shear) || !(shear > 0))
    return ms__fail(msg, MS_ERR_INVALID, "swimmer link stiffness 12 kappa / l^3 = %g is out of range",
                    shear);
  /* the straight chain where ms_swimmer_create() puts it must be resolved
   * by the positions (a link far below the bead size is lost in them) */
  const double centre[3] = {chain_span(p), 0, 0};
  size_t i;
  if (straight_touching(p, (size_t)p->n_beads + 1, centre, identity_frame, &i))
    return ms__fail(msg, MS_ERR_INVALID,
                    "swimmer link_length = %g is lost against positions up to %g: particles %zu "
                    "and %zu of the straight chain would touch",
                    p->link_length, centre[0], i, i + 1);
  return MS_OK;
}

ms_status ms_swimmer_params_check(const ms_swimmer_params *p, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = p ? check_swimmer(p, buf) : ms__fail(buf, MS_ERR_NULL, "swimmer params are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}

static ms_status check_dimensionless(const ms_dimensionless *d, char *msg) {
  const double v[11] = {d->Mn,          d->Sp,          d->h0,  d->C_over_kappa,
                        d->R_over_L,    d->bead_radius, d->link_length, d->chi,
                        d->viscosity,   d->mu0,         d->omega};
  static const char *const names[11] = {"Mn",          "Sp",          "h0",  "C_over_kappa",
                                        "R_over_L",    "bead_radius", "link_length", "chi",
                                        "viscosity",   "mu0",         "omega"};
  for (int i = 0; i < 11; i++)
    if (!isfinite(v[i]))
      return ms__fail(msg, MS_ERR_NONFINITE, "dimensionless %s is not finite", names[i]);
  if (d->n_beads < 1 || d->n_beads > MS_MAX_BEADS)
    return ms__fail(msg, MS_ERR_INVALID, "dimensionless n_beads = %d must be in [1, %d]",
                    d->n_beads, MS_MAX_BEADS);
  for (int i = 0; i < 11; i++) {
    int may_be_zero = i == 2 || i == 3; /* h0 and C/kappa */
    if (i == 7) continue;
    if (may_be_zero ? !(v[i] >= 0) : !(v[i] > 0))
      return ms__fail(msg, MS_ERR_INVALID, "dimensionless %s = %g must be %s", names[i], v[i],
                      may_be_zero ? ">= 0" : "> 0");
  }
  if (!(d->chi > 0 && d->chi < 6))
    return ms__fail(msg, MS_ERR_INVALID,
                    "dimensionless chi = %g must be in (0, 6) (eq. 24 needs 1 - chi/6 > 0)", d->chi);
  return MS_OK;
}

/* The factor (1 - chi/6)(1 + chi/12) of eq. (24). */
static double mn_chi_factor(double chi) { return (1 - chi / 6) * (1 + chi / 12); }

/* The conversion, checked on both sides: the inputs, and the swimmer and
 * field it gives against the checks their creates make, so that it never
 * hands out parameters the library then refuses. with_field: the field is
 * wanted (and checked). */
static ms_status convert(const ms_dimensionless *d, ms_swimmer_params *sw, ms_field_params *fp,
                         int with_field, char *msg) {
  ms_status st = check_dimensionless(d, msg);
  if (st != MS_OK) return st;
  double a = d->bead_radius, l = d->link_length;
  double L = filament_length(d->n_beads, a, l);
  double Kb = 4 * M_PI * d->viscosity * d->omega * pow(L, 4) / pow(d->Sp, 4); /* eq. (25) */
  double kappa = l * Kb / (2 * a + l);
  /* eq. (24) solved for H0 */
  double H0 = sqrt(6 * Kb * mn_chi_factor(d->chi) * d->Mn / (M_PI * d->mu0)) / (d->chi * a * L);
  ms_swimmer_params p = {
      .n_beads = d->n_beads,
      .bead_radius = a,
      .link_length = l,
      .sphere_radius = d->R_over_L * L,
      .chi = d->chi,
      .kappa = kappa,
      .twist_modulus = d->C_over_kappa * kappa,
  };
  char why[MS_MSG_LEN];
  st = check_swimmer(&p, why); /* over- or underflow shows here */
  if (st != MS_OK)
    return ms__fail(msg, st, "these numbers give a swimmer the library refuses: %s", why);
  ms_field_params f;
  ms_field_params_default(&f);
  f.H0 = H0;
  f.h0 = d->h0;
  f.omega = d->omega;
  f.mu0 = d->mu0;
  if (with_field && ms_field_params_check(&f, why, sizeof why) != MS_OK)
    return ms__fail(msg, MS_ERR_INVALID, "these numbers give a field the library refuses: %s", why);
  *sw = p;
  if (fp) {
    fp->H0 = H0;
    fp->h0 = d->h0;
    fp->omega = d->omega;
    fp->mu0 = d->mu0;
  }
  return MS_OK;
}

ms_status ms_dimensionless_to_params(const ms_dimensionless *d, ms_swimmer_params *sw,
                                     ms_field_params *field) {
  if (!d || !sw) return MS_ERR_NULL;
  return convert(d, sw, field, field != NULL, NULL);
}

ms_status ms_dimensionless_check(const ms_dimensionless *d, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_swimmer_params sw;
  ms_status st = d ? convert(d, &sw, NULL, 1, buf)
                   : ms__fail(buf, MS_ERR_NULL, "dimensionless numbers are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}

ms_status ms_dimensionless_from_params(const ms_swimmer_params *sw, const ms_field_params *field,
                                       double viscosity, ms_dimensionless *d) {
  if (!sw || !field || !d) return MS_ERR_NULL;
  ms_status st = check_swimmer(sw, NULL);
  if (st != MS_OK) return st;
  st = ms_field_params_check(field, NULL, 0);
  if (st != MS_OK) return st;
  if (!isfinite(viscosity)) return MS_ERR_NONFINITE;
  if (!(viscosity > 0) || !(sw->chi > 0 && sw->chi < 6)) return MS_ERR_INVALID;
  double a = sw->bead_radius, l = sw->link_length;
  double L = filament_length(sw->n_beads, a, l);
  double Kb = (2 * a + l) * sw->kappa / l;
  double cah = sw->chi * a * field->H0 * L;
  ms_dimensionless r = {
      .Mn = M_PI * field->mu0 * cah * cah / (6 * Kb * mn_chi_factor(sw->chi)), /* eq. (24) */
      .Sp = pow(4 * M_PI * viscosity * field->omega * pow(L, 4) / Kb, 0.25),  /* eq. (25) */
      .h0 = field->h0,
      .C_over_kappa = sw->twist_modulus / sw->kappa,
      .R_over_L = sw->sphere_radius / L,
      .n_beads = sw->n_beads,
      .bead_radius = a,
      .link_length = l,
      .chi = sw->chi,
      .viscosity = viscosity,
      .mu0 = field->mu0,
      .omega = field->omega,
  };
  /* extreme but valid inputs can still overflow the groups */
  const double out[5] = {r.Mn, r.Sp, r.h0, r.C_over_kappa, r.R_over_L};
  for (int i = 0; i < 5; i++)
    if (!isfinite(out[i]) || !(out[i] > 0 || (i == 2 || i == 3)))
      return MS_ERR_NONFINITE;
  *d = r;
  return MS_OK;
}

ms_status ms_swimmer_params_derived(const ms_swimmer_params *p, double *L, double *K_b) {
  if (!p) return MS_ERR_NULL;
  ms_status st = check_swimmer(p, NULL);
  if (st != MS_OK) return st;
  if (L) *L = filament_length(p->n_beads, p->bead_radius, p->link_length);
  if (K_b) *K_b = (2 * p->bead_radius + p->link_length) * p->kappa / p->link_length;
  return MS_OK;
}

/* Distance from bead 1's centre to the sphere's centre in the straight chain. */
static double chain_span(const ms_swimmer_params *p) {
  return (p->n_beads - 1) * (2 * p->bead_radius + p->link_length) + p->bead_radius +
         p->link_length + p->sphere_radius;
}

/* Straight chain behind the sphere: bead n (0-based) at
 * centre - (span - n (2a + l)) e1, so the sphere lands exactly on `centre`;
 * every frame equals `frame`. */
static void straight(const ms_swimmer_params *p, size_t np, const double centre[3],
                     const double frame[9], double *pos, double *axes) {
  double span = chain_span(p);
  for (size_t i = 0; i < np; i++) {
    double back = i + 1 == np ? 0.0 : span - (double)i * (2 * p->bead_radius + p->link_length);
    for (int k = 0; k < 3; k++) pos[3 * i + k] = centre[k] - back * frame[k];
    memcpy(axes + 9 * i, frame, 9 * sizeof(double));
  }
}

static const double identity_frame[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

/* The one contact test of the swimmer calls: centres at most ri + rj apart. */
static int touching(const double *pi, const double *pj, double ri, double rj) {
  double d[3] = {pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]};
  return ms__dot3(d, d) <= (ri + rj) * (ri + rj);
}

/* The first touching pair of the straight chain at `centre` (with the
 * positions exactly as straight() rounds them), or 0. Only neighbours need
 * testing: every coordinate of the rounded positions is monotonic along
 * the chain (rounding is monotonic), so a pair further apart in the chain
 * is at least as far apart in space as the neighbours between them. */
static int straight_touching(const ms_swimmer_params *p, size_t np, const double centre[3],
                             const double frame[9], size_t *pi) {
  double span = chain_span(p);
  double prev[3] = {0, 0, 0};
  for (size_t i = 0; i < np; i++) {
    double back = i + 1 == np ? 0.0 : span - (double)i * (2 * p->bead_radius + p->link_length);
    double cur[3];
    for (int k = 0; k < 3; k++) cur[k] = centre[k] - back * frame[k];
    double ri = i + 1 == np ? p->sphere_radius : p->bead_radius;
    if (i > 0 && touching(prev, cur, p->bead_radius, ri)) {
      *pi = i - 1;
      return 1;
    }
    memcpy(prev, cur, sizeof prev);
  }
  return 0;
}

ms_status ms_swimmer_create(const ms_swimmer_params *p, ms_swimmer **out) {
  if (out) *out = NULL;
  if (!p || !out) return MS_ERR_NULL;
  ms_status st = check_swimmer(p, NULL);
  if (st != MS_OK) return st;
  ms_swimmer *s = calloc(1, sizeof *s);
  if (!s) return MS_ERR_NOMEM;
  s->p = *p;
  s->np = (size_t)p->n_beads + 1;
  s->pos = malloc(3 * s->np * sizeof(double));
  s->axes = malloc(9 * s->np * sizeof(double));
  if (!s->pos || !s->axes) {
    ms_swimmer_destroy(s);
    return MS_ERR_NOMEM;
  }
  const double centre[3] = {chain_span(p), 0, 0};
  straight(p, s->np, centre, identity_frame, s->pos, s->axes);
  *out = s;
  return MS_OK;
}

void ms_swimmer_destroy(ms_swimmer *s) {
  if (!s) return;
  free(s->pos);
  free(s->axes);
  free(s);
}

ms_status ms_swimmer_get_params(const ms_swimmer *s, ms_swimmer_params *out) {
  if (!s || !out) return MS_ERR_NULL;
  *out = s->p;
  return MS_OK;
}

size_t ms_swimmer_n_particles(const ms_swimmer *s) { return s ? s->np : 0; }

ms_status ms_swimmer_place(ms_swimmer *s, const double sphere_centre[3], const double frame[9]) {
  if (!s) return MS_ERR_NULL;
  if (!sphere_centre || !frame)
    return ms__fail(s->msg, MS_ERR_NULL, "place: %s is NULL", !frame ? "frame" : "sphere_centre");
  for (int k = 0; k < 9; k++)
    if (!isfinite(frame[k]))
      return ms__fail(s->msg, MS_ERR_NONFINITE, "place: frame entry %d is not finite", k);
  if (!ms__finite3(sphere_centre))
    return ms__fail(s->msg, MS_ERR_NONFINITE, "place: sphere_centre is not finite");
  double defect = ms__frame_defect(frame);
  if (!(defect <= MS_FRAME_TOL))
    return ms__fail(s->msg, MS_ERR_FRAME,
                    "place: frame departs from orthonormal right-handed by %.3g (> %g)", defect,
                    MS_FRAME_TOL);
  size_t i;
  if (straight_touching(&s->p, s->np, sphere_centre, frame, &i))
    return ms__fail(s->msg, MS_ERR_OVERLAP,
                    "place: at the centre (%.6g, %.6g, %.6g) positions cannot resolve the chain: "
                    "particles %zu and %zu would touch",
                    sphere_centre[0], sphere_centre[1], sphere_centre[2], i, i + 1);
  straight(&s->p, s->np, sphere_centre, frame, s->pos, s->axes);
  s->msg[0] = '\0';
  return MS_OK;
}

ms_status ms_swimmer_get_positions(const ms_swimmer *s, double *buf, size_t len) {
  if (!s || !buf) return MS_ERR_NULL;
  if (len != 3 * s->np) return MS_ERR_SIZE;
  memcpy(buf, s->pos, len * sizeof(double));
  return MS_OK;
}

int ms__find_overlap(size_t n, const double *pos, const double *radius, size_t lo, size_t hi,
                     size_t *pi, size_t *pj) {
  for (size_t i = lo; i < hi; i++) {
    for (size_t j = 0; j < n; j++) {
      if (j == i || (j >= lo && j < i)) continue; /* each pair once */
      double d[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                     pos[3 * i + 2] - pos[3 * j + 2]};
      double r = radius[i] + radius[j];
      if (ms__dot3(d, d) <= r * r) {
        *pi = i < j ? i : j;
        *pj = i < j ? j : i;
        return 1;
      }
    }
  }
  return 0;
}

ms_status ms_swimmer_set_positions(ms_swimmer *s, const double *buf, size_t len) {
  if (!s) return MS_ERR_NULL;
  if (!buf) return ms__fail(s->msg, MS_ERR_NULL, "set_positions: buf is NULL");
  if (len != 3 * s->np)
    return ms__fail(s->msg, MS_ERR_SIZE, "set_positions: len = %zu, the swimmer has 3 x %zu", len,
                    s->np);
  for (size_t i = 0; i < len; i++)
    if (!isfinite(buf[i]))
      return ms__fail(s->msg, MS_ERR_NONFINITE, "set_positions: particle %zu is not finite", i / 3);
  for (size_t i = 0; i < s->np; i++) {
    for (size_t j = i + 1; j < s->np; j++) {
      double ri = ms__swimmer_radius(s, i), rj = ms__swimmer_radius(s, j);
      if (touching(buf + 3 * i, buf + 3 * j, ri, rj)) {
        double d[3] = {buf[3 * i] - buf[3 * j], buf[3 * i + 1] - buf[3 * j + 1],
                       buf[3 * i + 2] - buf[3 * j + 2]};
        return ms__fail(s->msg, MS_ERR_OVERLAP,
                        "set_positions: particles %zu and %zu touch (distance %.6g, radii %g + %g)",
                        i, j, ms__norm3(d), ri, rj);
      }
    }
  }
  memcpy(s->pos, buf, len * sizeof(double));
  s->msg[0] = '\0';
  return MS_OK;
}

ms_status ms_swimmer_get_axes(const ms_swimmer *s, double *buf, size_t len) {
  if (!s || !buf) return MS_ERR_NULL;
  if (len != 9 * s->np) return MS_ERR_SIZE;
  memcpy(buf, s->axes, len * sizeof(double));
  return MS_OK;
}

ms_status ms_swimmer_set_axes(ms_swimmer *s, const double *buf, size_t len) {
  if (!s) return MS_ERR_NULL;
  if (!buf) return ms__fail(s->msg, MS_ERR_NULL, "set_axes: buf is NULL");
  if (len != 9 * s->np)
    return ms__fail(s->msg, MS_ERR_SIZE, "set_axes: len = %zu, the swimmer has 9 x %zu", len, s->np);
  for (size_t i = 0; i < len; i++)
    if (!isfinite(buf[i]))
      return ms__fail(s->msg, MS_ERR_NONFINITE, "set_axes: frame of particle %zu is not finite",
                      i / 9);
  for (size_t i = 0; i < s->np; i++)
    if (!(ms__frame_defect(buf + 9 * i) <= MS_FRAME_TOL))
      return ms__fail(s->msg, MS_ERR_FRAME,
                      "set_axes: frame of particle %zu departs from orthonormal right-handed by %.3g",
                      i, ms__frame_defect(buf + 9 * i));
  memcpy(s->axes, buf, len * sizeof(double));
  s->msg[0] = '\0';
  return MS_OK;
}

const char *ms_swimmer_last_error(const ms_swimmer *s) { return s ? s->msg : "NULL swimmer"; }

ms_status ms_swimmer_sphere_centre(const ms_swimmer *s, double out[3]) {
  if (!s || !out) return MS_ERR_NULL;
  memcpy(out, s->pos + 3 * (s->np - 1), 3 * sizeof(double));
  return MS_OK;
}
