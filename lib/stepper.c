/* The stepper handle: scene assembly, the right-hand side (eqs. 1-2 with
 * 3-11), state checks, the driver and the getters. The two methods live in
 * stepper_explicit.c and stepper_implicit.c. */
#include "stepper_internal.h"

#include "elastica.h"
#include "fcm_wall.h"
#include "fluid_internal.h"
#include "swimmer_internal.h"

#include <stdlib.h>
#include <string.h>

ms_status ms_stepper_params_default(ms_stepper_params *p) {
  if (!p) return MS_ERR_NULL;
  memset(p, 0, sizeof *p);
  p->method = MS_METHOD_IMPLICIT;
  p->dt = 0.0;
  p->t0 = 0.0;
  p->length_tol = 1e-3;
  p->penalty_scale = 1.0;
  p->magnetic_cross_coupling = 1;
  p->newton_tol = 0.0; /* automatic: MS_NEWTON_TOL_FIXED or MS_NEWTON_TOL_ADAPTIVE x tol */
  p->newton_max_iter = 10;
  /* adaptive steps at the tolerance docs/choosing.md recommends: on the
   * paper's swimmer 356 steps a period for U within 3.5e-4, against 1000
   * fixed steps of T/1000 */
  p->tol = 3e-5;
  return MS_OK;
}

static ms_status check_params(const ms_stepper_params *p, char *msg) {
  if (p->method != MS_METHOD_IMPLICIT && p->method != MS_METHOD_EXPLICIT)
    return ms__fail(msg, MS_ERR_INVALID, "method %d is neither implicit nor explicit",
                    (int)p->method);
  const double v[6] = {p->dt, p->t0, p->length_tol, p->penalty_scale, p->newton_tol, p->tol};
  const char *names[6] = {"dt", "t0", "length_tol", "penalty_scale", "newton_tol", "tol"};
  for (int i = 0; i < 6; i++)
    if (!isfinite(v[i])) return ms__fail(msg, MS_ERR_NONFINITE, "stepper %s is not finite", names[i]);
  if (p->method == MS_METHOD_EXPLICIT ? !(p->dt > 0) : !(p->dt >= 0))
    return ms__fail(msg, MS_ERR_INVALID, "dt = %g must be > 0%s", p->dt,
                    p->method == MS_METHOD_EXPLICIT ? " for the explicit method" : " (0: default)");
  if (!(p->length_tol > 0 && p->length_tol < 0.5))
    return ms__fail(msg, MS_ERR_INVALID, "length_tol = %g must be in (0, 0.5)", p->length_tol);
  if (!(p->penalty_scale > 0))
    return ms__fail(msg, MS_ERR_INVALID, "penalty_scale = %g must be > 0", p->penalty_scale);
  if (p->magnetic_cross_coupling != 0 && p->magnetic_cross_coupling != 1)
    return ms__fail(msg, MS_ERR_INVALID, "magnetic_cross_coupling = %d must be 0 or 1",
                    p->magnetic_cross_coupling);
  if (!(p->newton_tol == 0 || (p->newton_tol > 0 && p->newton_tol < 1e-2)))
    return ms__fail(msg, MS_ERR_INVALID, "newton_tol = %g must be 0 (automatic) or in (0, 1e-2)",
                    p->newton_tol);
  if (!(p->tol >= 0 && p->tol < 1e-2))
    return ms__fail(msg, MS_ERR_INVALID, "tol = %g must be in [0, 1e-2) (0: fixed steps)", p->tol);
  /* tol, like newton_tol, is the implicit method's: the explicit one ignores it */
  if (p->method == MS_METHOD_IMPLICIT && p->tol > 0 && p->newton_tol > 0 && !(p->newton_tol < 0.1 * p->tol))
    return ms__fail(msg, MS_ERR_INVALID,
                    "newton_tol = %g must be below a tenth of tol = %g, or the error estimate "
                    "measures the Newton iteration",
                    p->newton_tol, p->tol);
  if (p->dt > 0 && !ms__time_resolves(p->t0, p->dt))
    return ms__fail(msg, MS_ERR_INVALID,
                    "t0 = %.17g is more than 2^32 steps of dt = %g from 0: the time (a double) "
                    "cannot follow such steps; start the clock near 0 (the field's phase sets "
                    "the origin)",
                    p->t0, p->dt);
  if (p->newton_max_iter < 2 || p->newton_max_iter > 200)
    return ms__fail(msg, MS_ERR_INVALID, "newton_max_iter = %d must be in [2, 200]",
                    p->newton_max_iter);
  return MS_OK;
}

ms_status ms_stepper_params_check(const ms_stepper_params *p, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = p ? check_params(p, buf) : ms__fail(buf, MS_ERR_NULL, "stepper params are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}

void ms_stepper_destroy(ms_stepper *s) {
  if (!s) return;
  ms__mag_destroy(s->mag);
  if (s->mag_solo)
    for (size_t k = 0; k < s->nswim; k++) ms__mag_destroy(s->mag_solo[k]);
  free(s->mag_solo);
  ms__mobility_destroy(s->mob);
  double *bufs[] = {s->scene.radius, s->scene.chi, s->penalty, s->pos, s->axes, s->prev_pos,
                    s->prev_axes, s->prev_vel, s->prev_rot, s->inc, s->inc2, s->vel, s->rot, s->force,
                    s->torque, s->gen, s->w, s->tpos, s->taxes, s->xpos, s->xaxes, s->K,
                    s->Kmag, s->Kmag_spare, s->J, s->u, s->du, s->res, s->u_hist, s->pred, s->u_try, s->res_try, s->fd_plus, s->fd_minus};
  for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++) free(bufs[i]);
  free(s->scene.group);
  free(s->scene.first);
  free(s->scene.links);
  free(s->ipiv);
  free(s->Jf);
  free(s->rf);
  free(s->Kf);
  free(s->snapshot);
  free(s->swimmers);
  free(s);
}

/* Largest |H| over one field period, sampled at 64 points (exact to 0.1 %
 * for the built-in fields, whose magnitude varies as a single harmonic). */
static double peak_field(const ms_field *f, double t0) {
  double T = ms_field_period(f), peak = 0.0;
  for (int k = 0; k < 64; k++) {
    double H[3];
    if (ms_field_eval(f, t0 + T * k / 64.0, H) != MS_OK) continue;
    double h = ms__norm3(H);
    if (h > peak) peak = h;
  }
  return peak;
}

/* Tension in the middle of a long straight chain of beads (radius a,
 * centres r apart, susceptibility chi) aligned with a field of magnitude H:
 * each moment m = alpha H / (1 - alpha zeta(3) / (pi r^3)) with
 * alpha = (4/3) pi chi a^3 (eqs. 3-4 summed along the chain), and the pairs
 * straddling the middle pull with 6 mu0 m^2 zeta(3) / (4 pi r^4) in all. */
static double chain_tension(double a, double r, double chi, double H, double mu0) {
  const double zeta3 = 1.2020569031595943;
  double alpha = 4.0 / 3.0 * M_PI * chi * a * a * a;
  double denom = 1.0 - alpha * zeta3 / (M_PI * r * r * r);
  if (!(denom > 0.05)) denom = 0.05; /* beyond chi ~ 6 the estimate is only a scale */
  double m = alpha * H / denom;
  return 6.0 * mu0 * m * m * zeta3 / (4.0 * M_PI * r * r * r * r);
}

/* Flattens the swimmers into the scene arrays and the state. */
static ms_status build_scene(ms_stepper *s, ms_swimmer *const *sw) {
  size_t np = 0, nl = 0;
  for (size_t k = 0; k < s->nswim; k++) {
    np += sw[k]->np;
    nl += (size_t)sw[k]->p.n_beads; /* N - 1 bead links and one to the sphere */
  }
  s->np = np;
  s->ndof = 6 * np;
  ms__scene *sc = &s->scene;
  sc->np = np;
  sc->nlinks = nl;
  sc->nswim = s->nswim;
  sc->radius = malloc(np * sizeof(double));
  sc->chi = malloc(np * sizeof(double));
  sc->group = malloc(np * sizeof(int));
  sc->first = malloc((s->nswim + 1) * sizeof(size_t));
  sc->links = malloc(nl * sizeof(ms__link));
  s->penalty = malloc(nl * sizeof(double));
  if (!sc->radius || !sc->chi || !sc->group || !sc->first || !sc->links || !s->penalty)
    return MS_ERR_NOMEM;
  size_t i0 = 0, l0 = 0;
  s->min_radius = INFINITY;
  ms_field_params fp;
  ms_field_get_params(s->field, &fp);
  s->mu0 = fp.mu0; /* fields are immutable: read once, not on every evaluation */
  double Hpeak = peak_field(s->field, s->p.t0);
  for (size_t k = 0; k < s->nswim; k++) {
    const ms_swimmer *w = sw[k];
    sc->first[k] = i0;
    for (size_t i = 0; i < w->np; i++) {
      int sphere = i + 1 == w->np;
      sc->radius[i0 + i] = ms__swimmer_radius(w, i);
      sc->chi[i0 + i] = sphere ? 0.0 : w->p.chi; /* the sphere is not magnetic */
      sc->group[i0 + i] = (int)k;
      if (sc->radius[i0 + i] < s->min_radius) s->min_radius = sc->radius[i0 + i];
      if (i + 1 < w->np) {
        ms__link *L = &sc->links[l0];
        L->i = i0 + i;
        L->j = i0 + i + 1;
        L->length = w->p.link_length;
        L->kappa = w->p.kappa;
        L->twist = w->p.twist_modulus;
        /* the default tension stiffness: 24 kappa / l^3, raised where the
         * magnetic tension would otherwise stretch a link by more than half
         * the length tolerance (short or strongly driven filaments) */
        double Ft = chain_tension(w->p.bead_radius, 2 * w->p.bead_radius + w->p.link_length,
                                  w->p.chi, Hpeak, fp.mu0);
        double k_force = 2.0 * Ft / (L->length * s->p.length_tol);
        double k_shear = ms__elastica_default_penalty(L);
        s->penalty[l0] = s->p.penalty_scale * (k_force > k_shear ? k_force : k_shear);
        l0++;
      }
    }
    i0 += w->np;
  }
  sc->first[s->nswim] = i0;
  return ms__elastica_validate(np, nl, sc->links, s->penalty, sc->radius, s->msg);
}

/* Copies the swimmers' current state into the stepper. */
static void gather_state(ms_stepper *s) {
  for (size_t k = 0; k < s->nswim; k++) {
    size_t i0 = s->scene.first[k];
    memcpy(s->pos + 3 * i0, s->swimmers[k]->pos, 3 * s->swimmers[k]->np * sizeof(double));
    memcpy(s->axes + 9 * i0, s->swimmers[k]->axes, 9 * s->swimmers[k]->np * sizeof(double));
  }
}

/* Writes the stepper's state back into the swimmers. */
void ms__stepper_scatter(ms_stepper *s) {
  for (size_t k = 0; k < s->nswim; k++) {
    size_t i0 = s->scene.first[k];
    memcpy(s->swimmers[k]->pos, s->pos + 3 * i0, 3 * s->swimmers[k]->np * sizeof(double));
    memcpy(s->swimmers[k]->axes, s->axes + 9 * i0, 9 * s->swimmers[k]->np * sizeof(double));
  }
}

static double *alloc_doubles(size_t n, int *fail) {
  double *p = calloc(n ? n : 1, sizeof(double));
  if (!p) *fail = 1;
  return p;
}

/* Which swimmer particle i of the scene belongs to, and its place in it. */
static void describe_particle(const ms_stepper *s, size_t i, char *buf, size_t len) {
  size_t k = 0;
  while (k + 1 < s->nswim && i >= s->scene.first[k + 1]) k++;
  size_t local = i - s->scene.first[k], n = s->scene.first[k + 1] - s->scene.first[k];
  if (local + 1 == n)
    snprintf(buf, len, "%zu (swimmer %zu's sphere)", i, k);
  else
    snprintf(buf, len, "%zu (swimmer %zu's bead %zu)", i, k, local);
}

/* Creation failures: the message goes to the caller's buffer, the stepper is freed. */
static ms_status create_fail(ms_stepper *s, ms_status st, char *msg) {
  if (s && s->msg[0] && !msg[0]) ms__copy_msg(msg, MS_MSG_LEN, s->msg);
  ms_stepper_destroy(s);
  if (!msg[0]) ms__fail(msg, st, "stepper create: %s", ms_strerror(st));
  return st;
}

static ms_status create(const ms_stepper_params *p, ms_swimmer *const *swimmers, size_t nswim,
                        const ms_field *field, ms_fluid *fluid, ms_stepper **out, char *msg) {
  if (out) *out = NULL;
  if (!p || !swimmers || !field || !fluid || !out)
    return ms__fail(msg, MS_ERR_NULL, "stepper create: %s is NULL",
                    !p ? "params" : !swimmers ? "swimmers" : !field ? "field" : !fluid ? "fluid" : "out");
  ms_status st = check_params(p, msg);
  if (st != MS_OK) return st;
  if (nswim == 0) return ms__fail(msg, MS_ERR_INVALID, "stepper create: no swimmers (nswim = 0)");
  for (size_t k = 0; k < nswim; k++) {
    if (!swimmers[k]) return ms__fail(msg, MS_ERR_NULL, "stepper create: swimmer %zu is NULL", k);
    for (size_t j = 0; j < k; j++)
      if (swimmers[j] == swimmers[k])
        return ms__fail(msg, MS_ERR_INVALID, "stepper create: swimmers %zu and %zu are the same one",
                        j, k);
  }
  ms_stepper *s = calloc(1, sizeof *s);
  if (!s) return ms__fail(msg, MS_ERR_NOMEM, "stepper create: out of memory");
  s->p = *p;
  if (s->p.method == MS_METHOD_EXPLICIT) s->p.tol = 0.0; /* fixed steps of dt */
  if (s->p.newton_tol == 0)
    s->p.newton_tol = s->p.tol > 0 ? MS_NEWTON_TOL_ADAPTIVE * s->p.tol : MS_NEWTON_TOL_FIXED;
  s->nswim = nswim;
  s->field = field;
  s->fluid = fluid;
  s->swimmers = malloc(nswim * sizeof *s->swimmers);
  if (!s->swimmers) return create_fail(s, MS_ERR_NOMEM, msg);
  memcpy(s->swimmers, swimmers, nswim * sizeof *s->swimmers);
  st = build_scene(s, swimmers);
  if (st != MS_OK) return create_fail(s, st, msg);
  /* the fluid must have been made for exactly these particles: same count,
   * same radii in the same order (its envelopes and grid depend on them) */
  const double *fr = ms__fluid_radii(fluid);
  int same = ms_fluid_n_particles(fluid) == s->np && fr != NULL;
  for (size_t i = 0; same && i < s->np; i++) same = fr[i] == s->scene.radius[i];
  if (!same) {
    ms__fail(s->msg, MS_ERR_SIZE,
             "stepper create: the fluid was made for %zu particles, not for the swimmers' %zu "
             "of these radii (ms_fluid_create_for_swimmers)",
             ms_fluid_n_particles(fluid), s->np);
    return create_fail(s, MS_ERR_SIZE, msg);
  }
  size_t np = s->np, nd = s->ndof;
  int fail = 0;
  s->pos = alloc_doubles(3 * np, &fail);
  s->axes = alloc_doubles(9 * np, &fail);
  s->prev_pos = alloc_doubles(3 * np, &fail);
  s->prev_axes = alloc_doubles(9 * np, &fail);
  s->prev_vel = alloc_doubles(3 * np, &fail);
  s->prev_rot = alloc_doubles(3 * np, &fail);
  s->inc = alloc_doubles(nd, &fail);
  s->inc2 = alloc_doubles(nd, &fail);
  s->vel = alloc_doubles(3 * np, &fail);
  s->rot = alloc_doubles(3 * np, &fail);
  s->force = alloc_doubles(3 * np, &fail);
  s->torque = alloc_doubles(3 * np, &fail);
  s->gen = alloc_doubles(nd, &fail);
  s->w = alloc_doubles(nd, &fail);
  s->tpos = alloc_doubles(3 * np, &fail);
  s->taxes = alloc_doubles(9 * np, &fail);
  s->xpos = alloc_doubles(3 * np, &fail);
  s->xaxes = alloc_doubles(9 * np, &fail);
  /* also used by ms_stepper_stiffness() with either method */
  s->pred = alloc_doubles(nd, &fail);
  s->fd_plus = alloc_doubles(3 * np, &fail);
  s->fd_minus = alloc_doubles(3 * np, &fail);
  if (p->method == MS_METHOD_IMPLICIT) {
    s->K = alloc_doubles(nd * nd, &fail);
    s->Kmag = alloc_doubles(nd * nd, &fail);
    s->Kmag_spare = alloc_doubles(nd * nd, &fail);
    s->J = alloc_doubles(nd * nd, &fail);
    s->Jf = malloc(nd * nd * sizeof(float));
    s->rf = malloc(nd * sizeof(float));
    size_t big = 0; /* the largest swimmer's degrees of freedom */
    for (size_t g = 0; g < nswim; g++) {
      size_t k = 6 * (s->scene.first[g + 1] - s->scene.first[g]);
      if (k > big) big = k;
    }
    s->Kf = malloc(big * big * sizeof(float));
    if (!s->Jf || !s->rf || !s->Kf) fail = 1;
    s->ipiv = calloc(nd, sizeof(int));
    if (!s->ipiv) fail = 1;
    s->u = alloc_doubles(nd, &fail);
    s->du = alloc_doubles(nd, &fail);
    s->res = alloc_doubles(nd, &fail);
    s->u_hist = alloc_doubles(nd, &fail);
    s->u_try = alloc_doubles(nd, &fail);
    s->res_try = alloc_doubles(nd, &fail);
  }
  if (fail) return create_fail(s, MS_ERR_NOMEM, msg);
  ms__mag_params mp;
  ms__mag_params_default(&mp);
  mp.cross_coupling = p->magnetic_cross_coupling;
  st = ms__mag_create(np, s->scene.radius, s->scene.chi, s->scene.group, &mp, &s->mag);
  if (st == MS_OK && nswim > 1 && p->method == MS_METHOD_IMPLICIT) {
    s->mag_solo = calloc(nswim, sizeof *s->mag_solo);
    if (!s->mag_solo) st = MS_ERR_NOMEM;
    for (size_t k = 0; k < nswim && st == MS_OK; k++) {
      size_t i0 = s->scene.first[k], nk = s->scene.first[k + 1] - i0;
      st = ms__mag_create(nk, s->scene.radius + i0, s->scene.chi + i0, s->scene.group + i0, &mp,
                          &s->mag_solo[k]);
    }
  }
  if (st == MS_OK && p->method == MS_METHOD_IMPLICIT) st = ms__mobility_create(fluid, &s->mob, s->msg);
  if (st != MS_OK) {
    ms__fail(s->msg, st, "stepper create: the magnetic or auxiliary fluid workspace: %s",
             ms_strerror(st));
    return create_fail(s, st, msg);
  }
  s->snapshot = malloc(ms__stepper_snapshot_size(s));
  if (!s->snapshot) return create_fail(s, MS_ERR_NOMEM, msg);
  gather_state(s);
  s->wall_check = ms__fluid_backend(fluid) == MS_FLUID_WALL;
  s->period = ms_field_period(field);
  s->t = p->t0;
  s->dt = p->dt > 0 ? p->dt : s->period / 1000.0;
  s->h_next = s->dt;
  if (!ms__time_resolves(s->t, s->dt)) {
    ms__fail(s->msg, MS_ERR_INVALID,
             "t0 = %.17g is more than 2^32 default steps (T / 1000 = %g) from 0: the time (a "
             "double) cannot follow such steps; start the clock near 0 (the field's phase sets "
             "the origin)",
             s->t, s->dt);
    return create_fail(s, MS_ERR_INVALID, msg);
  }
  /* the start must already be a valid state */
  double len_err = ms__elastica_length_error(s->scene.nlinks, s->scene.links, s->pos, s->axes,
                                             s->scene.radius);
  st = ms__stepper_check_state(s, s->pos, s->axes, len_err);
  if (st != MS_OK) return create_fail(s, st, msg);
  s->max_len_err = len_err;
  *out = s;
  return MS_OK;
}

ms_status ms_stepper_create_ex(const ms_stepper_params *p, ms_swimmer *const *swimmers,
                               size_t nswim, const ms_field *field, ms_fluid *fluid,
                               ms_stepper **out, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = create(p, swimmers, nswim, field, fluid, out, buf);
  ms__copy_msg(msg, msglen, st == MS_OK ? "" : buf);
  return st;
}

ms_status ms_stepper_create(const ms_stepper_params *p, ms_swimmer *const *swimmers,
                            size_t nswim, const ms_field *field, ms_fluid *fluid,
                            ms_stepper **out) {
  return ms_stepper_create_ex(p, swimmers, nswim, field, fluid, out, NULL, 0);
}

ms_status ms__stepper_forces(ms_stepper *s, const double *pos, const double *axes, double t,
                             double *len_err) {
  double H[3];
  ms_status st = ms_field_eval(s->field, t, H);
  if (st != MS_OK)
    return ms__fail(s->msg, st, "field evaluation at t = %.17g failed: %s", t, ms_strerror(st));
  double c0 = ms__clock();
  st = ms__mag_forces(s->mag, pos, H, s->mu0, s->force);
  double c1 = ms__clock();
  s->prof[MS__P_MAG] += c1 - c0;
  if (st != MS_OK)
    return ms__fail(s->msg, st, "magnetic solve at t = %.17g: %s", t, ms__mag_error(s->mag));
  if (s->mag_copy) memcpy(s->mag_copy, s->force, 3 * s->np * sizeof(double));
  memset(s->torque, 0, 3 * s->np * sizeof(double));
  ms__elastica_forces(s->scene.nlinks, s->scene.links, s->penalty, pos, axes, s->scene.radius,
                      s->force, s->torque, len_err);
  s->prof[MS__P_LINKS] += ms__clock() - c1;
  s->rhs_evals++;
  return MS_OK;
}

static ms_status check_state(ms_stepper *s, const double *pos, const double *axes,
                             double len_err);

ms_status ms__stepper_check_state(ms_stepper *s, const double *pos, const double *axes,
                                  double len_err) {
  double c0 = ms__clock();
  ms_status st = check_state(s, pos, axes, len_err);
  s->prof[MS__P_CHECKS] += ms__clock() - c0;
  return st;
}

static ms_status check_state(ms_stepper *s, const double *pos, const double *axes,
                             double len_err) {
  for (size_t i = 0; i < 3 * s->np; i++)
    if (!isfinite(pos[i]))
      return ms__fail(s->msg, MS_ERR_UNSTABLE, "non-finite position of particle %zu at t = %.17g",
                      i / 3, s->t);
  for (size_t i = 0; i < 9 * s->np; i++)
    if (!isfinite(axes[i]))
      return ms__fail(s->msg, MS_ERR_UNSTABLE, "non-finite axes of particle %zu at t = %.17g",
                      i / 9, s->t);
  if (!(len_err <= s->p.length_tol))
    return ms__fail(s->msg, MS_ERR_LENGTH,
                    "link length error %.3g exceeds length_tol %.3g after t = %.17g "
                    "(step too large or penalty too soft)",
                    len_err, s->p.length_tol, s->t);
  size_t i, j;
  if (s->wall_check && (i = ms__wall_check_heights(s->np, pos, s->scene.radius)) < s->np)
    return ms__fail(s->msg, MS_ERR_OVERLAP,
                    "particle %zu touches the wall (centre at z = %.6g, radius %g) after t = %.17g",
                    i, pos[3 * i + 2], s->scene.radius[i], s->t);
  if (ms__find_overlap(s->np, pos, s->scene.radius, 0, s->np, &i, &j)) {
    double d[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                   pos[3 * i + 2] - pos[3 * j + 2]};
    char pi[64], pj[64];
    describe_particle(s, i, pi, sizeof pi);
    describe_particle(s, j, pj, sizeof pj);
    return ms__fail(s->msg, MS_ERR_OVERLAP,
                    "particles %s and %s touch (distance %.6g, radii %g + %g) after t = %.17g",
                    pi, pj, ms__norm3(d), s->scene.radius[i], s->scene.radius[j], s->t);
  }
  return MS_OK;
}

void ms__stepper_accept(ms_stepper *s, const double *pos, const double *axes, double h,
                        double len_err) {
  if (pos != s->pos) memcpy(s->pos, pos, 3 * s->np * sizeof(double));
  if (axes != s->axes) memcpy(s->axes, axes, 9 * s->np * sizeof(double));
  s->t += h;
  s->last_h = h;
  s->steps++;
  if (len_err > s->max_len_err) s->max_len_err = len_err;
  ms__elastica_diag d;
  ms__elastica_diagnostics(s->scene.nlinks, s->scene.links, s->penalty, s->pos, s->axes,
                           s->scene.radius, &d);
  if (d.max_rotation > s->max_rotation) s->max_rotation = d.max_rotation;
  if (d.max_tension > s->max_tension) s->max_tension = d.max_tension;
  ms__stepper_scatter(s);
}

void ms__orthonormalise(double a[9]) {
  double n = ms__norm3(a);
  for (int k = 0; k < 3; k++) a[k] /= n;
  double d = ms__dot3(a, a + 3);
  for (int k = 0; k < 3; k++) a[3 + k] -= d * a[k];
  n = ms__norm3(a + 3);
  for (int k = 0; k < 3; k++) a[3 + k] /= n;
  ms__cross3(a, a + 3, a + 6);
}

void ms__rotate_frame(const double phi[3], const double in[9], double out[9]) {
  double th = ms__norm3(phi);
  /* Rodrigues: v' = v + s (phi x v) + c phi x (phi x v), with s = sin(th)/th
   * and c = (1 - cos th)/th^2, by series below th = 1e-4 (error < th^4/120) */
  double sc, cc;
  if (th < 1e-4) {
    sc = 1 - th * th / 6;
    cc = 0.5 - th * th / 24;
  } else {
    sc = sin(th) / th;
    cc = (1 - cos(th)) / (th * th);
  }
  for (int r = 0; r < 3; r++) {
    double c1[3], c2[3];
    ms__cross3(phi, in + 3 * r, c1);
    ms__cross3(phi, c1, c2);
    for (int k = 0; k < 3; k++) out[3 * r + k] = in[3 * r + k] + sc * c1[k] + cc * c2[k];
  }
  ms__orthonormalise(out);
}

/* Fixed steps of dt from time t: refused where the time cannot follow them. */
static ms_status check_time(ms_stepper *s, double t, const char *what) {
  if (ms__time_resolves(t, s->dt)) return MS_OK;
  return ms__fail(s->msg, MS_ERR_INVALID,
                  "%s = %.17g is more than 2^32 steps of dt = %g from 0: the time (a double) "
                  "cannot follow such steps; start the clock near 0 (the field's phase sets "
                  "the origin)",
                  what, t, s->dt);
}

void ms__stepper_begin(ms_stepper *s) {
  ms__stepper_snapshot(s, s->snapshot, 0);
  s->kmag_guard = 1;
  s->kmag_swapped = 0;
}

void ms__stepper_put_back(ms_stepper *s) {
  uint64_t rhs = s->rhs_evals, jac = s->jac_builds, rej = s->rejected;
  ms__stepper_snapshot(s, s->snapshot, 1);
  s->rhs_evals = rhs;
  s->jac_builds = jac;
  s->rejected = rej;
}

void ms__stepper_end(ms_stepper *s, ms_status st) {
  s->kmag_guard = 0;
  if (st == MS_OK) return;
  ms__stepper_put_back(s);
  if (s->kmag_swapped) { /* the last good magnetic Jacobian is in the spare buffer */
    double *k = s->Kmag;
    s->Kmag = s->Kmag_spare;
    s->Kmag_spare = k;
    s->kmag_swapped = 0;
  }
  ms__stepper_scatter(s);
}

/* One step of the method (adaptive: of at most h); a failure puts the whole
 * state back as it was before the step. */
static ms_status take(ms_stepper *s, double h) {
  double c0 = ms__clock();
  ms__stepper_begin(s);
  ms_status st = s->p.method == MS_METHOD_EXPLICIT ? ms__step_explicit(s, h)
                 : s->p.tol > 0                   ? ms__step_adaptive(s, h)
                                                  : ms__step_implicit(s, h);
  ms__stepper_end(s, st);
  s->prof[MS__P_TOTAL] += ms__clock() - c0;
  return st;
}

ms_status ms_stepper_step(ms_stepper *s) {
  if (!s) return MS_ERR_NULL;
  s->msg[0] = '\0';
  if (s->p.tol == 0) {
    ms_status st = check_time(s, s->t + s->dt, "the time after the step");
    if (st != MS_OK) return st;
  }
  return take(s, s->p.tol > 0 ? INFINITY : s->dt);
}

ms_status ms_stepper_advance(ms_stepper *s, double t_end) {
  if (!s) return MS_ERR_NULL;
  if (!isfinite(t_end)) return ms__fail(s->msg, MS_ERR_NONFINITE, "t_end is not finite");
  if (t_end < s->t)
    return ms__fail(s->msg, MS_ERR_INVALID, "t_end = %.17g is before the current time %.17g",
                    t_end, s->t);
  s->msg[0] = '\0';
  if (s->p.tol == 0) {
    ms_status st = check_time(s, t_end, "t_end");
    if (st != MS_OK) return st;
  }
  /* Steps of dt, except that a remainder between dt and 2 dt is split into
   * two equal steps, so consecutive steps never differ by more than a factor
   * of two (variable-step BDF2 is zero-stable below 1 + sqrt 2). A remainder
   * below 1e-9 dt is round-off of the time sum, not a step. */
  const double slack = 1e-9 * s->dt;
  while (t_end - s->t > slack) {
    if (s->p.tol > 0) {
      /* adaptive: never overshoot; a remainder below twice the next step is
       * split in two so the landing step stays within the ratio limit */
      double rem = t_end - s->t, lim = rem < 2 * s->h_next ? (rem <= s->h_next ? rem : rem / 2) : INFINITY;
      ms_status st = take(s, lim);
      if (st != MS_OK) return st;
      if (t_end - s->t <= 1e-9 * s->h_next) s->t = t_end;
      if (s->progress) {
        ms_status ps = s->progress(s->t, t_end, s->steps, s->progress_user);
        if (ps != MS_OK)
          return ms__fail(s->msg, MS_ERR_CALLBACK,
                          "progress callback stopped the run at t = %.17g", s->t);
      }
      continue;
    }
    double rem = t_end - s->t, h = s->dt;
    int last = 0;
    if (rem <= s->dt + slack) {
      h = rem;
      last = 1;
    } else if (rem < 2 * s->dt) {
      h = 0.5 * rem;
    }
    ms_status st = take(s, h);
    if (st != MS_OK) return st;
    if (last) s->t = t_end; /* land exactly */
    if (s->progress) {
      ms_status ps = s->progress(s->t, t_end, s->steps, s->progress_user);
      if (ps != MS_OK)
        return ms__fail(s->msg, MS_ERR_CALLBACK, "progress callback stopped the run at t = %.17g",
                        s->t);
    }
  }
  return MS_OK;
}

ms_status ms_stepper_set_progress(ms_stepper *s, ms_progress_fn fn, void *user) {
  if (!s) return MS_ERR_NULL;
  s->progress = fn;
  s->progress_user = user;
  return MS_OK;
}

double ms_stepper_time(const ms_stepper *s) { return s ? s->t : 0.0; }
uint64_t ms_stepper_steps(const ms_stepper *s) { return s ? s->steps : 0; }
uint64_t ms_stepper_rhs_evals(const ms_stepper *s) { return s ? s->rhs_evals : 0; }
uint64_t ms_stepper_jacobian_builds(const ms_stepper *s) { return s ? s->jac_builds : 0; }
uint64_t ms_stepper_rejected_steps(const ms_stepper *s) { return s ? s->rejected : 0; }
double ms_stepper_max_length_error(const ms_stepper *s) { return s ? s->max_len_err : 0.0; }

ms_status ms_stepper_link_extremes(const ms_stepper *s, double *max_rotation,
                                   double *max_tension) {
  if (!s) return MS_ERR_NULL;
  if (max_rotation) *max_rotation = s->max_rotation;
  if (max_tension) *max_tension = s->max_tension;
  return MS_OK;
}
size_t ms_stepper_n_particles(const ms_stepper *s) { return s ? s->np : 0; }
double ms_stepper_dt(const ms_stepper *s) { return s ? (s->p.tol > 0 ? s->h_next : s->dt) : 0.0; }
const char *ms_stepper_last_error(const ms_stepper *s) { return s ? s->msg : "NULL stepper"; }

ms_status ms_stepper_get_profile(const ms_stepper *s, ms_profile *out) {
  if (!s || !out) return MS_ERR_NULL;
  out->magnetics = s->prof[MS__P_MAG];
  out->links = s->prof[MS__P_LINKS];
  out->mobility = s->prof[MS__P_MOBILITY];
  out->jacobian = s->prof[MS__P_JACOBIAN];
  out->linear_algebra = s->prof[MS__P_LINALG];
  out->checks = s->prof[MS__P_CHECKS];
  out->total = s->prof[MS__P_TOTAL];
  return MS_OK;
}

ms_status ms_stepper_last_velocities(const ms_stepper *s, double *vel, double *rot, size_t len) {
  if (!s) return MS_ERR_NULL;
  if (len != 3 * s->np) return MS_ERR_SIZE;
  if (vel) memcpy(vel, s->vel, len * sizeof(double));
  if (rot) memcpy(rot, s->rot, len * sizeof(double));
  return MS_OK;
}

ms_status ms_stepper_evaluate(ms_stepper *s, const ms_evaluation *out, size_t len) {
  if (!s || !out) return MS_ERR_NULL;
  if (len != s->np) return MS_ERR_SIZE;
  double len_err;
  /* the dipole solve moves its warm start: put it back, so that evaluating
   * between steps leaves the run as it was, bit for bit */
  ms__stepper_snapshot(s, s->snapshot, 0);
  ms_status st = ms__stepper_forces(s, s->pos, s->axes, s->t, &len_err);
  ms__stepper_put_back(s);
  if (st != MS_OK) return st;
  size_t n3 = 3 * s->np;
  if (out->force) memcpy(out->force, s->force, n3 * sizeof(double));
  if (out->torque) memcpy(out->torque, s->torque, n3 * sizeof(double));
  if (out->moment) memcpy(out->moment, ms__mag_moments(s->mag), n3 * sizeof(double));
  if (out->vel || out->rot || out->stresslet) {
    /* tpos/taxes are free between steps: use them for the velocities */
    st = ms_fluid_solve(s->fluid, s->pos, s->force, s->torque, s->tpos, s->xpos);
    if (st != MS_OK)
      return ms__fail(s->msg, st, "fluid solve: %s", ms_fluid_last_error(s->fluid));
    if (out->vel) memcpy(out->vel, s->tpos, n3 * sizeof(double));
    if (out->rot) memcpy(out->rot, s->xpos, n3 * sizeof(double));
    if (out->stresslet) ms_fluid_stresslets(s->fluid, out->stresslet, 9 * s->np);
  }
  return MS_OK;
}
