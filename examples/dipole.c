/* The force-dipole figures; see dipole.h. */
#include "dipole.h"

#include "plot.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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

/* Most components a figure lists. */
#define MAX_COMP 9

typedef struct options {
  ms_fcm_level level;
  const char *out_dir, *script;
  int samples, max_periods, min_periods, quiet, plot;
  double converge, dt;
} options;

/* EX_CLI_RUN, EX_CLI_DONE or EX_CLI_BAD (options.h). */
static int parse(const dipole_figure *fig, int argc, char **argv, options *o) {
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
  char script_default[256];
  snprintf(script_default, sizeof script_default, "DIR/%s.gp, then docs/figures/%s.gp", fig->name,
           fig->name);
  const ex_opt opts[] = {
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM multipoles kept"},
      /* even, so that the half-period symmetry pairs samples exactly */
      {"samples", EX_INT, &o->samples,
       .help = "samples over the period, >= 8, even; best a divisor of the\n"
               "steps per period, so the step size stays constant",
       .min = 8, .max = 1000000, .bounds = EX_GE_MIN | EX_LE_MAX, .multiple_of = 2},
      {"out-dir", EX_STRING, &o->out_dir, .arg = "DIR", .help = "where the CSV and PNGs go"},
      {"script", EX_STRING, &o->script, .help = "gnuplot script", .deflt = script_default},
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
           "has converged. Writes DIR/%s.csv, prints period averages as key = value,\n"
           "and plots DIR/%s_*.png with gnuplot.",
           fig->number, fig->field_text, fig->name, fig->name);
  const ex_cli cli = {fig->prog, summary, opts, NULL};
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

static double comp_value(const dipole_comp *c, const double GS[9], const double GA[9]) {
  return c->part ? GA[c->idx] : GS[c->idx];
}

double dipole_max_abs9(const double G[9]) {
  double m = 0;
  for (int i = 0; i < 9; i++) m = fmax(m, fabs(G[i]));
  return m;
}

void dipole_transform(const double Q[9], const double G[9], double out[9]) {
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

/* The gnuplot script: --script, else DIR/<name>.gp, else docs/figures/<name>.gp. */
static int plot(const dipole_figure *fig, const options *o, const char *csv) {
  char script[4096];
  if (o->script) {
    snprintf(script, sizeof script, "%s", o->script);
  } else {
    snprintf(script, sizeof script, "%s/%s.gp", o->out_dir, fig->name);
    if (access(script, R_OK) != 0) snprintf(script, sizeof script, "docs/figures/%s.gp", fig->name);
  }
  const ex_plot_var vars[] = {{"csv", csv, 0}, {"outdir", o->out_dir, 0}, {NULL, NULL, 0}};
  return ex_plot(fig->prog, script, vars);
}

/* Per-particle buffers of one evaluation. */
typedef struct buffers {
  double *pos, *force, *torque, *moment, *S;
} buffers;

static void buffers_free(buffers *b) {
  free(b->pos);
  free(b->force);
  free(b->torque);
  free(b->moment);
  free(b->S);
}

static int buffers_alloc(buffers *b, size_t np) {
  b->pos = malloc(3 * np * sizeof(double));
  b->force = malloc(3 * np * sizeof(double));
  b->torque = malloc(3 * np * sizeof(double));
  b->moment = malloc(3 * np * sizeof(double));
  b->S = malloc(9 * np * sizeof(double));
  return b->pos && b->force && b->torque && b->moment && b->S;
}

/* What the sampled period accumulates. */
typedef struct period {
  double *Gs;              /* G^T at the K + 1 samples, 9 each */
  double t_start, c0[3];   /* time and sphere centre at the first sample */
  ms_farfield_mean mG, mT; /* means of G^T and of the field's torque */
  ms_farfield_mean mflow[NPROBE_H];
  double cmin[MAX_COMP], cmax[MAX_COMP], zmax[MAX_COMP + 1];
  double gmax, ftot_rel, tq_worst, tq_scale;
} period;

/* One more period, sampled at K + 1 equally spaced accepted states, the CSV
 * rows written to out. 0 on success (failures said on stderr). */
static int sample_period(const dipole_figure *fig, const options *o, ex_sim *s, buffers *b, int K,
                         FILE *out, period *pd) {
  const size_t np = s->np;
  const double L = s->L, T = s->T, mu0 = s->fp.mu0;
  fprintf(out, "t_over_T");
  for (size_t j = 0; j < fig->n_cols; j++) fprintf(out, ",%s", fig->cols[j].name);
  fprintf(out, ",Tfield_half\n");
  const double t_start = ms_stepper_time(s->st), h = T / K;
  pd->t_start = t_start;
  ms_swimmer_sphere_centre(s->sw, pd->c0);
  memset(&pd->mG, 0, sizeof pd->mG);
  memset(&pd->mT, 0, sizeof pd->mT);
  memset(pd->mflow, 0, sizeof pd->mflow);
  double probe_pts[NPROBE_H * 9], probe_u[NPROBE_H * 9];
  pd->gmax = pd->ftot_rel = pd->tq_worst = pd->tq_scale = 0;
  for (size_t j = 0; j < fig->n_cols; j++) {
    pd->cmin[j] = INFINITY;
    pd->cmax[j] = -INFINITY;
  }
  for (size_t j = 0; j <= fig->n_zeros; j++) pd->zmax[j] = 0;
  for (int k = 0; k <= K; k++) {
    double t = k == K ? t_start + T : t_start + k * h;
    if (k > 0) {
      ms_status st = ms_stepper_advance(s->st, t);
      if (st != MS_OK) {
        fprintf(stderr, "\n%s: stopped at t = %.6g: %s: %s\n", fig->prog, ms_stepper_time(s->st),
                ms_strerror(st), ms_stepper_last_error(s->st));
        return 1;
      }
    }
    ms_evaluation ev = {
        .force = b->force, .torque = b->torque, .moment = b->moment, .stresslet = b->S};
    ms_status st = ms_stepper_evaluate(s->st, &ev, np);
    double H[3], GT[9], GS[9], GA[9], ft[3];
    if (st == MS_OK) st = ms_swimmer_get_positions(s->sw, b->pos, 3 * np);
    if (st == MS_OK) st = ms_field_eval(s->field, t, H);
    /* (A1) about the tethered sphere, the last particle */
    if (st == MS_OK)
      st = ms_farfield_total(np, b->pos, b->force, b->torque, b->S, b->pos + 3 * (np - 1), GT, ft);
    if (st == MS_OK) st = ms_farfield_split(GT, GS, GA, NULL); /* (A2), (A3) */
    if (st == MS_OK) st = ms_farfield_mean_add_trapezoid(&pd->mG, t, GT);
    /* the field's torque mu0 sum_n m_n x H (magswim/farfield.h: G^A_ij = (1/2) eps_ijk T_k) */
    double Tf[9] = {0}, fsum = 0;
    for (size_t n = 0; n < np; n++) {
      const double *m = b->moment + 3 * n, *f = b->force + 3 * n;
      Tf[0] += mu0 * (m[1] * H[2] - m[2] * H[1]);
      Tf[1] += mu0 * (m[2] * H[0] - m[0] * H[2]);
      Tf[2] += mu0 * (m[0] * H[1] - m[1] * H[0]);
      fsum += fabs(f[0]) + fabs(f[1]) + fabs(f[2]);
    }
    if (st == MS_OK) st = ms_farfield_mean_add_trapezoid(&pd->mT, t, Tf);
    /* the flow of this state's solve (ms_stepper_evaluate has just solved) */
    for (int a = 0; a < NPROBE_H; a++)
      for (int d = 0; d < 3; d++)
        for (int i = 0; i < 3; i++)
          probe_pts[9 * a + 3 * d + i] =
              b->pos[3 * (np - 1) + i] + probe_h[a] * L * probe_dir[d][i];
    if (st == MS_OK) st = ms_fluid_velocity_at(s->fluid, 3 * NPROBE_H, probe_pts, probe_u);
    for (int a = 0; a < NPROBE_H && st == MS_OK; a++)
      st = ms_farfield_mean_add_trapezoid(&pd->mflow[a], t, probe_u + 9 * a);
    if (st != MS_OK) {
      fprintf(stderr, "\n%s: sample %d: %s: %s\n", fig->prog, k, ms_strerror(st),
              ms_stepper_last_error(s->st));
      return 1;
    }
    memcpy(pd->Gs + 9 * k, GT, sizeof GT);
    pd->gmax = fmax(pd->gmax, dipole_max_abs9(GT));
    pd->ftot_rel = fmax(pd->ftot_rel, (fabs(ft[0]) + fabs(ft[1]) + fabs(ft[2])) / fsum);
    const double ga[3] = {GA[5], GA[6], GA[1]}; /* T/2 = (G^A_23, G^A_31, G^A_12) */
    for (int i = 0; i < 3; i++) {
      pd->tq_worst = fmax(pd->tq_worst, fabs(ga[i] - 0.5 * Tf[i]));
      pd->tq_scale = fmax(pd->tq_scale, fabs(0.5 * Tf[i]));
    }
    fprintf(out, "%.6f", (t - t_start) / T);
    for (size_t j = 0; j < fig->n_cols; j++) {
      double v = comp_value(&fig->cols[j], GS, GA);
      pd->cmin[j] = fmin(pd->cmin[j], v);
      pd->cmax[j] = fmax(pd->cmax[j], v);
      fprintf(out, ",%.9e", v);
    }
    fprintf(out, ",%.9e\n", 0.5 * Tf[fig->torque_axis]);
    for (size_t j = 0; j < fig->n_zeros; j++)
      pd->zmax[j] = fmax(pd->zmax[j], fabs(comp_value(&fig->zeros[j], GS, GA)));
    if (!o->quiet && (k % 10 == 0 || k == K)) {
      fprintf(stderr, "\r  sampling the period: %d / %d   ", k, K);
      fflush(stderr);
    }
  }
  if (!o->quiet) fprintf(stderr, "\n");
  return 0;
}

/* The index of the column called name, or -1. */
static int column(const dipole_figure *fig, const char *name) {
  for (size_t j = 0; j < fig->n_cols; j++)
    if (!strcmp(fig->cols[j].name, name)) return (int)j;
  return -1;
}

/* The convergence run's outcome and the sampled period's speed. */
typedef struct speeds {
  double U, U_prev, U_window;
  int periods;
} speeds;

/* The period means and what follows from them, as key = value lines. 0 on success. */
static int report(const dipole_figure *fig, const options *o, const ex_config *c, const ex_sim *s,
                  const period *pd, const speeds *u, int K) {
  const double L = s->L, T = s->T, omega = s->fp.omega, h = T / K;
  ms_fluid_params qp;
  ms_fluid_get_params(s->fluid, &qp);
  const double eta = qp.viscosity;
  double Gbar[9], GSb[9], GAb[9], trace, Tbar[9], Tg[3];
  if (ms_farfield_mean_get(&pd->mG, Gbar, NULL) != MS_OK ||
      ms_farfield_mean_get(&pd->mT, Tbar, NULL) != MS_OK ||
      ms_farfield_split(Gbar, GSb, GAb, &trace) != MS_OK || ms_farfield_torque(Gbar, Tg) != MS_OK) {
    fprintf(stderr, "%s: period average failed\n", fig->prog);
    return 1;
  }
  printf("figure = %s\nfield = %s\nlevel = %s\n", fig->name,
         fig->field == MS_FIELD_ROTATING ? "rotating" : "planar", ex_level_name(o->level));
  printf("Mn = %g\nSp = %g\nh0 = %g\nN = %d\nR = %.6g\nL = %.10g\neta = %g\nomega = %g\nmu0 = %g\n",
         c->Mn, c->Sp, c->h0, c->N, s->sp.sphere_radius, L, eta, omega, s->fp.mu0);
  printf("units_G = eta omega a^3\n");
  printf("U = %.7f\nU_previous_period = %.7f\nperiods_to_converge = %d\nU_sampled_period = %.7f\n",
         u->U, u->U_prev, u->periods, u->U_window);
  printf("window_start_over_T = %.6f\nsamples = %d\nsteps_per_period = %.6g\n", pd->t_start / T, K,
         T / ms_stepper_dt(s->st));
  printf("steps = %llu\nrejected_steps = %llu\nmax_length_error = %.3g\n",
         (unsigned long long)ms_stepper_steps(s->st),
         (unsigned long long)ms_stepper_rejected_steps(s->st), ms_stepper_max_length_error(s->st));
  static const char *const ij[9] = {"11", "12", "13", "21", "22", "23", "31", "32", "33"};
  for (int i = 0; i < 9; i++)
    if (i == 0 || i == 1 || i == 2 || i == 4 || i == 5 || i == 8)
      printf("mean_GS%s = %.8e\n", ij[i], GSb[i]);
  printf("mean_GA12 = %.8e\nmean_GA13 = %.8e\nmean_GA23 = %.8e\nmean_trace_GT = %.8e\n", GAb[1],
         GAb[2], GAb[5], trace);
  for (size_t j = 0; j < fig->n_cols; j++)
    printf("min_%s = %.8e\nmax_%s = %.8e\n", fig->cols[j].name, pd->cmin[j], fig->cols[j].name,
           pd->cmax[j]);
  printf("max_abs_GT = %.8e\n", pd->gmax);
  for (size_t j = 0; j < fig->n_zeros; j++)
    printf("max_abs_%s = %.3e\nmax_abs_%s_over_max_abs_GT = %.3e\n", fig->zeros[j].name,
           pd->zmax[j], fig->zeros[j].name, pd->zmax[j] / pd->gmax);
  printf("%s = %.3e\n", fig->symmetry_key, fig->symmetry_defect(pd->Gs, K, omega, h));
  printf("max_total_force_over_sum_abs_force = %.3e\n", pd->ftot_rel);
  /* the torque check: G^A = (1/2) eps T with T the field's torque */
  const double ga_mean = GAb[fig->torque_ga];
  const double tf_half = 0.5 * Tbar[fig->torque_axis];
  printf("torque_check_component = %s\n", fig->torque_comp);
  printf("mean_%s = %.10e\nmean_half_field_torque = %.10e\n", fig->torque_comp, ga_mean, tf_half);
  /* relative to the mean for the rotating swimmer; the planar mean is zero
   * by symmetry, so its difference is measured against the amplitude */
  printf("mean_torque_diff_over_mean = %.3e\n",
         fabs(ga_mean - tf_half) / fmax(fabs(tf_half), 1e-300));
  printf("mean_torque_diff_over_max_half_torque = %.3e\n", fabs(ga_mean - tf_half) / pd->tq_scale);
  printf("mean_field_torque = %.8e %.8e %.8e\n", Tbar[0], Tbar[1], Tbar[2]);
  printf("mean_GT_torque = %.8e %.8e %.8e\n", Tg[0], Tg[1], Tg[2]);
  printf("max_instant_torque_diff_over_max_half_torque = %.3e\n", pd->tq_worst / pd->tq_scale);
  int a23 = column(fig, "GA23"), s11 = column(fig, "GS11");
  if (fig->constant_parts && a23 >= 0 && s11 >= 0) {
    printf("spread_GA23 = %.3e\nspread_GA23_over_mean = %.3e\n", pd->cmax[a23] - pd->cmin[a23],
           (pd->cmax[a23] - pd->cmin[a23]) / fabs(GAb[5]));
    printf("spread_GS11_over_mean = %.3e\n", (pd->cmax[s11] - pd->cmin[s11]) / fabs(GSb[0]));
  }
  /* (27)/(28), (29), (30) at separation h = L, in units of L omega; they scale as (L/h)^2 */
  double v27, v29, v30;
  if (ms_farfield_repulsion(GSb, eta, L, &v27) != MS_OK ||
      ms_farfield_precession(GAb, eta, L, &v29) != MS_OK ||
      ms_farfield_consecutive(GSb, eta, L, &v30) != MS_OK) {
    fprintf(stderr, "%s: predictions failed\n", fig->prog);
    return 1;
  }
  printf("pred_repulsion_27_28_at_h_L_over_L_omega = %.6e\n", v27 / (L * omega));
  printf("pred_precession_29_at_h_L_over_L_omega = %.6e\n", v29 / (L * omega));
  printf("pred_consecutive_30_at_d_L_over_L_omega = %.6e\n", v30 / (L * omega));
  /* the far-field check: mean flow against (A4) of the mean dipole, in L omega */
  for (int a = 0; a < NPROBE_H; a++) {
    double um[9];
    if (ms_farfield_mean_get(&pd->mflow[a], um, NULL) != MS_OK) {
      fprintf(stderr, "%s: mean flow failed\n", fig->prog);
      return 1;
    }
    for (int d = 0; d < 3; d++) {
      double x[3], v[3], du = 0, nv = 0;
      for (int i = 0; i < 3; i++) x[i] = probe_h[a] * L * probe_dir[d][i];
      if (ms_farfield_flow(GSb, GAb, eta, x, v) != MS_OK) {
        fprintf(stderr, "%s: (A4) failed\n", fig->prog);
        return 1;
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
  return 0;
}

/* The rest of the run once the options are read and the CSV is open. */
static int run(const dipole_figure *fig, const options *o, const char *csv, const char *tmp,
               FILE **out) {
  ex_config c;
  ex_config_default(&c);
  c.field = fig->field;
  c.level = o->level;
  c.dt = o->dt;
  ex_sim s = {0};
  buffers b = {0};
  const int K = o->samples;
  period pd = {.Gs = malloc(9 * (size_t)(K + 1) * sizeof(double))};
  int rc = 1;
  if (!pd.Gs) {
    fprintf(stderr, "%s: out of memory\n", fig->prog);
    goto done;
  }
  if (ex_sim_create(&c, &s) != MS_OK) goto done;
  s.quiet = o->quiet;
  if (!buffers_alloc(&b, s.np)) {
    fprintf(stderr, "%s: out of memory\n", fig->prog);
    goto done;
  }
  /* 1. converge the speed, period by period, from the straight start */
  double w0 = ex_now();
  speeds u;
  int converged;
  if (!o->quiet) fprintf(stderr, "%s: converging the speed (period by period)\n", fig->prog);
  if (ex_sim_converge(&s, o->min_periods, o->max_periods, o->converge, &u.U, &u.U_prev, &u.periods,
                      &converged) != MS_OK)
    goto done;
  if (!converged) {
    fprintf(stderr, "%s: U did not converge to %g in %d periods\n", fig->prog, o->converge,
            u.periods);
    rc = 3;
    goto done;
  }
  double w1 = ex_now();
  /* 2. one more period, sampled at K + 1 equally spaced accepted states */
  if (sample_period(fig, o, &s, &b, K, *out, &pd) != 0) goto done;
  int wr = fclose(*out);
  *out = NULL;
  if (wr != 0 || rename(tmp, csv) != 0) {
    fprintf(stderr, "%s: error writing %s: %s\n", fig->prog, csv, strerror(errno));
    goto done;
  }
  double w2 = ex_now(), c1[3];
  ms_swimmer_sphere_centre(s.sw, c1);
  u.U_window = -(c1[0] - pd.c0[0]) / (s.T * s.L * s.fp.omega);
  /* 3. period averages and what follows from them */
  if (report(fig, o, &c, &s, &pd, &u, K) != 0) goto done;
  printf("csv = %s\n", csv);
  printf("wall_converge_s = %.2f\nwall_sample_s = %.2f\n", w1 - w0, w2 - w1);
  fflush(stdout);
  rc = 0;
  if (o->plot) {
    double w3 = ex_now();
    if (plot(fig, o, csv) == 0) {
      printf("png = %s/%s_stresslet.png %s/%s_antisymmetric.png\n", o->out_dir, fig->name,
             o->out_dir, fig->name);
      printf("wall_plot_s = %.2f\n", ex_now() - w3);
    }
  }
  printf("wall_s = %.2f\n", ex_now() - w0);
done:
  free(pd.Gs);
  buffers_free(&b);
  ex_sim_destroy(&s);
  return rc;
}

int dipole_main(int argc, char **argv, const dipole_figure *fig) {
  options o;
  int pr = parse(fig, argc, argv, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  char csv[4096], tmp[4200];
  if ((size_t)snprintf(csv, sizeof csv, "%s/%s.csv", o.out_dir, fig->name) >= sizeof csv) {
    fprintf(stderr, "%s: --out-dir too long\n", fig->prog);
    return 2;
  }
  /* Written to a temporary file renamed at the end, so a failed run leaves
   * the previous CSV; opened now, so an unwritable directory fails before
   * the run rather than after it. */
  snprintf(tmp, sizeof tmp, "%s.tmp", csv);
  FILE *out = fopen(tmp, "w");
  if (!out) {
    fprintf(stderr, "%s: cannot write %s: %s\n", fig->prog, tmp, strerror(errno));
    return 1;
  }
  int rc = run(fig, &o, csv, tmp, &out);
  if (out) {
    fclose(out);
    remove(tmp);
  }
  return rc;
}
