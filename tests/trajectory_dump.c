/* Prints the trajectories of a set of scenes, every number in hexadecimal
 * floating point, so that two builds of the library can be compared bit for
 * bit: build this once, run it against each library through
 * LD_LIBRARY_PATH and diff the outputs (it links the shared library and uses
 * the public API only). Not a test: there are no stored answers, the other
 * build is the reference.
 *
 *   trajectory_dump [--quick] [case-prefix] > out.txt
 *
 * Cases: the default swimmer (N = 15, Mn = 10, Sp = 3, planar field) at
 * each level with both methods, fixed and adaptive steps, the unbounded and
 * the periodic backend, the iterative (dense_max = 0) full level, two
 * swimmers side by side with and without magnetic cross coupling, a step so
 * large that it is split and rolled back, a contact failure, a checkpoint
 * round trip, and the stiffness diagnostic. */
#include <magswim/magswim.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int quick;

typedef struct sim {
  size_t nsw;
  ms_swimmer *sw[2];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np;
  double T, L;
} sim;

typedef struct spec {
  ms_fcm_level level;
  ms_fluid_backend backend;
  ms_method method;
  double dt_periods; /* step in periods; 0: the stepper's default */
  double tol;
  int nsw;
  double gap; /* centre distance of the second swimmer (z) */
  int cross;
  size_t dense_max;
  double box_L; /* periodic box side in filament lengths */
  int N;
  double warm; /* periods of a default implicit run first (the explicit scheme
                  cannot follow the straight start's initial layer) */
  double warm_dt; /* its step in periods (0: the default) */
} spec;

static spec spec_default(void) {
  return (spec){.level = MS_FCM_FULL, .backend = MS_FLUID_UNBOUNDED, .method = MS_METHOD_IMPLICIT,
                .nsw = 1, .gap = 20, .cross = 1, .dense_max = 512, .box_L = 2, .N = 15};
}

static void die(const char *what, ms_status st) {
  fprintf(stderr, "%s: %s\n", what, ms_strerror(st));
  exit(2);
}

static void sim_make(const spec *c, sim *s) {
  memset(s, 0, sizeof *s);
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = c->N;
  s->L = c->N * (2 * d.bead_radius + d.link_length) - d.link_length;
  d.R_over_L = 6 * d.bead_radius / s->L;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  fp.kind = MS_FIELD_PLANAR;
  ms_status st = ms_dimensionless_to_params(&d, &sp, &fp);
  if (st != MS_OK) die("params", st);
  s->nsw = (size_t)c->nsw;
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (size_t k = 0; k < s->nsw; k++) {
    if ((st = ms_swimmer_create(&sp, &s->sw[k])) != MS_OK) die("swimmer", st);
    const double centre[3] = {0, 0, k * c->gap};
    ms_swimmer_place(s->sw[k], centre, id);
    s->np += ms_swimmer_n_particles(s->sw[k]);
  }
  if ((st = ms_field_create(&fp, &s->field)) != MS_OK) die("field", st);
  s->T = ms_field_period(s->field);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = c->level;
  qp.backend = c->backend;
  qp.dense_max = c->dense_max;
  if (c->backend == MS_FLUID_PERIODIC) {
    qp.box[0] = qp.box[1] = qp.box[2] = c->box_L * s->L;
    qp.grid_tol = 0.1; /* a coarse grid: the comparison needs bits, not accuracy */
  }
  if ((st = ms_fluid_create_for_swimmers(&qp, s->sw, s->nsw, &s->fluid)) != MS_OK) die("fluid", st);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  if (c->warm > 0) {
    tp.dt = c->warm_dt * s->T;
    if ((st = ms_stepper_create(&tp, s->sw, s->nsw, s->field, s->fluid, &s->st)) != MS_OK)
      die("stepper", st);
    if ((st = ms_stepper_advance(s->st, c->warm * s->T)) != MS_OK) die("warm-up", st);
    ms_stepper_destroy(s->st);
    tp.t0 = c->warm * s->T;
    tp.dt = 0;
  }
  tp.method = c->method;
  tp.dt = c->dt_periods * s->T;
  tp.tol = c->tol;
  tp.magnetic_cross_coupling = c->cross;
  if ((st = ms_stepper_create(&tp, s->sw, s->nsw, s->field, s->fluid, &s->st)) != MS_OK)
    die("stepper", st);
}

static void sim_free(sim *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  for (size_t k = 0; k < s->nsw; k++) ms_swimmer_destroy(s->sw[k]);
}

static void put(const char *tag, const double *v, size_t n) {
  printf("%s", tag);
  for (size_t i = 0; i < n; i++) printf(" %a", v[i]);
  printf("\n");
}

/* Everything the stepper reports about its state. */
static void dump(const char *name, sim *s) {
  size_t np = s->np;
  double *buf = malloc(9 * np * sizeof(double)), *buf2 = malloc(3 * np * sizeof(double));
  printf("[%s] t %a steps %llu rhs %llu jac %llu rej %llu lenerr %a dt %a\n", name,
         ms_stepper_time(s->st), (unsigned long long)ms_stepper_steps(s->st),
         (unsigned long long)ms_stepper_rhs_evals(s->st),
         (unsigned long long)ms_stepper_jacobian_builds(s->st),
         (unsigned long long)ms_stepper_rejected_steps(s->st), ms_stepper_max_length_error(s->st),
         ms_stepper_dt(s->st));
  double mr, mt;
  ms_stepper_link_extremes(s->st, &mr, &mt);
  printf("  extremes %a %a\n", mr, mt);
  for (size_t k = 0; k < s->nsw; k++) {
    size_t n = ms_swimmer_n_particles(s->sw[k]);
    ms_swimmer_get_positions(s->sw[k], buf, 3 * n);
    put("  pos", buf, 3 * n);
    ms_swimmer_get_axes(s->sw[k], buf, 9 * n);
    put("  axes", buf, 9 * n);
  }
  ms_stepper_last_velocities(s->st, buf, buf2, 3 * np);
  put("  vel", buf, 3 * np);
  put("  rot", buf2, 3 * np);
  free(buf);
  free(buf2);
}

static uint64_t fnv(const unsigned char *b, size_t n) {
  uint64_t h = 14695981039346656037ULL;
  for (size_t i = 0; i < n; i++) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
  return h;
}

/* Runs to t0 + periods T in `pieces` advances, dumping after each. */
static void run(const char *name, const spec *c, double periods, int pieces, int checkpoint) {
  sim s;
  sim_make(c, &s);
  char tag[160];
  double t0 = ms_stepper_time(s.st);
  for (int k = 1; k <= pieces; k++) {
    ms_status st = ms_stepper_advance(s.st, t0 + periods * s.T * k / pieces);
    snprintf(tag, sizeof tag, "%s %d/%d %s", name, k, pieces, ms_status_name(st));
    dump(tag, &s);
    if (st != MS_OK) {
      printf("  error: %s\n", ms_stepper_last_error(s.st));
      break;
    }
  }
  if (checkpoint) {
    size_t len = ms_stepper_state_size(s.st);
    unsigned char *b = malloc(len);
    ms_stepper_save(s.st, b, len);
    printf("  checkpoint %zu bytes fnv %016llx\n", len, (unsigned long long)fnv(b, len));
    /* continue from the checkpoint in a fresh stepper, and in the old one */
    sim r;
    sim_make(c, &r);
    ms_status st = ms_stepper_restore(r.st, b, len);
    printf("  restore %s\n", ms_status_name(st));
    double t = ms_stepper_time(s.st) + 0.2 * periods * s.T;
    ms_stepper_advance(s.st, t);
    ms_stepper_advance(r.st, t);
    snprintf(tag, sizeof tag, "%s continued", name);
    dump(tag, &s);
    snprintf(tag, sizeof tag, "%s restored", name);
    dump(tag, &r);
    sim_free(&r);
    free(b);
  }
  sim_free(&s);
}

static void evaluate_and_stiffness(const char *name, const spec *c, double t1, double t2) {
  sim s;
  sim_make(c, &s);
  double t0 = ms_stepper_time(s.st);
  ms_stepper_advance(s.st, t0 + t1 * s.T);
  size_t np = s.np;
  double *f = calloc(3 * np, sizeof(double)), *tq = calloc(3 * np, sizeof(double));
  double *m = calloc(3 * np, sizeof(double)), *v = calloc(3 * np, sizeof(double));
  double *w = calloc(3 * np, sizeof(double)), *S = calloc(9 * np, sizeof(double));
  ms_evaluation e = {.force = f, .torque = tq, .moment = m, .vel = v, .rot = w, .stresslet = S};
  ms_status st = ms_stepper_evaluate(s.st, &e, np);
  printf("[%s evaluate] %s\n", name, ms_status_name(st));
  put("  force", f, 3 * np);
  put("  torque", tq, 3 * np);
  put("  moment", m, 3 * np);
  put("  vel", v, 3 * np);
  put("  rot", w, 3 * np);
  put("  stresslet", S, 9 * np);
  double rate = 0, im = 0;
  st = ms_stepper_stiffness(s.st, &rate, &im);
  printf("[%s stiffness] %s %a %a\n", name, ms_status_name(st), rate, im);
  /* the stepper continues as before the diagnostics */
  ms_stepper_advance(s.st, t0 + t2 * s.T);
  dump(name, &s);
  free(f);
  free(tq);
  free(m);
  free(v);
  free(w);
  free(S);
  sim_free(&s);
}

static const char *only;
static int want(const char *name) { return !only || strncmp(name, only, strlen(only)) == 0; }

int main(int argc, char **argv) {
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--quick") == 0) quick = 1;
    else only = argv[i];
  }
  const ms_fcm_level levels[3] = {MS_FCM_FORCES, MS_FCM_TORQUES, MS_FCM_FULL};
  const char *lname[3] = {"forces", "torques", "full"};
  char name[96];
  double per = quick ? 0.1 : 0.5; /* periods of the implicit runs */
  for (int l = 0; l < 3; l++) {
    spec c = spec_default();
    c.level = levels[l];
    snprintf(name, sizeof name, "unbounded-implicit-fixed-%s", lname[l]);
    if (want(name)) run(name, &c, per, 5, l == 2);
    c.tol = 1e-4;
    snprintf(name, sizeof name, "unbounded-implicit-adaptive-%s", lname[l]);
    if (want(name)) run(name, &c, per, 5, l == 2);
    c.tol = 0;
    c.method = MS_METHOD_EXPLICIT;
    c.dt_periods = 4e-8;
    c.warm = 0.5;
    snprintf(name, sizeof name, "unbounded-explicit-%s", lname[l]);
    if (want(name)) run(name, &c, (quick ? 100 : 600) * 4e-8, 3, l == 2);
  }
  for (int l = 0; l < 3; l++) {
    spec c = spec_default();
    c.level = levels[l];
    c.backend = MS_FLUID_PERIODIC;
    c.box_L = 1.2;
    c.dt_periods = 1e-4; /* no halvings at the straight start: few solves */
    snprintf(name, sizeof name, "periodic-implicit-fixed-%s", lname[l]);
    if (want(name)) run(name, &c, l == 2 || quick ? 1e-4 : 4e-4, 2, 0);
    c.tol = 1e-4;
    snprintf(name, sizeof name, "periodic-implicit-adaptive-%s", lname[l]);
    if (want(name)) run(name, &c, l == 2 || quick ? 1e-4 : 4e-4, 2, 0);
    c.tol = 0;
    c.method = MS_METHOD_EXPLICIT;
    c.dt_periods = 4e-8;
    c.warm = 2e-4;
    c.warm_dt = 1e-4;
    snprintf(name, sizeof name, "periodic-explicit-%s", lname[l]);
    if (want(name)) run(name, &c, 2.4e-7, 2, 0);
  }
  {
    spec c = spec_default();
    c.dense_max = 0; /* the full level by CG, the mobility matrix by unit solves */
    if (want("unbounded-iterative-full")) run("unbounded-iterative-full", &c, 0.01, 2, 1);
  }
  for (int l = 1; l < 3; l++) {
    spec c = spec_default();
    c.level = levels[l];
    c.nsw = 2;
    snprintf(name, sizeof name, "two-swimmers-%s", lname[l]);
    if (want(name)) run(name, &c, quick ? 0.05 : 0.25, 5, 1);
    c.cross = 0;
    snprintf(name, sizeof name, "two-swimmers-nocross-%s", lname[l]);
    if (want(name)) run(name, &c, quick ? 0.02 : 0.1, 2, 0);
    c.cross = 1;
    c.tol = 1e-4;
    snprintf(name, sizeof name, "two-swimmers-adaptive-%s", lname[l]);
    if (want(name)) run(name, &c, quick ? 0.02 : 0.1, 2, 0);
  }
  {
    /* two close swimmers: the gap closes until they touch (or not) */
    spec c = spec_default();
    c.nsw = 2;
    c.gap = 13;
    c.level = MS_FCM_TORQUES;
    if (want("two-swimmers-close")) run("two-swimmers-close", &c, quick ? 0.1 : 0.5, 5, 0);
  }
  {
    /* a step of T/20: Newton fails, the step is split, pieces rolled back */
    spec c = spec_default();
    c.dt_periods = 0.05;
    if (want("large-step")) run("large-step", &c, 0.1, 2, 0);
    c.dt_periods = 0.002;
    if (want("split-landing")) run("split-landing", &c, 0.0173, 3, 0);
  }
  for (int l = 0; l < 3; l++) {
    spec c = spec_default();
    c.level = levels[l];
    snprintf(name, sizeof name, "diagnostics-%s", lname[l]);
    if (want(name)) evaluate_and_stiffness(name, &c, 0.1, 0.15);
    c.method = MS_METHOD_EXPLICIT;
    c.dt_periods = 4e-8;
    c.warm = 0.5;
    snprintf(name, sizeof name, "diagnostics-explicit-%s", lname[l]);
    if (want(name)) evaluate_and_stiffness(name, &c, 20e-7, 40e-7);
  }
  return 0;
}
