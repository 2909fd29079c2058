/* Fuzz target: the parameter validation of every create. Input bytes are
 * mapped onto ms_field_params, ms_swimmer_params, ms_dimensionless,
 * ms_fluid_params and ms_stepper_params (the first byte picks which), then
 * the *_check function and the create are called and the created objects
 * exercised briefly and destroyed.
 *
 * Invariants (a break aborts):
 * - *_params_check() and *_create() agree on the status whenever the check
 *   fails, a failing create leaves *out NULL, and a failing check writes a
 *   message;
 * - ms_dimensionless_to_params() output passes the swimmer and field checks
 *   (the mapping promises valid parameters);
 * - a success never carries a non-finite number (strict mode, the default;
 *   MS_FUZZ_STRICT=0 turns it off).
 * Sizes are bounded (N <= 64 beads, periodic boxes of at most 48 radii,
 * grids <= 64) so each input runs in milliseconds. */
#include "fuzz.h"

#include <magswim/magswim.h>

/* One small valid scene whose stepper parameters are fuzzed. */
static ms_swimmer *sw3;
static ms_field *field3;
static ms_fluid *fluid3;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = 3;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  if (ms_dimensionless_to_params(&d, &sp, &fp) != MS_OK) abort();
  sp.sphere_radius = 2.0;
  if (ms_swimmer_create(&sp, &sw3) != MS_OK || ms_field_create(&fp, &field3) != MS_OK ||
      ms_fluid_create_for_swimmers(&qp, &sw3, 1, &fluid3) != MS_OK)
    abort();
  const double c0[3] = {0, 0, 0}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (ms_swimmer_place(sw3, c0, id) != MS_OK) abort(); /* as after every stepper input */
  return 0;
}

static ms_status fake_field(double t, double H[3], void *user) {
  const double *scale = user;
  H[0] = -*scale;
  H[1] = -*scale * cos(t);
  H[2] = 0.0;
  return MS_OK;
}

static void check_message(ms_status st, const char *msg) {
  FZ_REQUIRE(st == MS_OK ? msg[0] == '\0' : msg[0] != '\0', "status %s with message '%s'",
             ms_status_name(st), msg);
}

static void fuzz_field(fz *f) {
  static double scale = 2.385;
  ms_field_params p;
  ms_field_params_default(&p);
  p.kind = (ms_field_kind)fz_int(f);
  p.H0 = fz_double(f);
  p.h0 = fz_double(f);
  p.omega = fz_double(f);
  p.phase = fz_double(f);
  p.mu0 = fz_double(f);
  p.callback = (fz_u8(f) & 1) ? fake_field : NULL;
  p.user = &scale;
  char msg[200];
  ms_status c = ms_field_params_check(&p, msg, sizeof msg);
  check_message(c, msg);
  ms_field *fl = (ms_field *)msg;
  ms_status s = ms_field_create(&p, &fl);
  FZ_REQUIRE(s == c, "field check %s, create %s", ms_status_name(c), ms_status_name(s));
  if (s != MS_OK) {
    FZ_REQUIRE(fl == NULL, "failed field create left a handle");
    return;
  }
  for (int k = 0; k < 3; k++) {
    double t = fz_double(f), H[3] = {0, 0, 0};
    ms_status e = ms_field_eval(fl, t, H);
    if (e == MS_OK && fz_strict())
      FZ_REQUIRE(fz_all_finite(H, 3), "field eval at t = %g gave a non-finite H", t);
  }
  double T = ms_field_period(fl);
  FZ_REQUIRE(!fz_strict() || (isfinite(T) && T > 0), "field period %g", T);
  ms_field_destroy(fl);
}

static void read_swimmer(fz *f, ms_swimmer_params *p) {
  ms_swimmer_params_default(p);
  p->n_beads = fz_int(f);
  p->bead_radius = fz_double(f);
  p->link_length = fz_double(f);
  p->sphere_radius = fz_double(f);
  p->chi = fz_double(f);
  p->kappa = fz_double(f);
  p->twist_modulus = fz_double(f);
}

static void fuzz_swimmer(fz *f) {
  ms_swimmer_params p;
  read_swimmer(f, &p);
  char msg[200];
  ms_status c = ms_swimmer_params_check(&p, msg, sizeof msg);
  check_message(c, msg);
  double L = 0, Kb = 0;
  ms_status dv = ms_swimmer_params_derived(&p, &L, &Kb);
  FZ_REQUIRE(dv == c, "derived %s, check %s", ms_status_name(dv), ms_status_name(c));
  if (c != MS_OK || p.n_beads > 64) {
    ms_swimmer *w = (ms_swimmer *)msg;
    if (c != MS_OK) {
      FZ_REQUIRE(ms_swimmer_create(&p, &w) == c && w == NULL, "swimmer create disagrees");
    }
    return;
  }
  ms_swimmer *w;
  FZ_REQUIRE(ms_swimmer_create(&p, &w) == MS_OK, "valid swimmer refused");
  size_t np = ms_swimmer_n_particles(w);
  FZ_REQUIRE(np == (size_t)p.n_beads + 1, "n_particles %zu for N = %d", np, p.n_beads);
  double pos[3 * 65], axes[9 * 65], centre[3], frame[9];
  for (int k = 0; k < 3; k++) centre[k] = fz_double(f);
  for (int k = 0; k < 9; k++) frame[k] = (fz_u8(f) & 1) ? fz_double(f) : (k % 4 == 0);
  ms_status pl = ms_swimmer_place(w, centre, frame);
  /* OVERLAP: a centre so far out that the positions no longer resolve the
   * chain (documented in swimmer.h) */
  FZ_REQUIRE(pl == MS_OK || pl == MS_ERR_NONFINITE || pl == MS_ERR_FRAME ||
                 pl == MS_ERR_OVERLAP,
             "place: %s", ms_status_name(pl));
  FZ_REQUIRE(ms_swimmer_get_positions(w, pos, 3 * np) == MS_OK, "get_positions");
  FZ_REQUIRE(ms_swimmer_get_axes(w, axes, 9 * np) == MS_OK, "get_axes");
  if (fz_strict()) FZ_REQUIRE(fz_all_finite(pos, 3 * np), "non-finite positions");
  /* the state the swimmer holds is one it accepts back */
  if (fz_all_finite(pos, 3 * np)) {
    ms_status sp = ms_swimmer_set_positions(w, pos, 3 * np);
    FZ_REQUIRE(sp == MS_OK || sp == MS_ERR_OVERLAP, "set_positions(own): %s", ms_status_name(sp));
  }
  ms_swimmer_destroy(w);
}

static void fuzz_dimensionless(fz *f) {
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  double *v[11] = {&d.Mn, &d.Sp, &d.h0, &d.C_over_kappa, &d.R_over_L, &d.bead_radius,
                   &d.link_length, &d.chi, &d.viscosity, &d.mu0, &d.omega};
  uint8_t mask = fz_u8(f); /* which fields keep their defaults: bias to valid */
  for (int k = 0; k < 11; k++)
    if (fz_u8(f) & 1 || (mask & 1)) *v[k] = fz_double(f);
  if (fz_u8(f) & 1) d.n_beads = fz_int(f);
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  ms_status s = ms_dimensionless_to_params(&d, &sp, &fp);
  if (s != MS_OK) return;
  char msg[200];
  ms_status cs = ms_swimmer_params_check(&sp, msg, sizeof msg);
  FZ_REQUIRE(cs == MS_OK, "to_params gave a swimmer its check refuses: %s", msg);
  ms_status cf = ms_field_params_check(&fp, msg, sizeof msg);
  FZ_REQUIRE(cf == MS_OK, "to_params gave a field its check refuses: %s", msg);
  ms_dimensionless back;
  ms_status b = ms_dimensionless_from_params(&sp, &fp, d.viscosity, &back);
  if (b == MS_OK && fz_strict()) {
    double w[5] = {back.Mn, back.Sp, back.h0, back.C_over_kappa, back.R_over_L};
    FZ_REQUIRE(fz_all_finite(w, 5), "from_params gave non-finite numbers");
  }
}

static void fuzz_fluid(fz *f) {
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.viscosity = fz_double(f);
  p.backend = (ms_fluid_backend)(fz_u8(f) % 3 == 2 ? fz_int(f) : fz_u8(f) & 1);
  p.level = (ms_fcm_level)(fz_u8(f) % 4 == 3 ? fz_int(f) : 1 + fz_u8(f) % 3);
  if (fz_u8(f) & 1) p.stresslet_tol = fz_double(f);
  if (fz_u8(f) & 1) p.stresslet_iter_max = fz_int(f);
  if (fz_u8(f) & 1) p.dense_max = (size_t)fz_u32(f);
  for (int k = 0; k < 3; k++) p.box[k] = fz_double(f);
  if (fz_u8(f) & 1) p.grid_tol = fz_double(f);
  if (fz_u8(f) & 1)
    for (int k = 0; k < 3; k++) p.grid[k] = fz_int(f);
  if (fz_u8(f) & 1) p.support = fz_int(f);
  size_t n = 1 + fz_u8(f) % 8;
  double radii[8];
  for (size_t i = 0; i < n; i++) radii[i] = (fz_u8(f) & 1) ? fz_double(f) : 1.0 + (double)i / 7;
  char msg[200];
  ms_status c = ms_fluid_params_check(&p, msg, sizeof msg);
  check_message(c, msg);
  ms_fluid *q = (ms_fluid *)msg;
  if (c != MS_OK) {
    ms_status s = ms_fluid_create(&p, n, radii, &q);
    FZ_REQUIRE(s == c && q == NULL, "fluid check %s, create %s", ms_status_name(c),
               ms_status_name(s));
    return;
  }
  if (p.backend == MS_FLUID_PERIODIC) {
    /* bound the grid: boxes of at most 48 of the smallest radius, user
     * grids of at most 64 points, supports of at most 32 */
    double rmin = INFINITY;
    for (size_t i = 0; i < n; i++)
      if (radii[i] < rmin) rmin = radii[i];
    if (!(rmin > 0.25) || !isfinite(rmin)) return;
    for (int k = 0; k < 3; k++)
      if (!(p.box[k] <= 48 * rmin) || p.grid[k] > 64) return;
    if (p.support > 32 || p.grid_tol < 1e-6) return;
  }
  ms_status s = ms_fluid_create(&p, n, radii, &q);
  FZ_REQUIRE(s == MS_OK || s == MS_ERR_NONFINITE || s == MS_ERR_INVALID || s == MS_ERR_BOX ||
                 s == MS_ERR_GRID || s == MS_ERR_NOMEM,
             "fluid create: %s", ms_status_name(s));
  if (s != MS_OK) {
    FZ_REQUIRE(q == NULL, "failed fluid create left a handle");
    return;
  }
  FZ_REQUIRE(ms_fluid_n_particles(q) == n, "fluid n");
  double pos[24], force[24], torque[24], vel[24], rot[24];
  for (size_t i = 0; i < 3 * n; i++) {
    pos[i] = (fz_u8(f) & 3) ? 5.0 * (double)(i / 3) + (double)(i % 3) : fz_double(f);
    force[i] = (fz_u8(f) & 3) ? 0.1 * (double)(i % 5) : fz_double(f);
    torque[i] = (fz_u8(f) & 3) ? 0.0 : fz_double(f);
  }
  ms_status so = ms_fluid_solve(q, pos, force, (fz_u8(f) & 1) ? torque : NULL, vel, rot);
  if (so == MS_OK)
    FZ_REQUIRE(fz_all_finite(vel, 3 * n) && fz_all_finite(rot, 3 * n),
               "fluid solve succeeded with non-finite velocities");
  else
    FZ_REQUIRE(ms_fluid_last_error(q) != NULL, "no message");
  ms_fluid_destroy(q);
}

static void fuzz_stepper(fz *f) {
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  p.method = (ms_method)(fz_u8(f) % 4 == 3 ? fz_int(f) : fz_u8(f) & 1);
  if (fz_u8(f) & 1) p.dt = fz_double(f);
  if (fz_u8(f) & 1) p.t0 = fz_double(f);
  if (fz_u8(f) & 1) p.length_tol = fz_double(f);
  if (fz_u8(f) & 1) p.penalty_scale = fz_double(f);
  if (fz_u8(f) & 1) p.magnetic_cross_coupling = fz_int(f);
  if (fz_u8(f) & 1) p.newton_tol = fz_double(f);
  if (fz_u8(f) & 1) p.newton_max_iter = fz_int(f);
  char msg[200];
  ms_status c = ms_stepper_params_check(&p, msg, sizeof msg);
  check_message(c, msg);
  ms_stepper *st = (ms_stepper *)msg;
  ms_status s = ms_stepper_create(&p, &sw3, 1, field3, fluid3, &st);
  if (c != MS_OK) {
    FZ_REQUIRE(s == c && st == NULL, "stepper check %s, create %s", ms_status_name(c),
               ms_status_name(s));
    return;
  }
  if (s != MS_OK) {
    FZ_REQUIRE(st == NULL, "failed stepper create left a handle");
    return;
  }
  /* a stepper made from valid parameters steps or refuses with a status;
   * the explicit method with a large dt may refuse (unstable), not crash */
  double before[12], after[12];
  FZ_REQUIRE(ms_swimmer_get_positions(sw3, before, 12) == MS_OK, "positions");
  ms_status ss = ms_stepper_step(st);
  FZ_REQUIRE(ms_swimmer_get_positions(sw3, after, 12) == MS_OK, "positions");
  if (ss == MS_OK)
    FZ_REQUIRE(fz_all_finite(after, 12), "a step accepted a non-finite state");
  else
    FZ_REQUIRE(memcmp(before, after, sizeof before) == 0, "a failed step moved the swimmer");
  ms_stepper_destroy(st);
  /* the step moved the shared swimmer: put it back for the next input */
  const double c0[3] = {0, 0, 0}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  FZ_REQUIRE(ms_swimmer_place(sw3, c0, id) == MS_OK, "place");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fz f = {data, size};
  switch (fz_u8(&f) % 5) {
    case 0: fuzz_field(&f); break;
    case 1: fuzz_swimmer(&f); break;
    case 2: fuzz_dimensionless(&f); break;
    case 3: fuzz_fluid(&f); break;
    default: fuzz_stepper(&f); break;
  }
  return 0;
}
