/* The main job: simulates one swimmer (the paper's defaults: Mn = 10,
 * Sp = 3, h0 = 1, N = 15, R = 6a, planar field, full FCM, implicit BDF2)
 * period by period until its scaled speed U = V / (L omega) has converged,
 * with progress on stderr, and prints a summary of `key = value` lines.
 * V is the velocity of the tethered sphere's centre along -x, averaged over
 * one field period. */
#include "support.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct options {
  ex_config c;
  double converge;
  int periods, min_periods, quiet, output_every;
  const char *output;
} options;

static void usage(FILE *to) {
  fprintf(
      to,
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
      "  --penalty=X                 link tension penalty, multiple of the default [1]\n"
      "  --periods=K                 largest number of field periods [12]\n"
      "  --min-periods=K             periods before convergence is judged [3]\n"
      "  --converge=X                stop when U changes by less than X relative [1e-4]\n"
      "  --box=X                     periodic box side in bead radii [8 L]\n"
      "  --grid-tol=X                periodic grid tolerance [1e-4]\n"
      "  --output=FILE               trajectory as extended XYZ (OVITO, ParaView)\n"
      "  --output-every=K            steps between trajectory frames [T / (20 dt)]\n"
      "  --quiet                     no progress on stderr\n"
      "  --help                      this text\n");
}

static int bad(const char *opt, const char *val) {
  fprintf(stderr, "swim: invalid value '%s' for --%s (see --help)\n", val, opt);
  return 2;
}

/* Matches a value against a list of names; the index or -1. */
static int pick(const char *v, const char *const *names, int n) {
  for (int i = 0; i < n; i++)
    if (!strcmp(v, names[i])) return i;
  return -1;
}

/* 0: run; 1: help printed; 2: bad options. */
static int parse(int argc, char **argv, options *o) {
  ex_config_default(&o->c);
  o->converge = 1e-4;
  o->periods = 12;
  o->min_periods = 3;
  o->quiet = 0;
  o->output_every = 0;
  o->output = NULL;
  static const struct option longopts[] = {{"field", required_argument, 0, 'f'},
                                           {"level", required_argument, 0, 'l'},
                                           {"backend", required_argument, 0, 'b'},
                                           {"stepper", required_argument, 0, 's'},
                                           {"Mn", required_argument, 0, 'M'},
                                           {"Sp", required_argument, 0, 'S'},
                                           {"h0", required_argument, 0, 'h'},
                                           {"N", required_argument, 0, 'N'},
                                           {"R", required_argument, 0, 'R'},
                                           {"dt", required_argument, 0, 'd'},
                                           {"penalty", required_argument, 0, 'k'},
      {"tol", required_argument, 0, 't'},
                                           {"periods", required_argument, 0, 'p'},
                                           {"min-periods", required_argument, 0, 'm'},
                                           {"converge", required_argument, 0, 'c'},
                                           {"box", required_argument, 0, 'B'},
                                           {"grid-tol", required_argument, 0, 'g'},
                                           {"output", required_argument, 0, 'o'},
                                           {"output-every", required_argument, 0, 'e'},
                                           {"quiet", no_argument, 0, 'q'},
                                           {"help", no_argument, 0, 'H'},
                                           {0, 0, 0, 0}};
  static const char *const fields[] = {"planar", "rotating"};
  static const char *const levels[] = {"forces", "torques", "full"};
  static const char *const backends[] = {"unbounded", "periodic"};
  static const char *const steppers[] = {"implicit", "explicit"};
  ex_config *c = &o->c;
  int tol_given = 0;
  optind = 1;
  opterr = 0;
  int ch, k;
  while ((ch = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
    const char *a = optarg;
    switch (ch) {
      case 'f':
        if ((k = pick(a, fields, 2)) < 0) return bad("field", a);
        c->field = k ? MS_FIELD_ROTATING : MS_FIELD_PLANAR;
        break;
      case 'l':
        if ((k = pick(a, levels, 3)) < 0) return bad("level", a);
        c->level = (ms_fcm_level)(k + 1);
        break;
      case 'b':
        if ((k = pick(a, backends, 2)) < 0) return bad("backend", a);
        c->backend = k ? MS_FLUID_PERIODIC : MS_FLUID_UNBOUNDED;
        break;
      case 's':
        if ((k = pick(a, steppers, 2)) < 0) return bad("stepper", a);
        c->method = k ? MS_METHOD_EXPLICIT : MS_METHOD_IMPLICIT;
        break;
      case 'M':
        if (!ex_parse_double(a, &c->Mn) || !(c->Mn > 0)) return bad("Mn", a);
        break;
      case 'S':
        if (!ex_parse_double(a, &c->Sp) || !(c->Sp > 0)) return bad("Sp", a);
        break;
      case 'h':
        if (!ex_parse_double(a, &c->h0) || !(c->h0 >= 0)) return bad("h0", a);
        break;
      case 'R':
        if (!ex_parse_double(a, &c->R) || !(c->R > 0)) return bad("R", a);
        break;
      case 'd':
        if (!ex_parse_double(a, &c->dt) || !(c->dt > 0)) return bad("dt", a);
        break;
      case 'k':
        if (!ex_parse_double(a, &c->penalty_scale) || !(c->penalty_scale > 0))
          return bad("penalty", a);
        break;
      case 't':
      if (!ex_parse_double(a, &c->tol) || !(c->tol >= 0)) return bad("tol", a);
      tol_given = 1;
      break;
    case 'B':
        if (!ex_parse_double(a, &c->box) || !(c->box > 0)) return bad("box", a);
        break;
      case 'g':
        if (!ex_parse_double(a, &c->grid_tol) || !(c->grid_tol > 0)) return bad("grid-tol", a);
        break;
      case 'c':
        if (!ex_parse_double(a, &o->converge) || !(o->converge > 0)) return bad("converge", a);
        break;
      case 'N':
        if (!ex_parse_int(a, &c->N) || c->N < 1 || c->N > MS_MAX_BEADS) return bad("N", a);
        break;
      case 'p':
        if (!ex_parse_int(a, &o->periods) || o->periods < 1) return bad("periods", a);
        break;
      case 'm':
        if (!ex_parse_int(a, &o->min_periods) || o->min_periods < 2) return bad("min-periods", a);
        break;
      case 'e':
        if (!ex_parse_int(a, &o->output_every) || o->output_every < 1)
          return bad("output-every", a);
        break;
      case 'o':
        o->output = a;
        break;
      case 'q':
        o->quiet = 1;
        break;
      case 'H':
        usage(stdout);
        return 1;
      default:
        fprintf(stderr, "swim: unknown option or missing value in '%s' (see --help)\n",
                argv[optind - 1]);
        return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "swim: unexpected argument '%s' (see --help)\n", argv[optind]);
    return 2;
  }
  /* adaptive by default: 3e-5 keeps U within 0.04 % of its converged value at
   * every level and field (docs/swim.md), with about 350 steps per period */
  if (!tol_given) c->tol = (c->method == MS_METHOD_IMPLICIT && c->dt == 0) ? 3e-5 : 0.0;
  if (c->method == MS_METHOD_EXPLICIT && c->tol > 0) {
    fprintf(stderr, "swim: --tol needs the implicit stepper\n");
    return 2;
  }
  if (c->method == MS_METHOD_EXPLICIT && c->dt == 0) {
    fprintf(stderr,
            "swim: --stepper=explicit needs --dt (stable below about 3e-7 at the defaults)\n");
    return 2;
  }
  return 0;
}

typedef struct trajectory {
  FILE *f;
  int every;
  double *pos, *ax;
} trajectory;

/* One extended-XYZ frame: species B (bead) or S (sphere), position, radius
 * and the body axis t. */
static void write_frame(const ex_sim *s, trajectory *tr) {
  ms_swimmer_get_positions(s->sw, tr->pos, 3 * s->np);
  ms_swimmer_get_axes(s->sw, tr->ax, 9 * s->np);
  fprintf(tr->f, "%zu\nTime=%.10g Properties=species:S:1:pos:R:3:radius:R:1:t:R:3\n", s->np,
          ms_stepper_time(s->st));
  for (size_t i = 0; i < s->np; i++) {
    int sphere = i + 1 == s->np;
    fprintf(tr->f, "%s %.10g %.10g %.10g %.6g %.8g %.8g %.8g\n", sphere ? "S" : "B", tr->pos[3 * i],
            tr->pos[3 * i + 1], tr->pos[3 * i + 2],
            sphere ? s->sp.sphere_radius : s->sp.bead_radius, tr->ax[9 * i], tr->ax[9 * i + 1],
            tr->ax[9 * i + 2]);
  }
}

static void frame_hook(ex_sim *s, uint64_t steps, void *user) {
  trajectory *tr = user;
  if (steps % (uint64_t)tr->every == 0) write_frame(s, tr);
}

int main(int argc, char **argv) {
  options o;
  int pr = parse(argc, argv, &o);
  if (pr) return pr == 1 ? 0 : pr;
  ex_sim s;
  trajectory tr = {0};
  int rc = 1;
  if (ex_sim_create(&o.c, &s) != MS_OK) goto done;
  s.quiet = o.quiet;
  if (o.output) {
    tr.f = fopen(o.output, "w");
    tr.pos = malloc(3 * s.np * sizeof(double));
    tr.ax = malloc(9 * s.np * sizeof(double));
    if (!tr.f || !tr.pos || !tr.ax) {
      fprintf(stderr, "swim: cannot write %s\n", o.output);
      goto done;
    }
    tr.every = o.output_every ? o.output_every : (int)(s.T / (20 * ms_stepper_dt(s.st)) + 0.5);
    if (tr.every < 1) tr.every = 1;
    write_frame(&s, &tr);
    s.on_step = frame_hook;
    s.on_step_user = &tr;
  }
  double t0 = ex_now(), U, U_prev;
  int periods, converged;
  if (ex_sim_converge(&s, o.min_periods, o.periods, o.converge, &U, &U_prev, &periods,
                      &converged) != MS_OK)
    goto done;
  double wall = ex_now() - t0;
  static const char *const lv[] = {"", "forces", "torques", "full"};
  printf("field = %s\nlevel = %s\nbackend = %s\nstepper = %s\n",
         o.c.field == MS_FIELD_PLANAR ? "planar" : "rotating", lv[o.c.level],
         o.c.backend == MS_FLUID_UNBOUNDED ? "unbounded" : "periodic",
         o.c.method == MS_METHOD_IMPLICIT ? "implicit" : "explicit");
  printf("Mn = %g\nSp = %g\nh0 = %g\nN = %d\nR = %.6g\nL = %.10g\n", o.c.Mn, o.c.Sp, o.c.h0, o.c.N,
         s.sp.sphere_radius, s.L);
  printf("tol = %.3g\ndt = %.6g\nsteps_per_period = %.6g\n", o.c.tol, ms_stepper_dt(s.st),
         (double)ms_stepper_steps(s.st) / periods);
  printf("U = %.7f\nU_previous_period = %.7f\nconverged = %s\nperiods = %d\n", U, U_prev,
         converged ? "yes" : "no", periods);
  printf("steps = %llu\nrejected_steps = %llu\nrhs_evals = %llu\njacobian_builds = %llu\n",
         (unsigned long long)ms_stepper_steps(s.st),
         (unsigned long long)ms_stepper_rejected_steps(s.st),
         (unsigned long long)ms_stepper_rhs_evals(s.st),
         (unsigned long long)ms_stepper_jacobian_builds(s.st));
  double rot, ten;
  ms_stepper_link_extremes(s.st, &rot, &ten);
  printf("max_length_error = %.3g\nmax_link_rotation = %.3g\nmax_tension_number = %.3g\n",
         ms_stepper_max_length_error(s.st), rot, ten);
  printf("wall_s = %.3f\n", wall);
  if (converged) {
    rc = 0;
  } else {
    fprintf(stderr, "swim: U did not converge to %g in %d periods\n", o.converge, periods);
    rc = 3;
  }
done:
  if (tr.f) fclose(tr.f);
  free(tr.pos);
  free(tr.ax);
  ex_sim_destroy(&s);
  return rc;
}
