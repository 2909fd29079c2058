/* Fig. 9 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): the force
 * dipole of the planar swimmer over one period of the field (23).
 *
 * Runs the paper's swimmer (Mn = 10, Sp = 3, h0 = 1, N = 15, R = 6a) until
 * its speed per period has converged, then over one more period evaluates
 * the state at equally spaced times (true integrator states: the stepper
 * lands on each sample time) and forms the effective force dipole G^T about
 * the tethered sphere (A1), its stresslet G^S (A2) and antisymmetric part
 * G^A (A3). Writes the nonzero components to a CSV, prints the period
 * averages, the symmetry checks and the torque check as `key = value`
 * lines, and calls gnuplot on the figure's script.
 *
 * fig10_rotating_dipole.c is this program with FIG_ROTATING set: one source,
 * so the two figures cannot drift apart in method. Public API only. */
#ifndef FIG_ROTATING
#define FIG_ROTATING 0
#endif

#include "support.h"

#include <errno.h>
#include <math.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

#if FIG_ROTATING
#define FIG_NAME "fig10"
#define FIG_PROG "fig10_rotating_dipole"
#define FIG_FIELD MS_FIELD_ROTATING
#else
#define FIG_NAME "fig9"
#define FIG_PROG "fig9_planar_dipole"
#define FIG_FIELD MS_FIELD_PLANAR
#endif

/* A component of G^S (part 0) or G^A (part 1); idx = 3 i + j, 0-based. */
typedef struct comp {
  const char *name;
  int part, idx;
} comp;

#if FIG_ROTATING
/* The rotating field (26) turns about x, and after the transient the
 * swimmer turns with it rigidly: G^T(t) = R_x(omega t) G^T(0) R_x^T. A
 * helix has no mirror plane, so every component is nonzero; G^S_11,
 * G^S_22 + G^S_33 and G^A_23 = T_x / 2 are constant, G^S_12, G^S_13,
 * G^A_12, G^A_13 turn at omega and G^S_22 - G^S_33, G^S_23 at 2 omega
 * (zero mean). */
static const comp cols[] = {{"GS11", 0, 0}, {"GS22", 0, 4}, {"GS33", 0, 8},
                            {"GS12", 0, 1}, {"GS13", 0, 2}, {"GS23", 0, 5},
                            {"GA12", 1, 1}, {"GA13", 1, 2}, {"GA23", 1, 5}};
static const comp zeros[] = {{"", 0, 0}};
#define NZERO 0
#define TORQUE_AXIS 0 /* G^A_23 = T_x / 2 */
#define TORQUE_COMP "GA23"
#else
/* The planar field (23) lies in the xy plane and the swimmer starts in it:
 * z -> -z maps the state to itself, so every F^n and Y_n - Y_{N+1} has no
 * z part, every torque is along z and every stresslet has S_13 = S_23 = 0.
 * Hence G^S_13 = G^S_23 = G^A_13 = G^A_23 = 0 and the nonzero components
 * are G^S_11, G^S_22, G^S_33 (= -G^S_11 - G^S_22, from the stresslets and
 * the trace) and G^S_12, and G^A_12 = T_z / 2: the paper's "four nonzero
 * components" of G^S and one of G^A. */
static const comp cols[] = {
    {"GS11", 0, 0}, {"GS22", 0, 4}, {"GS33", 0, 8}, {"GS12", 0, 1}, {"GA12", 1, 1}};
static const comp zeros[] = {{"GS13", 0, 2}, {"GS23", 0, 5}, {"GA13", 1, 2}, {"GA23", 1, 5}};
#define NZERO 4
#define TORQUE_AXIS 2 /* G^A_12 = T_z / 2 */
#define TORQUE_COMP "GA12"
#endif
#define NCOL (sizeof cols / sizeof cols[0])

/* The far-field check on this swimmer: the period mean of the FCM flow at
 * points that move with the sphere, Y_{N+1}(t) + h e, against (A4) of the
 * period-mean G^S and G^A, for the directions (27)-(30) use: +z (side by
 * side), +x (behind the sphere: the partner in front, for (30)) and -x
 * (beyond the free end: the partner behind), at h in units of L. The mean
 * flow at the partner's place is what moves it on average when the two beat
 * in step, as the synchronised pairs of the paper do. */
#define NPROBE_H 6
static const double probe_h[NPROBE_H] = {1.5, 2, 3, 5, 10, 30};
static const double probe_dir[3][3] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}};
static const char *const probe_name[3] = {"pz", "px", "mx"};

typedef struct options {
  ms_fcm_level level;
  const char *out_dir, *script;
  int samples, max_periods, min_periods, quiet, plot;
  double converge, dt;
} options;

/* EX_CLI_RUN, EX_CLI_DONE or EX_CLI_BAD (options.h). */
static int parse(int argc, char **argv, options *o) {
  *o = (options){.level = MS_FCM_FULL,
                 .out_dir = "docs/figures",
                 .script = NULL,
                 .samples = 200,
                 .max_periods = 12,
                 .min_periods = 3,
                 .quiet = 0,
                 .plot = 1,
                 .converge = 1e-4,
                 .dt = 0};
  int level = o->level, no_plot = 0;
  const ex_opt opts[] = {
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM multipoles kept"},
      /* even, so that the half-period symmetry pairs samples exactly */
      {"samples", EX_INT, &o->samples,
       .help = "samples over the period, >= 8, even; best a divisor of the\n"
               "steps per period, so the step size stays constant",
       .min = 8, .max = 1000000, .bounds = EX_GE_MIN | EX_LE_MAX, .multiple_of = 2},
      {"out-dir", EX_STRING, &o->out_dir, .arg = "DIR", .help = "where the CSV and PNGs go"},
      {"script", EX_STRING, &o->script, .help = "gnuplot script",
       .deflt = "DIR/" FIG_NAME ".gp, then docs/figures/" FIG_NAME ".gp"},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not call gnuplot"},
      {"max-periods", EX_INT, &o->max_periods, .help = "largest number of periods to converge",
       .min = 2, .bounds = EX_GE_MIN},
      {"min-periods", EX_INT, &o->min_periods, .help = "periods before convergence is judged",
       .min = 2, .bounds = EX_GE_MIN},
      {"converge", EX_DOUBLE, &o->converge,
       .help = "relative change of U per period that counts as converged", EX_POSITIVE},
      {"dt", EX_DOUBLE, &o->dt, .help = "fixed time step in 1/omega",
       .deflt = "the stepper's default", EX_POSITIVE},
      {"quiet", EX_FLAG, &o->quiet, .help = "no progress on stderr"},
      EX_OPT_END};
  char summary[512];
  snprintf(summary, sizeof summary,
           "Fig. %s of Keaveny & Maxey (2008): the force dipole G^T (A1), its stresslet G^S (A2)\n"
           "and antisymmetric part G^A (A3) of the %s swimmer over one period, after its speed\n"
           "has converged. Writes DIR/" FIG_NAME ".csv, prints period averages as key = value,\n"
           "and plots DIR/" FIG_NAME "_*.png with gnuplot.",
           FIG_ROTATING ? "10" : "9", FIG_ROTATING ? "rotating (26)" : "planar (23)");
  const ex_cli cli = {FIG_PROG, summary, opts, NULL};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return r;
  o->level = (ms_fcm_level)level;
  o->plot = !no_plot;
  /* quoted for gnuplot */
  if (strchr(o->out_dir, '\'')) return ex_cli_error(&cli, "--out-dir contains a quote");
  if (o->min_periods > o->max_periods)
    return ex_cli_error(&cli, "--min-periods exceeds --max-periods");
  return EX_CLI_RUN;
}

static double comp_value(const comp *c, const double GS[9], const double GA[9]) {
  return c->part ? GA[c->idx] : GS[c->idx];
}

static double max_abs9(const double G[9]) {
  double m = 0;
  for (int i = 0; i < 9; i++) m = fmax(m, fabs(G[i]));
  return m;
}

/* out = Q G Q^T for a 3 x 3 Q (row-major). */
static void transform(const double Q[9], const double G[9], double out[9]) {
  double t[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      double s = 0;
      for (int k = 0; k < 3; k++) s += Q[3 * i + k] * G[3 * k + j];
      t[3 * i + j] = s;
    }
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      double s = 0;
      for (int k = 0; k < 3; k++) s += t[3 * i + k] * Q[3 * j + k];
      out[3 * i + j] = s;
    }
}

/* How far the sampled G^T (K + 1 samples over one period, 9 each) is from
 * the symmetry the field imposes on the periodic state, relative to max|G^T|.
 * Planar: the field at t + T/2 is the field at t reflected in y -> -y, so
 * G^T(t + T/2) = M G^T(t) M with M = diag(1, -1, 1) (G^T is a true tensor:
 * G = -F d for a couple), which makes <G^S_12> = <G^A_12> = 0.
 * Rotating: the field at t is the field at t_0 turned by omega (t - t_0)
 * about x, so G^T(t) = R G^T(t_0) R^T. */
static double symmetry_defect(const double *G, int K, double omega, double dt_sample) {
  double gmax = 0, worst = 0, Q[9], g[9];
  for (int k = 0; k <= K; k++) gmax = fmax(gmax, max_abs9(G + 9 * k));
#if FIG_ROTATING
  for (int k = 0; k <= K; k++) {
    double ph = omega * dt_sample * k, c = cos(ph), s = sin(ph);
    const double R[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    memcpy(Q, R, sizeof Q);
    transform(Q, G, g);
    for (int i = 0; i < 9; i++) worst = fmax(worst, fabs(G[9 * k + i] - g[i]));
  }
#else
  (void)omega;
  (void)dt_sample;
  const double M[9] = {1, 0, 0, 0, -1, 0, 0, 0, 1};
  memcpy(Q, M, sizeof Q);
  for (int k = 0; k + K / 2 <= K; k++) {
    transform(Q, G + 9 * k, g);
    for (int i = 0; i < 9; i++) worst = fmax(worst, fabs(G[9 * (k + K / 2) + i] - g[i]));
  }
#endif
  return gmax > 0 ? worst / gmax : 0;
}

/* Runs gnuplot on the script with csv and outdir set; 0 on success. A
 * missing gnuplot is reported and is not an error of the figure run. */
static int plot(const options *o, const char *csv) {
  char script[4096], expr[8400];
  if (o->script) {
    snprintf(script, sizeof script, "%s", o->script);
  } else {
    snprintf(script, sizeof script, "%s/" FIG_NAME ".gp", o->out_dir);
    if (access(script, R_OK) != 0) snprintf(script, sizeof script, "docs/figures/" FIG_NAME ".gp");
  }
  if (access(script, R_OK) != 0) {
    fprintf(stderr, FIG_PROG ": no gnuplot script at %s (--script=FILE); no plots\n", script);
    return 1;
  }
  if (strchr(csv, '\'') || strchr(script, '\'')) {
    fprintf(stderr, FIG_PROG ": a path contains a quote; no plots\n");
    return 1;
  }
  snprintf(expr, sizeof expr, "csv='%s'; outdir='%s'", csv, o->out_dir);
  char *argv[] = {"gnuplot", "-e", expr, script, NULL};
  pid_t pid;
  int rc = posix_spawnp(&pid, "gnuplot", NULL, NULL, argv, environ);
  if (rc != 0) {
    fprintf(stderr, FIG_PROG ": cannot run gnuplot (%s); no plots\n", strerror(rc));
    return 1;
  }
  int status;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fprintf(stderr, FIG_PROG ": gnuplot %s failed (status %d)%s\n", script,
            WIFEXITED(status) ? WEXITSTATUS(status) : -1,
            WIFEXITED(status) && WEXITSTATUS(status) == 127 ? ": gnuplot not found" : "");
    return 1;
  }
  return 0;
}

int main(int argc, char **argv) {
  options o;
  int pr = parse(argc, argv, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);

  char csv[4096], tmp[4200];
  if ((size_t)snprintf(csv, sizeof csv, "%s/" FIG_NAME ".csv", o.out_dir) >= sizeof csv)
  {
    fprintf(stderr, FIG_PROG ": --out-dir too long\n");
    return 2;
  }
  /* Written to a temporary file renamed at the end, so a failed run leaves
   * the previous CSV; opened now, so an unwritable directory fails before
   * the run rather than after it. */
  snprintf(tmp, sizeof tmp, "%s.tmp", csv);
  FILE *out = fopen(tmp, "w");
  if (!out) {
    fprintf(stderr, FIG_PROG ": cannot write %s: %s\n", tmp, strerror(errno));
    return 1;
  }

  ex_config c;
  ex_config_default(&c);
  c.field = FIG_FIELD;
  c.level = o.level;
  c.dt = o.dt;
  ex_sim s = {0};
  const int K = o.samples;
  double *Gs = malloc(9 * (size_t)(K + 1) * sizeof(double));
  double *pos = NULL, *force = NULL, *torque = NULL, *moment = NULL, *S = NULL;
  int rc = 1;
  if (!Gs) {
    fprintf(stderr, FIG_PROG ": out of memory\n");
    goto done;
  }
  if (ex_sim_create(&c, &s) != MS_OK) goto done;
  s.quiet = o.quiet;
  const size_t np = s.np;
  pos = malloc(3 * np * sizeof(double));
  force = malloc(3 * np * sizeof(double));
  torque = malloc(3 * np * sizeof(double));
  moment = malloc(3 * np * sizeof(double));
  S = malloc(9 * np * sizeof(double));
  if (!pos || !force || !torque || !moment || !S) {
    fprintf(stderr, FIG_PROG ": out of memory\n");
    goto done;
  }
  ms_fluid_params qp;
  ms_fluid_get_params(s.fluid, &qp);
  const double eta = qp.viscosity, omega = s.fp.omega, mu0 = s.fp.mu0, L = s.L, T = s.T;

  /* 1. converge the speed, period by period, from the straight start */
  double w0 = ex_now(), U, U_prev;
  int periods, converged;
  if (!o.quiet) fprintf(stderr, FIG_PROG ": converging the speed (period by period)\n");
  if (ex_sim_converge(&s, o.min_periods, o.max_periods, o.converge, &U, &U_prev, &periods,
                      &converged) != MS_OK)
    goto done;
  if (!converged) {
    fprintf(stderr, FIG_PROG ": U did not converge to %g in %d periods\n", o.converge, periods);
    rc = 3;
    goto done;
  }
  double w1 = ex_now();

  /* 2. one more period, sampled at K + 1 equally spaced accepted states */
  fprintf(out, "t_over_T");
  for (size_t j = 0; j < NCOL; j++) fprintf(out, ",%s", cols[j].name);
  fprintf(out, ",Tfield_half\n");
  const double t_start = ms_stepper_time(s.st), h = T / K;
  double c0[3];
  ms_swimmer_sphere_centre(s.sw, c0);
  ms_farfield_mean mG = {0}, mT = {0}, mflow[NPROBE_H];
  memset(mflow, 0, sizeof mflow);
  double probe_pts[NPROBE_H * 9], probe_u[NPROBE_H * 9];
  double cmin[NCOL], cmax[NCOL], zmax[NZERO + 1], gmax = 0, ftot_rel = 0;
  double tq_worst = 0, tq_scale = 0;
  for (size_t j = 0; j < NCOL; j++) {
    cmin[j] = INFINITY;
    cmax[j] = -INFINITY;
  }
  for (int j = 0; j <= NZERO; j++) zmax[j] = 0;
  for (int k = 0; k <= K; k++) {
    double t = k == K ? t_start + T : t_start + k * h;
    if (k > 0) {
      ms_status st = ms_stepper_advance(s.st, t);
      if (st != MS_OK) {
        fprintf(stderr, "\n" FIG_PROG ": stopped at t = %.6g: %s: %s\n", ms_stepper_time(s.st),
                ms_strerror(st), ms_stepper_last_error(s.st));
        goto done;
      }
    }
    ms_evaluation ev = {.force = force, .torque = torque, .moment = moment, .stresslet = S};
    ms_status st = ms_stepper_evaluate(s.st, &ev, np);
    double H[3], GT[9], GS[9], GA[9], ft[3];
    if (st == MS_OK) st = ms_swimmer_get_positions(s.sw, pos, 3 * np);
    if (st == MS_OK) st = ms_field_eval(s.field, t, H);
    /* (A1) about the tethered sphere, the last particle */
    if (st == MS_OK) st = ms_farfield_total(np, pos, force, torque, S, pos + 3 * (np - 1), GT, ft);
    if (st == MS_OK) st = ms_farfield_split(GT, GS, GA, NULL); /* (A2), (A3) */
    if (st == MS_OK) st = ms_farfield_mean_add_trapezoid(&mG, t, GT);
    /* the field's torque mu0 sum_n m_n x H (magswim/farfield.h: G^A_ij = (1/2) eps_ijk T_k) */
    double Tf[9] = {0}, fsum = 0;
    for (size_t n = 0; n < np; n++) {
      const double *m = moment + 3 * n;
      Tf[0] += mu0 * (m[1] * H[2] - m[2] * H[1]);
      Tf[1] += mu0 * (m[2] * H[0] - m[0] * H[2]);
      Tf[2] += mu0 * (m[0] * H[1] - m[1] * H[0]);
      fsum += fabs(force[3 * n]) + fabs(force[3 * n + 1]) + fabs(force[3 * n + 2]);
    }
    if (st == MS_OK) st = ms_farfield_mean_add_trapezoid(&mT, t, Tf);
    /* the flow of this state's solve (ms_stepper_evaluate has just solved) */
    for (int a = 0; a < NPROBE_H; a++)
      for (int d = 0; d < 3; d++)
        for (int i = 0; i < 3; i++)
          probe_pts[9 * a + 3 * d + i] = pos[3 * (np - 1) + i] + probe_h[a] * L * probe_dir[d][i];
    if (st == MS_OK) st = ms_fluid_velocity_at(s.fluid, 3 * NPROBE_H, probe_pts, probe_u);
    for (int a = 0; a < NPROBE_H && st == MS_OK; a++)
      st = ms_farfield_mean_add_trapezoid(&mflow[a], t, probe_u + 9 * a);
    if (st != MS_OK) {
      fprintf(stderr, "\n" FIG_PROG ": sample %d: %s: %s\n", k, ms_strerror(st),
              ms_stepper_last_error(s.st));
      goto done;
    }
    memcpy(Gs + 9 * k, GT, sizeof GT);
    gmax = fmax(gmax, max_abs9(GT));
    ftot_rel = fmax(ftot_rel, (fabs(ft[0]) + fabs(ft[1]) + fabs(ft[2])) / fsum);
    const double ga[3] = {GA[5], GA[6], GA[1]}; /* T/2 = (G^A_23, G^A_31, G^A_12) */
    for (int i = 0; i < 3; i++) {
      tq_worst = fmax(tq_worst, fabs(ga[i] - 0.5 * Tf[i]));
      tq_scale = fmax(tq_scale, fabs(0.5 * Tf[i]));
    }
    fprintf(out, "%.6f", (t - t_start) / T);
    for (size_t j = 0; j < NCOL; j++) {
      double v = comp_value(&cols[j], GS, GA);
      cmin[j] = fmin(cmin[j], v);
      cmax[j] = fmax(cmax[j], v);
      fprintf(out, ",%.9e", v);
    }
    fprintf(out, ",%.9e\n", 0.5 * Tf[TORQUE_AXIS]);
    for (int j = 0; j < NZERO; j++) zmax[j] = fmax(zmax[j], fabs(comp_value(&zeros[j], GS, GA)));
    if (!o.quiet && (k % 10 == 0 || k == K)) {
      fprintf(stderr, "\r  sampling the period: %d / %d   ", k, K);
      fflush(stderr);
    }
  }
  if (!o.quiet) fprintf(stderr, "\n");
  int wr = fclose(out);
  out = NULL;
  if (wr != 0 || rename(tmp, csv) != 0) {
    fprintf(stderr, FIG_PROG ": error writing %s: %s\n", csv, strerror(errno));
    goto done;
  }
  double w2 = ex_now();
  double c1[3];
  ms_swimmer_sphere_centre(s.sw, c1);
  const double U_window = -(c1[0] - c0[0]) / (T * L * omega);

  /* 3. period averages and what follows from them */
  double Gbar[9], GSb[9], GAb[9], trace, Tbar[9], Tg[3];
  if (ms_farfield_mean_get(&mG, Gbar, NULL) != MS_OK || ms_farfield_mean_get(&mT, Tbar, NULL) != MS_OK ||
      ms_farfield_split(Gbar, GSb, GAb, &trace) != MS_OK || ms_farfield_torque(Gbar, Tg) != MS_OK) {
    fprintf(stderr, FIG_PROG ": period average failed\n");
    goto done;
  }
  static const char *const lv[] = {"", "forces", "torques", "full"};
  printf("figure = %s\nfield = %s\nlevel = %s\n", FIG_NAME, FIG_ROTATING ? "rotating" : "planar",
         lv[o.level]);
  printf("Mn = %g\nSp = %g\nh0 = %g\nN = %d\nR = %.6g\nL = %.10g\neta = %g\nomega = %g\nmu0 = %g\n",
         c.Mn, c.Sp, c.h0, c.N, s.sp.sphere_radius, L, eta, omega, mu0);
  printf("units_G = eta omega a^3\n");
  printf("U = %.7f\nU_previous_period = %.7f\nperiods_to_converge = %d\nU_sampled_period = %.7f\n",
         U, U_prev, periods, U_window);
  printf("window_start_over_T = %.6f\nsamples = %d\nsteps_per_period = %.6g\n", t_start / T, K,
         T / ms_stepper_dt(s.st));
  printf("steps = %llu\nrejected_steps = %llu\nmax_length_error = %.3g\n",
         (unsigned long long)ms_stepper_steps(s.st),
         (unsigned long long)ms_stepper_rejected_steps(s.st), ms_stepper_max_length_error(s.st));
  static const char *const ij[9] = {"11", "12", "13", "21", "22", "23", "31", "32", "33"};
  for (int i = 0; i < 9; i++)
    if (i == 0 || i == 1 || i == 2 || i == 4 || i == 5 || i == 8) printf("mean_GS%s = %.8e\n", ij[i], GSb[i]);
  printf("mean_GA12 = %.8e\nmean_GA13 = %.8e\nmean_GA23 = %.8e\nmean_trace_GT = %.8e\n", GAb[1],
         GAb[2], GAb[5], trace);
  for (size_t j = 0; j < NCOL; j++)
    printf("min_%s = %.8e\nmax_%s = %.8e\n", cols[j].name, cmin[j], cols[j].name, cmax[j]);
  printf("max_abs_GT = %.8e\n", gmax);
  for (int j = 0; j < NZERO; j++)
    printf("max_abs_%s = %.3e\nmax_abs_%s_over_max_abs_GT = %.3e\n", zeros[j].name, zmax[j],
           zeros[j].name, zmax[j] / gmax);
  printf("%s = %.3e\n", FIG_ROTATING ? "rotation_symmetry_defect" : "halfperiod_symmetry_defect",
         symmetry_defect(Gs, K, omega, h));
  printf("max_total_force_over_sum_abs_force = %.3e\n", ftot_rel);
  /* the torque check: G^A = (1/2) eps T with T the field's torque */
  const double ga_mean = FIG_ROTATING ? GAb[5] : GAb[1];
  const double tf_half = 0.5 * Tbar[TORQUE_AXIS];
  printf("torque_check_component = %s\n", TORQUE_COMP);
  printf("mean_%s = %.10e\nmean_half_field_torque = %.10e\n", TORQUE_COMP, ga_mean, tf_half);
  /* relative to the mean for the rotating swimmer; the planar mean is zero
   * by symmetry, so its difference is measured against the amplitude */
  printf("mean_torque_diff_over_mean = %.3e\n", fabs(ga_mean - tf_half) / fmax(fabs(tf_half), 1e-300));
  printf("mean_torque_diff_over_max_half_torque = %.3e\n", fabs(ga_mean - tf_half) / tq_scale);
  printf("mean_field_torque = %.8e %.8e %.8e\n", Tbar[0], Tbar[1], Tbar[2]);
  printf("mean_GT_torque = %.8e %.8e %.8e\n", Tg[0], Tg[1], Tg[2]);
  printf("max_instant_torque_diff_over_max_half_torque = %.3e\n", tq_worst / tq_scale);
#if FIG_ROTATING
  {
    const size_t a = 8, d = 0; /* GA23, GS11 in cols */
    printf("spread_GA23 = %.3e\nspread_GA23_over_mean = %.3e\n", cmax[a] - cmin[a],
           (cmax[a] - cmin[a]) / fabs(GAb[5]));
    printf("spread_GS11_over_mean = %.3e\n", (cmax[d] - cmin[d]) / fabs(GSb[0]));
  }
#endif
  /* (27)/(28), (29), (30) at separation h = L, in units of L omega; they scale as (L/h)^2 */
  double v27, v29, v30;
  if (ms_farfield_repulsion(GSb, eta, L, &v27) != MS_OK ||
      ms_farfield_precession(GAb, eta, L, &v29) != MS_OK ||
      ms_farfield_consecutive(GSb, eta, L, &v30) != MS_OK) {
    fprintf(stderr, FIG_PROG ": predictions failed\n");
    goto done;
  }
  printf("pred_repulsion_27_28_at_h_L_over_L_omega = %.6e\n", v27 / (L * omega));
  printf("pred_precession_29_at_h_L_over_L_omega = %.6e\n", v29 / (L * omega));
  printf("pred_consecutive_30_at_d_L_over_L_omega = %.6e\n", v30 / (L * omega));
  /* the far-field check: mean flow against (A4) of the mean dipole, in L omega */
  for (int a = 0; a < NPROBE_H; a++) {
    double um[9];
    if (ms_farfield_mean_get(&mflow[a], um, NULL) != MS_OK) {
      fprintf(stderr, FIG_PROG ": mean flow failed\n");
      goto done;
    }
    for (int d = 0; d < 3; d++) {
      double x[3], v[3], du = 0, nv = 0;
      for (int i = 0; i < 3; i++) x[i] = probe_h[a] * L * probe_dir[d][i];
      if (ms_farfield_flow(GSb, GAb, eta, x, v) != MS_OK) {
        fprintf(stderr, FIG_PROG ": (A4) failed\n");
        goto done;
      }
      for (int i = 0; i < 3; i++) {
        du += (um[3 * d + i] - v[i]) * (um[3 * d + i] - v[i]);
        nv += v[i] * v[i];
      }
      const double sc = 1.0 / (L * omega);
      printf("meanflow_%s_%gL = %.6e %.6e %.6e\n", probe_name[d], probe_h[a], sc * um[3 * d],
             sc * um[3 * d + 1], sc * um[3 * d + 2]);
      printf("a4_%s_%gL = %.6e %.6e %.6e\n", probe_name[d], probe_h[a], sc * v[0], sc * v[1],
             sc * v[2]);
      printf("reldiff_%s_%gL = %.4f\n", probe_name[d], probe_h[a], sqrt(du / nv));
    }
  }
  printf("csv = %s\n", csv);
  printf("wall_converge_s = %.2f\nwall_sample_s = %.2f\n", w1 - w0, w2 - w1);
  fflush(stdout);
  rc = 0;
  if (o.plot) {
    double w3 = ex_now();
    if (plot(&o, csv) == 0) {
      printf("png = %s/" FIG_NAME "_stresslet.png %s/" FIG_NAME "_antisymmetric.png\n", o.out_dir,
             o.out_dir);
      printf("wall_plot_s = %.2f\n", ex_now() - w3);
    }
  }
  printf("wall_s = %.2f\n", ex_now() - w0);
done:
  if (out) {
    fclose(out);
    remove(tmp);
  }
  free(Gs);
  free(pos);
  free(force);
  free(torque);
  free(moment);
  free(S);
  ex_sim_destroy(&s);
  return rc;
}
