/* Benchmark and calibration of the periodic spectral FCM backend
 * (lib/fcm_spectral.c, docs/fcm_periodic.md).
 *
 *   bench_spectral [--quick] [--nmax N] [--measure] [--only SECTION] [out.csv]
 *
 * Sections (key = value lines on stdout; rows of out.csv for the chart
 * docs/figures/spectral_error_cost.gp):
 *   calib  the two error sources of the grid rule, each isolated: error of
 *          the pair grand mobility against exact lattice sums, divided by
 *          the rule's model (C x e^-x for the resolution, C erfc for the
 *          truncation) with C = 1: the largest ratio is the constant the
 *          rule needs.
 *   rule   grid_tol from 1e-2 to 1e-10 per level: the grid chosen, the worst
 *          error found over random pairs and triples (in units of grid_tol),
 *          and the cost of one solve of an N = 1000 suspension.
 *   closed a pair in growing boxes against the unbounded closed form of
 *          docs/model.md#closed-forms shifted by Hasimoto's -c/(6 pi eta L): agreement to
 *          the O(r^2/L^3) image remainder.
 *   scale  time per solve against N (radius 1, volume fraction 0.1), split
 *          into spreading, transforms and integration.
 *   cross  the same suspensions through the public API with the unbounded
 *          backend (closed-form pair sums, no images) against the periodic
 *          one, forces and torques levels: where the grid starts to pay.
 * Links the static library (internal entry points). Single-threaded. The
 * lattice sums are the tests' independent reference (tests/support). */
#include "clock.h"
#include "fcm_spectral.h"
#include "lattice_sums.h"
#include "options.h"
#include "periodic_scenes.h"
#include "threads.h"

#include <fftw3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- exact periodic FCM by lattice sums over k (no grid), eta = 1 ---- */
static void lattice_apply1(size_t n, const double *rad, const double box[3], const double *Y,
                           const double *F, const double *T, const double *S, double *V,
                           double *O, double *E) {
  if (!lattice_apply(n, rad, box, 1.0, Y, F, T, S, V, O, E)) exit(2);
}

/* Worst error of the grand mobility entries of n <= 4 particles, per block,
 * relative to the block's self term at the smaller radius of the pair:
 * e[0] V from F (1/(6 pi a)), e[1] Omega from F and V from tau
 * (1/(8 pi a^2)), e[2] Omega from tau (1/(8 pi a^3)), e[3] everything
 * involving stresslets or strains (scaled as their couplings). With
 * forces_only, the forces level: V and Omega from F only. */
static void grand_errors(ms__spectral *s, size_t n, const double *rad, const double box[3],
                         const double *Y, int forces_only, double e[4]) {
  double F[12], T[12], S[36], V[12], O[12], E[36], Vl[12], Ol[12], El[36];
  e[0] = e[1] = e[2] = e[3] = 0;
  int ncol = forces_only ? 3 : 11;
  for (size_t j = 0; j < n; j++)
    for (int c = 0; c < ncol; c++) {
      memset(F, 0, sizeof F);
      memset(T, 0, sizeof T);
      memset(S, 0, sizeof S);
      if (c < 3)
        F[3 * j + c] = 1;
      else if (c < 6)
        T[3 * j + c - 3] = 1;
      else
        sbasis(c - 6, S + 9 * j);
      if (ms__spectral_apply(s, Y, F, T, S, V, O, E, NULL) != MS_OK) exit(3);
      lattice_apply1(n, rad, box, Y, F, T, S, Vl, Ol, El);
      for (size_t i = 0; i < n; i++) {
        double a = fmin(rad[i], rad[j]);
        double st = 1 / (6 * M_PI * a), sc = 1 / (8 * M_PI * a * a), sr = 1 / (8 * M_PI * a * a * a);
        for (int q = 0; q < 3; q++) {
          double dv = fabs(V[3 * i + q] - Vl[3 * i + q]), dw = fabs(O[3 * i + q] - Ol[3 * i + q]);
          if (c < 3) {
            e[0] = fmax(e[0], dv / st);
            e[1] = fmax(e[1], dw / sc);
          } else if (c < 6) {
            e[1] = fmax(e[1], dv / sc);
            e[2] = fmax(e[2], dw / sr);
          } else {
            e[3] = fmax(e[3], fmax(dv / sc, dw / sr));
          }
        }
        if (!forces_only)
          for (int q = 0; q < 9; q++) {
            double de = fabs(E[9 * i + q] - El[9 * i + q]);
            double scl = c < 3 ? sc : c < 6 ? sr : 3 / (20 * M_PI * a * a * a);
            e[3] = fmax(e[3], de / scl);
          }
      }
    }
}

static FILE *csv = NULL;

/* ---- calib ---- */
static void calibrate(int quick) {
  const double ratios[3] = {1.0, 1.7, 2.6};
  int ncfg = quick ? 1 : 3;
  double worst_res = 0, worst_res_f = 0, worst_tr = 0;
  double sx = ms__sigma_xi(1), sd = ms__sigma_delta(1);
  const double kf = (1 + pow(sd / sx, 2)) / 2;
  /* resolution: support wide enough that truncation is < 1e-14 (hw = 7.6);
   * grid_tol = 0.1 admits sigma_X/dx >= 0.74. The box holds the widest
   * particle's support. */
  for (double rho = 0.75; rho < 1.76; rho += quick ? 0.3 : 0.1) {
    double er = 0, ef = 0;
    for (int c = 0; c < ncfg; c++) {
      double rad[2] = {1.0, ratios[c % 3]}, Y[6];
      double L = fmax(10.0, 2.1 * 7.6 * ms__sigma_delta(rad[1]));
      double box[3] = {L, 1.04 * L, 0.96 * L};
      unsigned long long rs = 1000 + (unsigned long long)c;
      ex_random_config(&rs, 2, rad, box, Y);
      for (int lev = 0; lev < 2; lev++) {
        ms_fluid_params p = ex_periodic_params(lev ? MS_FCM_TORQUES : MS_FCM_FORCES, box, 0.1);
        int ng = (int)ceil(box[0] / (sx / rho));
        p.grid[0] = ng;
        p.grid[1] = (int)ceil(box[1] / (box[0] / ng));
        p.grid[2] = (int)ceil(box[2] / (box[0] / ng));
        p.support = (int)ceil(2 * 7.6 * sd / (box[0] / ng));
        ms__spectral *s = NULL;
        char msg[MS_MSG_LEN];
        if (ms__spectral_create(&p, 2, rad, &s, msg) != MS_OK) {
          /* the widest particle's support may not fit this box: skip */
          continue;
        }
        double e[4], rr;
        ms__spectral_grid(s, NULL, NULL, &rr);
        grand_errors(s, 2, rad, box, Y, !lev, e);
        /* ratios only where the model is above the round-off floor of the
         * transforms (~1e-14): below it the error stops falling */
        double x = pow(M_PI * rr, 2);
        if (lev) {
          double m = fmax(fmax(e[0], e[1]), fmax(e[2], e[3]));
          if (x * exp(-x) > 1e-12) er = fmax(er, m / (x * exp(-x)));
        } else {
          double m = fmax(e[0], e[1]), xf = kf * x;
          if (xf * exp(-xf) > 1e-12) ef = fmax(ef, m / (xf * exp(-xf)));
        }
        ms__spectral_destroy(s);
      }
    }
    printf("calib.resolution sigma_dx = %.2f  ratio_torques = %.3g  ratio_forces = %.3g\n", rho, er,
           ef);
    if (csv) fprintf(csv, "calib_res,%.4f,%.4g,%.4g\n", rho, er, ef);
    worst_res = fmax(worst_res, er);
    worst_res_f = fmax(worst_res_f, ef);
  }
  /* truncation: grid fine enough that resolution is < 1e-14 (sigma_X/dx = 2.2) */
  for (double hw = 2.5; hw < 7.05; hw += quick ? 1.5 : 0.5) {
    double et = 0;
    for (int c = 0; c < ncfg; c++) {
      double rad[2] = {1.0, ratios[c % 3]}, Y[6];
      double L = fmax(10.0, 2.1 * hw * ms__sigma_delta(rad[1]));
      double box[3] = {L, 1.04 * L, 0.96 * L};
      unsigned long long rs = 2000 + (unsigned long long)c;
      ex_random_config(&rs, 2, rad, box, Y);
      ms_fluid_params p = ex_periodic_params(MS_FCM_TORQUES, box, 0.1);
      double h = sx / 2.2;
      for (int d = 0; d < 3; d++) p.grid[d] = (int)ceil(box[d] / h);
      double dxmax = fmax(box[0] / p.grid[0], fmax(box[1] / p.grid[1], box[2] / p.grid[2]));
      p.support = (int)ceil(2 * hw * sd / dxmax);
      ms__spectral *s = NULL;
      char msg[MS_MSG_LEN];
      if (ms__spectral_create(&p, 2, rad, &s, msg) != MS_OK) continue;
      double e[4];
      grand_errors(s, 2, rad, box, Y, 0, e);
      double hwa = p.support * dxmax / (2 * sd);
      double m = fmax(fmax(e[0], e[1]), fmax(e[2], e[3]));
      if (erfc(hwa / sqrt(2.0)) > 1e-12) et = fmax(et, m / erfc(hwa / sqrt(2.0)));
      ms__spectral_destroy(s);
    }
    printf("calib.truncation half_width = %.2f  ratio = %.3g\n", hw, et);
    if (csv) fprintf(csv, "calib_trunc,%.4f,%.4g\n", hw, et);
    worst_tr = fmax(worst_tr, et);
  }
  printf("calib.C_res_needed = %.3g\ncalib.C_res_forces_needed = %.3g\ncalib.C_trunc_needed = %.3g\n",
         worst_res, worst_res_f, worst_tr);
}

/* ---- one suspension: n particles of radius 1 at volume fraction phi ---- */
/* Time per solve (after one warm-up solve): the fastest of reps (the
 * machine is shared; the minimum is the least disturbed), with the split of
 * that same solve (wall clock, the library's timers), and in t[4] the
 * fastest CPU time. */
static int time_solves(ms__spectral *s, ex_susp *u, int reps, double t[5], int *iters) {
  char msg[MS_MSG_LEN];
  if (ms__spectral_solve(s, u->Y, u->F, u->T, u->V, u->O, u->S, msg) != MS_OK) {
    printf("# solve failed: %s\n", msg);
    return 0;
  }
  t[0] = t[4] = INFINITY;
  for (int r = 0; r < reps; r++) {
    double a0, b0, c0, a1, b1, c1;
    ms__spectral_timings(s, &a0, &b0, &c0);
    memset(u->S, 0, 9 * u->n * sizeof(double)); /* cold CG start, every solve alike */
    double t0 = ex_now(), c0t = ex_cpu();
    if (ms__spectral_solve(s, u->Y, u->F, u->T, u->V, u->O, u->S, msg) != MS_OK) {
      printf("# solve failed: %s\n", msg);
      return 0;
    }
    double dt = ex_now() - t0;
    t[4] = fmin(t[4], ex_cpu() - c0t);
    ms__spectral_timings(s, &a1, &b1, &c1);
    if (dt < t[0]) {
      t[0] = dt;
      t[1] = a1 - a0;
      t[2] = b1 - b0;
      t[3] = c1 - c0;
    }
  }
  double res;
  ms__spectral_stats(s, iters, &res);
  return 1;
}

/* ---- rule ---- */
static void rule(int quick) {
  static const char *lname[4] = {"", "forces", "torques", "full"};
  /* holds the radius-1.6 particle's support down to grid_tol 1e-10 */
  const double box[3] = {12.5, 12.5, 12.5};
  int ncfg = quick ? 2 : 6;
  ex_susp u;
  if (!ex_susp_make(&u, quick ? 200 : 1000, 0.1, 7)) exit(2);
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_TORQUES; lev++) {
    for (int e10 = 2; e10 <= 10; e10 += quick ? 4 : 1) {
      double tol = pow(10.0, -e10);
      double worst = 0;
      for (int c = 0; c < ncfg; c++) {
        size_t n = c % 2 ? 3 : 2;
        double rad[3] = {1.0, c % 3 == 2 ? 1.6 : 1.0, 0.85}, Y[9];
        unsigned long long rs = 3000 + (unsigned long long)c;
        ex_random_config(&rs, n, rad, box, Y);
        ms_fluid_params p = ex_periodic_params((ms_fcm_level)lev, box, tol);
        ms__spectral *s = NULL;
        char msg[MS_MSG_LEN];
        if (ms__spectral_create(&p, n, rad, &s, msg) != MS_OK) {
          printf("# rule: %s\n", msg);
          continue;
        }
        double e[4];
        grand_errors(s, n, rad, box, Y, lev == MS_FCM_FORCES, e);
        worst = fmax(worst, fmax(fmax(e[0], e[1]), fmax(e[2], e[3])));
        ms__spectral_destroy(s);
      }
      /* cost: one solve of the suspension at this tolerance */
      ms_fluid_params p = ex_periodic_params((ms_fcm_level)lev, u.box, tol);
      ms__spectral *s = NULL;
      char msg[MS_MSG_LEN];
      if (ms__spectral_create(&p, u.n, u.rad, &s, msg) != MS_OK) {
        printf("# rule: %s\n", msg);
        continue;
      }
      int g[3], sup, it;
      double sdx, t[5];
      ms__spectral_grid(s, g, &sup, &sdx);
      if (!time_solves(s, &u, quick ? 1 : 5, t, &it)) exit(3);
      printf("rule.%s tol = %.0e sigma_dx = %.3f support = %d grid = %d err = %.3g "
             "err_over_tol = %.3g t_solve_n%zu = %.4g cpu_solve = %.4g\n",
             lname[lev], tol, sdx, sup, g[0], worst, worst / tol, u.n, t[0], t[4]);
      if (csv)
        fprintf(csv, "rule,%s,%.0e,%.4f,%d,%d,%.4g,%.4g,%zu,%.5g,%.5g,%.5g,%.5g,%.5g\n", lname[lev],
                tol, sdx, sup, g[0], worst, worst / tol, u.n, t[0], t[1], t[2], t[3], t[4]);
      ms__spectral_destroy(s);
    }
  }
  ex_susp_free(&u);
}

/* ---- closed ---- */
static void closed_form(int quick) {
  const double r[3] = {2.4, 1.1, -0.9}, rad[2] = {1, 1};
  double d = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  double sd = ms__sigma_delta(1), s2 = 2 * sd * sd, s = sqrt(s2);
  double E = erf(d / (sqrt(2.0) * s)), G = exp(-d * d / (2 * s2)), q = sqrt(2 / M_PI);
  double A = ((1 + s2 / (d * d)) * E - q * (s / d) * G) / (8 * M_PI * d);
  double B = ((1 - 3 * s2 / (d * d)) * E + 3 * q * (s / d) * G) / (8 * M_PI * d);
  double prev = 0;
  for (double L = 12; L <= (quick ? 24 : 96); L *= 2) {
    double box[3] = {L, L, L};
    ms_fluid_params p = ex_periodic_params(MS_FCM_FORCES, box, 1e-8);
    ms__spectral *sp = NULL;
    char msg[MS_MSG_LEN];
    if (ms__spectral_create(&p, 2, rad, &sp, msg) != MS_OK) {
      printf("# closed: %s\n", msg);
      return;
    }
    double Y[6] = {0.37, 0.52, 0.11, 0.37 + r[0], 0.52 + r[1], 0.11 + r[2]}, worst = 0;
    for (int c = 0; c < 3; c++) {
      double F[6] = {0}, V[6], O[6];
      F[3 + c] = 1;
      ms__spectral_solve(sp, Y, F, NULL, V, O, NULL, NULL);
      for (int k = 0; k < 3; k++) {
        double want = (k == c ? A - 2.8372974794806 / (6 * M_PI * L) : 0) + B * r[k] * r[c] / (d * d);
        worst = fmax(worst, fabs(V[k] - want));
      }
    }
    double rel = worst * 6 * M_PI;
    printf("closed.L = %g  pair_error_over_self = %.3g  ratio_to_previous = %.3g  (r^2 a/L^3 = %.3g)\n", L,
           rel, prev > 0 ? rel / prev : 0, d * d / (L * L * L));
    if (csv) fprintf(csv, "closed,%g,%.4g\n", L, rel);
    prev = rel;
    ms__spectral_destroy(sp);
  }
}

/* ---- scale ---- */
static void scale(size_t nmax, unsigned flags) {
  for (size_t n = 100; n <= nmax; n *= 10) {
    for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
      if (lev == MS_FCM_FULL && n > 10000) continue; /* ~50 passes per solve */
      ex_susp u;
      if (!ex_susp_make(&u, n, 0.1, 11 + n)) {
        printf("# scale: out of memory at n = %zu\n", n);
        return;
      }
      ms_fluid_params p = ex_periodic_params((ms_fcm_level)lev, u.box, 1e-4);
      ms__spectral *s = NULL;
      ms__spectral_opts o;
      ms__spectral_opts_default(&o);
      o.fftw_flags = flags;
      char msg[MS_MSG_LEN];
      double tc = ex_now();
      ms_status st = ms__spectral_create_ex(&p, n, u.rad, &o, &s, msg);
      tc = ex_now() - tc;
      if (st != MS_OK) {
        printf("# scale: n = %zu: %s\n", n, msg);
        ex_susp_free(&u);
        return;
      }
      int g[3], sup, it = 0;
      double sdx, t[5];
      ms__spectral_grid(s, g, &sup, &sdx);
      double mb = 3.0 * g[0] * g[1] * 2.0 * (g[2] / 2 + 1) * 8 / 1e6;
      int reps = n <= 1000 ? 5 : n <= 10000 && lev < MS_FCM_FULL ? 3 : 1;
      if (!time_solves(s, &u, reps, t, &it)) exit(3);
      printf("scale.level = %d n = %zu L = %.1f grid = %d support = %d grid_MB = %.0f create_s = %.3g "
             "t_solve = %.4g t_spread = %.4g t_fft = %.4g t_interp = %.4g cg_iters = %d\n",
             lev, n, u.box[0], g[0], sup, mb, tc, t[0], t[1], t[2], t[3], it);
      if (csv)
        fprintf(csv, "scale,%d,%zu,%d,%d,%.0f,%.5g,%.5g,%.5g,%.5g,%d\n", lev, n, g[0], sup, mb, t[0],
                t[1], t[2], t[3], it);
      fflush(stdout);
      ms__spectral_destroy(s);
      ex_susp_free(&u);
    }
  }
}

/* ---- cross: unbounded pair sums against the periodic grid ---- */
static void cross(size_t nmax) {
  for (size_t n = 100; n <= nmax && n <= 8000; n *= 2) {
    for (int lev = MS_FCM_FORCES; lev <= MS_FCM_TORQUES; lev++) {
      ex_susp u;
      if (!ex_susp_make(&u, n, 0.1, 11 + n)) return;
      double t[2] = {0, 0};
      for (int b = 0; b < 2; b++) {
        ms_fluid_params p;
        ms_fluid_params_default(&p);
        p.level = (ms_fcm_level)lev;
        if (b) {
          p.backend = MS_FLUID_PERIODIC;
          for (int d = 0; d < 3; d++) p.box[d] = u.box[d];
        }
        ms_fluid *f = NULL;
        if (ms_fluid_create(&p, n, u.rad, &f) != MS_OK) {
          printf("# cross: create failed at n = %zu\n", n);
          ex_susp_free(&u);
          return;
        }
        int reps = n <= 1000 ? 5 : 2;
        if (ms_fluid_solve(f, u.Y, u.F, u.T, u.V, u.O) != MS_OK) exit(3); /* warm-up */
        t[b] = INFINITY;
        for (int r = 0; r < reps; r++) {
          double t0 = ex_now();
          if (ms_fluid_solve(f, u.Y, u.F, u.T, u.V, u.O) != MS_OK) exit(3);
          t[b] = fmin(t[b], ex_now() - t0);
        }
        ms_fluid_destroy(f);
      }
      printf("cross.level = %d n = %zu t_unbounded = %.4g t_periodic = %.4g\n", lev, n, t[0], t[1]);
      if (csv) fprintf(csv, "cross,%d,%zu,%.5g,%.5g\n", lev, n, t[0], t[1]);
      fflush(stdout);
      ex_susp_free(&u);
    }
  }
}

int main(int argc, char **argv) {
  ex_default_threads();
  int quick = 0, measure = 0, nmax_arg = 100000, section = -1;
  const char *path = NULL;
  static const ex_choice sections[] = {{"calib", 0}, {"rule", 1}, {"closed", 2}, {"scale", 3},
                                       {"cross", 4}, {NULL, 0}};
  const ex_opt opts[] = {
      {"quick", EX_FLAG, &quick, .help = "fewer cases, N up to 1000"},
      {"nmax", EX_INT, &nmax_arg, .arg = "N", .help = "largest suspension of scale and cross",
       .min = 1, .max = 1000000, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"measure", EX_FLAG, &measure, .help = "FFTW_MEASURE plans (default FFTW_ESTIMATE)"},
      {"only", EX_CHOICE, &section, .choices = sections, .help = "run one section",
       .deflt = "all"},
      {"out.csv", EX_STRING, &path, .positional = 1, .help = "rows for the chart"},
      EX_OPT_END};
  const ex_cli cli = {"bench_spectral",
                      "Benchmark and calibration of the periodic spectral FCM backend.", opts,
                      NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  size_t nmax = (size_t)nmax_arg;
  unsigned flags = measure ? FFTW_MEASURE : FFTW_ESTIMATE;
  if (quick && nmax > 1000) nmax = 1000;
  if (path) {
    csv = fopen(path, "w");
    if (!csv) {
      fprintf(stderr, "%s: cannot write %s\n", argv[0], path);
      return 1;
    }
    fprintf(csv, "# section,fields (see examples/bench_spectral.c)\n");
  }
  printf("bench_spectral quick = %d nmax = %zu fftw = %s\n", quick, nmax,
         flags == FFTW_ESTIMATE ? "estimate" : "measure");
  if (section < 0 || section == 0) calibrate(quick);
  if (section < 0 || section == 1) rule(quick);
  if (section < 0 || section == 2) closed_form(quick);
  if (section < 0 || section == 3) scale(nmax, flags);
  if (section < 0 || section == 4) cross(nmax);
  if (csv) fclose(csv);
  return 0;
}
