/* The main job: simulates one swimmer (the paper's defaults: Mn = 10,
 * Sp = 3, h0 = 1, N = 15, R = 6a, planar field) period by period until its
 * scaled speed U = V / (L omega) has converged, showing progress on stderr,
 * and prints a summary of `key = value` lines. V is the velocity of the
 * tethered sphere's centre along -x, averaged over one field period. */
#include <magswim/magswim.h>

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct options {
  ms_field_kind field;
  ms_fcm_level level;
  ms_fluid_backend backend;
  ms_method method;
  double Mn, Sp, h0, R, dt, box, grid_tol, converge;
  int N, periods, min_periods, quiet, output_every;
  const char *output;
} options;

static void usage(FILE *to) {
  fprintf(to,
          "usage: swim [options]\n"
          "Simulates one magnetic swimmer until its speed per field period converges.\n"
          "  --field=planar|rotating     applied field, eq. (23) or (26) [planar]\n"
          "  --level=forces|torques|full FCM multipoles kept [full]\n"
          "  --backend=unbounded|periodic fluid domain [unbounded]\n"
          "  --stepper=implicit|explicit time integration [implicit]\n"
          "  --Mn=X --Sp=X --h0=X        magnetoelastic and sperm numbers, field ratio [10, 3, 1]\n"
          "  --N=K                       beads in the filament [15]\n"
          "  --R=X                       tethered sphere radius in bead radii [6]\n"
          "  --dt=X                      time step in 1/omega [T/1000 implicit; required explicit]\n"
          "  --periods=K                 largest number of field periods [12]\n"
          "  --min-periods=K             periods before convergence is judged [3]\n"
          "  --converge=X                stop when U changes by less than X relative [1e-4]\n"
          "  --box=X                     periodic box side in bead radii [8 L]\n"
          "  --grid-tol=X                periodic grid tolerance [1e-4]\n"
          "  --output=FILE               trajectory as extended XYZ (OVITO, ParaView)\n"
          "  --output-every=K            steps between trajectory frames [T/(20 dt)]\n"
          "  --quiet                     no progress on stderr\n"
          "  --help                      this text\n");
}

/* Parses a finite double; returns 0 on failure. */
static int parse_double(const char *s, double *out) {
  char *end;
  double v = strtod(s, &end);
  if (end == s || *end != '\0' || !(v == v) || v > 1e300 || v < -1e300) return 0;
  *out = v;
  return 1;
}

static int parse_int(const char *s, int *out) {
  char *end;
  long v = strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < -1000000000L || v > 1000000000L) return 0;
  *out = (int)v;
  return 1;
}

static int bad(const char *opt, const char *val) {
  fprintf(stderr, "swim: invalid value '%s' for --%s (see --help)\n", val, opt);
  return 2;
}

static int parse(int argc, char **argv, options *o) {
  *o = (options){.field = MS_FIELD_PLANAR, .level = MS_FCM_FULL, .backend = MS_FLUID_UNBOUNDED,
                 .method = MS_METHOD_IMPLICIT, .Mn = 10, .Sp = 3, .h0 = 1, .R = 6, .dt = 0,
                 .box = 0, .grid_tol = 1e-4, .converge = 1e-4, .N = 15, .periods = 12,
                 .min_periods = 3, .output_every = 0};
  static const struct option longopts[] = {
      {"field", required_argument, 0, 'f'},   {"level", required_argument, 0, 'l'},
      {"backend", required_argument, 0, 'b'}, {"stepper", required_argument, 0, 's'},
      {"Mn", required_argument, 0, 'M'},      {"Sp", required_argument, 0, 'S'},
      {"h0", required_argument, 0, 'h'},      {"N", required_argument, 0, 'N'},
      {"R", required_argument, 0, 'R'},       {"dt", required_argument, 0, 'd'},
      {"periods", required_argument, 0, 'p'}, {"min-periods", required_argument, 0, 'm'},
      {"converge", required_argument, 0, 'c'}, {"box", required_argument, 0, 'B'},
      {"grid-tol", required_argument, 0, 'g'}, {"output", required_argument, 0, 'o'},
      {"output-every", required_argument, 0, 'e'}, {"quiet", no_argument, 0, 'q'},
      {"help", no_argument, 0, '?' + 256},    {0, 0, 0, 0}};
  optind = 1;
  opterr = 0;
  int c, idx;
  while ((c = getopt_long(argc, argv, "", longopts, &idx)) != -1) {
    const char *a = optarg;
    switch (c) {
    case 'f':
      if (!strcmp(a, "planar")) o->field = MS_FIELD_PLANAR;
      else if (!strcmp(a, "rotating")) o->field = MS_FIELD_ROTATING;
      else return bad("field", a);
      break;
    case 'l':
      if (!strcmp(a, "forces")) o->level = MS_FCM_FORCES;
      else if (!strcmp(a, "torques")) o->level = MS_FCM_TORQUES;
      else if (!strcmp(a, "full")) o->level = MS_FCM_FULL;
      else return bad("level", a);
      break;
    case 'b':
      if (!strcmp(a, "unbounded")) o->backend = MS_FLUID_UNBOUNDED;
      else if (!strcmp(a, "periodic")) o->backend = MS_FLUID_PERIODIC;
      else return bad("backend", a);
      break;
    case 's':
      if (!strcmp(a, "implicit")) o->method = MS_METHOD_IMPLICIT;
      else if (!strcmp(a, "explicit")) o->method = MS_METHOD_EXPLICIT;
      else return bad("stepper", a);
      break;
    case 'M': if (!parse_double(a, &o->Mn) || !(o->Mn > 0)) return bad("Mn", a); break;
    case 'S': if (!parse_double(a, &o->Sp) || !(o->Sp > 0)) return bad("Sp", a); break;
    case 'h': if (!parse_double(a, &o->h0) || !(o->h0 >= 0)) return bad("h0", a); break;
    case 'R': if (!parse_double(a, &o->R) || !(o->R > 0)) return bad("R", a); break;
    case 'd': if (!parse_double(a, &o->dt) || !(o->dt > 0)) return bad("dt", a); break;
    case 'B': if (!parse_double(a, &o->box) || !(o->box > 0)) return bad("box", a); break;
    case 'g':
      if (!parse_double(a, &o->grid_tol) || !(o->grid_tol > 0)) return bad("grid-tol", a);
      break;
    case 'c':
      if (!parse_double(a, &o->converge) || !(o->converge > 0)) return bad("converge", a);
      break;
    case 'N':
      if (!parse_int(a, &o->N) || o->N < 1 || o->N > MS_MAX_BEADS) return bad("N", a);
      break;
    case 'p': if (!parse_int(a, &o->periods) || o->periods < 1) return bad("periods", a); break;
    case 'm':
      if (!parse_int(a, &o->min_periods) || o->min_periods < 2) return bad("min-periods", a);
      break;
    case 'e':
      if (!parse_int(a, &o->output_every) || o->output_every < 1) return bad("output-every", a);
      break;
    case 'o': o->output = a; break;
    case 'q': o->quiet = 1; break;
    case '?' + 256: usage(stdout); return 1;
    default:
      fprintf(stderr, "swim: unknown or incomplete option '%s' (see --help)\n", argv[optind - 1]);
      return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "swim: unexpected argument '%s' (see --help)\n", argv[optind]);
    return 2;
  }
  if (o->method == MS_METHOD_EXPLICIT && o->dt == 0) {
    fprintf(stderr, "swim: --stepper=explicit needs --dt (stable below about 2e-6 at the defaults)\n");
    return 2;
  }
  return 0;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

typedef struct progress {
  double t_start, period, last_print;
  int total_periods;
} progress;

static ms_status show_progress(double t, double t_end, uint64_t steps, void *user) {
  progress *p = user;
  double w = now_s();
  if (w - p->last_print < 0.5 && t < t_end) return MS_OK;
  p->last_print = w;
  fprintf(stderr, "\rswim: period %.2f of at most %d, %llu steps   ",
          (t - p->t_start) / p->period, p->total_periods, (unsigned long long)steps);
  fflush(stderr);
  return MS_OK;
}

/* One extended-XYZ frame: species B (bead) or S (sphere), position, radius,
 * and the body axis t. */
static void write_frame(FILE *f, const ms_swimmer *s, double t, const ms_swimmer_params *sp) {
  size_t np = ms_swimmer_n_particles(s);
  double *pos = malloc(3 * np * sizeof(double)), *ax = malloc(9 * np * sizeof(double));
  if (!pos || !ax) {
    free(pos);
    free(ax);
    return;
  }
  ms_swimmer_get_positions(s, pos, 3 * np);
  ms_swimmer_get_axes(s, ax, 9 * np);
  fprintf(f, "%zu\nTime=%.10g Properties=species:S:1:pos:R:3:radius:R:1:t:R:3\n", np, t);
  for (size_t i = 0; i < np; i++) {
    int sphere = i + 1 == np;
    fprintf(f, "%s %.10g %.10g %.10g %.6g %.8g %.8g %.8g\n", sphere ? "S" : "B", pos[3 * i],
            pos[3 * i + 1], pos[3 * i + 2], sphere ? sp->sphere_radius : sp->bead_radius,
            ax[9 * i], ax[9 * i + 1], ax[9 * i + 2]);
  }
  free(pos);
  free(ax);
}

int main(int argc, char **argv) {
  options o;
  int pr = parse(argc, argv, &o);
  if (pr) return pr == 1 ? 0 : pr;

  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.Mn = o.Mn;
  d.Sp = o.Sp;
  d.h0 = o.h0;
  d.n_beads = o.N;
  double L = o.N * (2 * d.bead_radius + d.link_length) - d.link_length;
  d.R_over_L = o.R * d.bead_radius / L;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  fp.kind = o.field;
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = o.level;
  qp.backend = o.backend;
  if (o.backend == MS_FLUID_PERIODIC) {
    double side = o.box > 0 ? o.box : 8 * L;
    qp.box[0] = qp.box[1] = qp.box[2] = side;
    qp.grid_tol = o.grid_tol;
  }
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.method = o.method;
  tp.dt = o.dt;

  ms_swimmer *sw = NULL;
  ms_field *field = NULL;
  ms_fluid *fluid = NULL;
  ms_stepper *st = NULL;
  FILE *traj = NULL;
  char msg[256] = "";
  int rc = 1;
  ms_status e = ms_dimensionless_to_params(&d, &sp, &fp);
  if (e == MS_OK) e = ms_swimmer_create(&sp, &sw);
  if (e == MS_OK) {
    /* the sphere at the origin, the chain along +x behind it: free end... */
    const double c[3] = {0, 0, 0}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    e = ms_swimmer_place(sw, c, id);
  }
  if (e == MS_OK) e = ms_field_create(&fp, &field);
  if (e == MS_OK) {
    e = ms_fluid_create_for_swimmers(&qp, &sw, 1, &fluid);
    if (e != MS_OK) ms_fluid_params_check(&qp, msg, sizeof msg);
  }
  if (e == MS_OK) {
    e = ms_stepper_create(&tp, &sw, 1, field, fluid, &st);
    if (e != MS_OK) ms_stepper_params_check(&tp, msg, sizeof msg);
  }
  if (e != MS_OK) {
    fprintf(stderr, "swim: setup failed: %s%s%s\n", ms_strerror(e), msg[0] ? ": " : "", msg);
    goto done;
  }
  double T = ms_field_period(field);
  int every = o.output_every ? o.output_every : (int)(T / (20 * ms_stepper_dt(st)) + 0.5);
  if (every < 1) every = 1;
  if (o.output) {
    traj = fopen(o.output, "w");
    if (!traj) {
      fprintf(stderr, "swim: cannot open %s for writing\n", o.output);
      goto done;
    }
    write_frame(traj, sw, 0.0, &sp);
  }
  progress prog = {.t_start = 0, .period = T, .last_print = 0, .total_periods = o.periods};
  if (!o.quiet) ms_stepper_set_progress(st, show_progress, &prog);

  double t0 = now_s(), U = 0, U_prev = 0, x_prev, c[3];
  ms_swimmer_sphere_centre(sw, c);
  x_prev = c[0];
  int p, converged = 0;
  for (p = 1; p <= o.periods; p++) {
    if (traj) {
      /* step frame by frame within the period so frames are evenly spaced */
      double t_end = p * T;
      while (ms_stepper_time(st) < t_end - 1e-9 * T) {
        double next = ms_stepper_time(st) + every * ms_stepper_dt(st);
        if (next > t_end) next = t_end;
        e = ms_stepper_advance(st, next);
        if (e != MS_OK) break;
        write_frame(traj, sw, ms_stepper_time(st), &sp);
      }
    } else {
      e = ms_stepper_advance(st, p * T);
    }
    if (e != MS_OK) {
      fprintf(stderr, "\nswim: stopped at t = %.6g: %s: %s\n", ms_stepper_time(st), ms_strerror(e),
              ms_stepper_last_error(st));
      goto done;
    }
    ms_swimmer_sphere_centre(sw, c);
    U_prev = U;
    U = -(c[0] - x_prev) / (T * L * fp.omega);
    x_prev = c[0];
    if (!o.quiet)
      fprintf(stderr, "\rswim: period %d: U = %.7f                      \n", p, U);
    if (p >= o.min_periods && fabs(U - U_prev) <= o.converge * fabs(U)) {
      converged = 1;
      break;
    }
  }
  if (p > o.periods) p = o.periods;
  double wall = now_s() - t0;
  printf("field = %s\nlevel = %s\nbackend = %s\nstepper = %s\n",
         o.field == MS_FIELD_PLANAR ? "planar" : "rotating",
         o.level == MS_FCM_FORCES ? "forces" : o.level == MS_FCM_TORQUES ? "torques" : "full",
         o.backend == MS_FLUID_UNBOUNDED ? "unbounded" : "periodic",
         o.method == MS_METHOD_IMPLICIT ? "implicit" : "explicit");
  printf("Mn = %g\nSp = %g\nh0 = %g\nN = %d\nR = %g\nL = %.10g\n", o.Mn, o.Sp, o.h0, o.N, o.R, L);
  printf("dt = %.6g\nsteps_per_period = %.6g\n", ms_stepper_dt(st), T / ms_stepper_dt(st));
  printf("U = %.7f\nU_previous_period = %.7f\nconverged = %s\nperiods = %d\n", U, U_prev,
         converged ? "yes" : "no", p);
  printf("steps = %llu\nrhs_evals = %llu\njacobian_builds = %llu\n",
         (unsigned long long)ms_stepper_steps(st), (unsigned long long)ms_stepper_rhs_evals(st),
         (unsigned long long)ms_stepper_jacobian_builds(st));
  printf("max_length_error = %.3g\nwall_s = %.3f\n", ms_stepper_max_length_error(st), wall);
  rc = converged ? 0 : 3;
  if (!converged) fprintf(stderr, "swim: U did not converge to %g in %d periods\n", o.converge, p);
done:
  if (traj) fclose(traj);
  ms_stepper_destroy(st);
  ms_fluid_destroy(fluid);
  ms_field_destroy(field);
  ms_swimmer_destroy(sw);
  return rc;
}
