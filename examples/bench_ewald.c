/* Benchmark of the periodic Ewald split (lib/fcm_ewald.c,
 * docs/fcm_periodic.md section 8) against the spectral grid
 * (lib/fcm_spectral.c), the two alternated solve by solve in one run.
 *
 *   bench_ewald [--quick] [--nmax N] [--level L] [--tol T] [--no-spectral-above N]
 *               [--only SECTION] [out.csv]
 *
 * Sections (key = value lines on stdout; rows of out.csv):
 *   scale   suspensions of radius-1 particles at volume fraction 0.1, n =
 *           1000, 10^4, 10^5 (up to --nmax): time per solve of each method
 *           (fastest of the alternated repetitions, wall and CPU), particle-
 *           solves per second (n / wall time), where the split's time goes
 *           (real-space pairs, spreading, transforms, averaging), the split
 *           chosen, and the memory of each (the spectral grid's three arrays;
 *           everything the split holds).
 *   dilute  1000 particles at volume fractions 0.1, 0.01 and 0.001: the
 *           split's memory and time per solve, and the spectral grid the
 *           rule would need (points and megabytes; built only while it
 *           stays below 2 GB).
 *   rule    grid_tol from 1e-2 to 1e-10, forces and torques levels: the worst
 *           grand-mobility entry error of each method over random pairs and
 *           triples (radii 0.85 to 1.6, box 12.5) against the exact lattice
 *           sums, in units of grid_tol (torques rows: every block, the
 *           split's full level for the stresslet ones), and the CPU time of
 *           one solve of a 1000-particle suspension; rows "rule" (spectral)
 *           and "ewald_rule" for docs/figures/spectral_error_cost.gp.
 * Threads: OMP_NUM_THREADS (one unless set). Links the static library
 * (internal entry points) and the tests' lattice sums (tests/support). */
#include "clock.h"
#include "fcm_ewald.h"
#include "fcm_spectral.h"
#include "lattice_sums.h"
#include "options.h"
#include "periodic_scenes.h"
#include "threads.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static FILE *csv = NULL;

/* The library's team size (its kernels and FFTW plans follow OpenMP's). */
static int threads(void) {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/* One solve of either method (the other NULL), from a cold stresslet
 * start; wall and CPU seconds added to w and c. */
static int solve_once(ms__spectral *s, ms__ewald *e, ex_susp *u, double *w, double *c) {
  char msg[MS_MSG_LEN];
  memset(u->S, 0, 9 * u->n * sizeof(double));
  double t0 = ex_now(), c0 = ex_cpu();
  ms_status st = s ? ms__spectral_solve(s, u->Y, u->F, u->T, u->V, u->O, u->S, msg)
                   : ms__ewald_solve(e, u->Y, u->F, u->T, u->V, u->O, u->S, msg);
  *w = ex_now() - t0;
  *c = ex_cpu() - c0;
  if (st != MS_OK) printf("# solve failed: %s\n", msg);
  return st == MS_OK;
}

static double spectral_mb(const int g[3]) {
  return 3.0 * g[0] * g[1] * 2.0 * (g[2] / 2 + 1) * 8 / 1e6;
}

/* ---- scale ---- */
static void scale(size_t nmax, ms_fcm_level lev, double tol, size_t spec_max) {
  for (size_t n = 1000; n <= nmax; n *= 10) {
    ex_susp u;
    if (!ex_susp_make(&u, n, 0.1, 11 + n)) {
      printf("# scale: out of memory at n = %zu\n", n);
      return;
    }
    ms_fluid_params p = ex_periodic_params(lev, u.box, tol);
    ms__spectral *s = NULL;
    ms__ewald *e = NULL;
    char msg[MS_MSG_LEN];
    double tcs = 0, tce = ex_now();
    if (ms__ewald_create(&p, n, u.rad, NULL, &e, msg) != MS_OK) {
      printf("# scale: n = %zu: %s\n", n, msg);
      ex_susp_free(&u);
      return;
    }
    tce = ex_now() - tce;
    int g[3] = {0, 0, 0}, sup = 0;
    if (n <= spec_max) {
      tcs = ex_now();
      if (ms__spectral_create(&p, n, u.rad, &s, msg) != MS_OK) printf("# scale: %s\n", msg);
      tcs = ex_now() - tcs;
      double sdx;
      if (s) ms__spectral_grid(s, g, &sup, &sdx);
    }
    /* one warm-up solve each (first touch of the pages), then alternated */
    double w, c, ws = INFINITY, cs = INFINITY, we = INFINITY, ce = INFINITY;
    if ((s && !solve_once(s, NULL, &u, &w, &c)) || !solve_once(NULL, e, &u, &w, &c)) exit(3);
    double r0, sp0, f0, i0, r1, sp1, f1, i1, br[4] = {0, 0, 0, 0};
    int reps = n <= 10000 ? 5 : 3;
    for (int r = 0; r < reps; r++) {
      if (s) {
        if (!solve_once(s, NULL, &u, &w, &c)) exit(3);
        ws = fmin(ws, w);
        cs = fmin(cs, c);
      }
      ms__ewald_timings(e, &r0, &sp0, &f0, &i0);
      if (!solve_once(NULL, e, &u, &w, &c)) exit(3);
      ms__ewald_timings(e, &r1, &sp1, &f1, &i1);
      if (w < we) {
        br[0] = r1 - r0;
        br[1] = sp1 - sp0;
        br[2] = f1 - f0;
        br[3] = i1 - i0;
      }
      we = fmin(we, w);
      ce = fmin(ce, c);
    }
    const ms__ewald_split *sp = ms__ewald_get_split(e);
    double emb = (double)ms__ewald_bytes(e) / 1e6;
    printf("scale.level = %d n = %zu L = %.1f tol = %.0e threads = %d\n", (int)lev, n, u.box[0],
           tol, threads());
    if (s)
      printf("scale.spectral n = %zu grid = %d support = %d grid_MB = %.0f create_s = %.3g "
             "t_solve = %.4g cpu_solve = %.4g particle_solves_per_s = %.4g\n",
             n, g[0], sup, spectral_mb(g), tcs, ws, cs, (double)n / ws);
    printf("scale.ewald n = %zu grid = %d support = %d rc = %.3g c = %.3g pairs_per_particle = %.1f "
           "MB = %.0f create_s = %.3g t_solve = %.4g cpu_solve = %.4g particle_solves_per_s = "
           "%.4g t_real = %.3g t_spread = %.3g t_fft = %.3g t_interp = %.3g\n",
           n, sp->ng[0], sp->support, sp->rc, sp->c, (double)ms__ewald_pairs(e) / (double)n, emb,
           tce, we, ce, (double)n / we, br[0], br[1], br[2], br[3]);
    if (s)
      printf("scale.ratio n = %zu spectral_over_ewald_wall = %.3g spectral_over_ewald_cpu = %.3g "
             "memory_ratio = %.3g\n",
             n, ws / we, cs / ce, spectral_mb(g) / emb);
    if (csv)
      fprintf(csv, "scale,%d,%zu,%d,%.0f,%.5g,%.5g,%d,%.0f,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g\n", (int)lev,
              n, g[0], s ? spectral_mb(g) : 0.0, s ? ws : NAN, s ? cs : NAN, sp->ng[0], emb, we,
              ce, br[0], br[1], br[2], br[3]);
    fflush(stdout);
    ms__spectral_destroy(s);
    ms__ewald_destroy(e);
    ex_susp_free(&u);
  }
}

/* ---- dilute ---- */
static void dilute(size_t n, ms_fcm_level lev, double tol) {
  const double phis[3] = {0.1, 0.01, 0.001};
  for (int k = 0; k < 3; k++) {
    ex_susp u;
    if (!ex_susp_make(&u, n, phis[k], 5 + (unsigned long long)k)) exit(2);
    ms_fluid_params p = ex_periodic_params(lev, u.box, tol);
    ms__spectral_geom geo;
    char msg[MS_MSG_LEN];
    int have_geo = ms__spectral_choose(&p, n, u.rad, &geo, msg) == MS_OK;
    double smb = have_geo ? spectral_mb(geo.ng) : NAN;
    ms__ewald *e = NULL;
    if (ms__ewald_create(&p, n, u.rad, NULL, &e, msg) != MS_OK) {
      printf("# dilute: %s\n", msg);
      exit(3);
    }
    double w, c, we = INFINITY, ws = NAN;
    if (!solve_once(NULL, e, &u, &w, &c)) exit(3);
    for (int r = 0; r < 3; r++) {
      if (!solve_once(NULL, e, &u, &w, &c)) exit(3);
      we = fmin(we, w);
    }
    if (have_geo && smb < 2000) { /* the spectral solve too, while it fits */
      ms__spectral *s = NULL;
      if (ms__spectral_create(&p, n, u.rad, &s, msg) == MS_OK) {
        ws = INFINITY;
        for (int r = 0; r < 2; r++) {
          if (!solve_once(s, NULL, &u, &w, &c)) exit(3);
          ws = fmin(ws, w);
        }
        ms__spectral_destroy(s);
      }
    }
    const ms__ewald_split *sp = ms__ewald_get_split(e);
    double emb = (double)ms__ewald_bytes(e) / 1e6;
    printf("dilute.phi = %g n = %zu L = %.1f spectral_grid = %d spectral_MB = %.0f "
           "spectral_t_solve = %.4g ewald_grid = %d ewald_MB = %.1f ewald_t_solve = %.4g\n",
           phis[k], n, u.box[0], have_geo ? geo.ng[0] : 0, smb, ws, sp->ng[0], emb, we);
    if (csv)
      fprintf(csv, "dilute,%g,%zu,%.1f,%d,%.0f,%.5g,%d,%.1f,%.5g\n", phis[k], n, u.box[0],
              have_geo ? geo.ng[0] : 0, smb, ws, sp->ng[0], emb, we);
    fflush(stdout);
    ms__ewald_destroy(e);
    ex_susp_free(&u);
  }
}

/* ---- rule ---- */

static void unit_source(size_t j, int c, double F[9], double T[9], double S[27]) {
  memset(F, 0, 9 * sizeof(double));
  memset(T, 0, 9 * sizeof(double));
  memset(S, 0, 27 * sizeof(double));
  if (c < 3)
    F[3 * j + c] = 1;
  else if (c < 6)
    T[3 * j + c - 3] = 1;
  else
    sbasis(c - 6, S + 9 * j);
}

/* The lattice-sum columns of one configuration (n <= 3, 11 per particle). */
typedef struct cfg {
  size_t n;
  double rad[3], Y[9];
  double V[33][9], O[33][9], E[33][27];
} cfg;

/* Worst entry error of the columns against the lattice sums, each relative
 * to the self term of its block at the smaller radius (the units of
 * grid_tol, docs/fcm_periodic.md section 3): V and Omega from the first
 * ncol columns (3: F; 6: F and tau; 11: also S), and with_e the strains. */
static double cfg_error(const cfg *q, ms__spectral *s, ms__ewald *e, int ncol, int with_e) {
  double F[9], T[9], S[27], V[9], O[9], E[27], worst = 0;
  for (size_t j = 0; j < q->n; j++)
    for (int c = 0; c < ncol; c++) {
      size_t k = 11 * j + (size_t)c;
      unit_source(j, c, F, T, S);
      ms_status st = s ? ms__spectral_apply(s, q->Y, F, T, S, V, O, E, NULL)
                       : ms__ewald_apply(e, q->Y, F, T, S, V, O, E, NULL);
      if (st != MS_OK) exit(3);
      for (size_t i = 0; i < q->n; i++) {
        double a = fmin(q->rad[i], q->rad[j]);
        double st_ = 1 / (6 * M_PI * a), sc = 1 / (8 * M_PI * a * a), sr = sc / a;
        double ss = 3 / (20 * M_PI * a * a * a);
        for (int m = 0; m < 3; m++) {
          worst = fmax(worst, fabs(V[3 * i + m] - q->V[k][3 * i + m]) / (c < 3 ? st_ : sc));
          worst = fmax(worst, fabs(O[3 * i + m] - q->O[k][3 * i + m]) / (c < 3 ? sc : sr));
        }
        if (with_e)
          for (int m = 0; m < 9; m++)
            worst = fmax(worst, fabs(E[9 * i + m] - q->E[k][9 * i + m]) /
                                    (c < 3 ? sc : c < 6 ? sr : ss));
      }
    }
  return worst;
}

static void rule(int quick, size_t nsusp) {
  static const char *lname[3] = {"", "forces", "torques"};
  /* holds the radius-1.6 particle's spectral support down to 1e-10 */
  const double box[3] = {12.5, 12.5, 12.5};
  enum { NCFG = 6 };
  const int ncfg = quick ? 2 : NCFG;
  static cfg q[NCFG];
  for (int k = 0; k < ncfg; k++) { /* the references, once */
    q[k].n = k % 2 ? 3 : 2;
    q[k].rad[0] = 1.0;
    q[k].rad[1] = k % 3 == 2 ? 1.6 : 1.0;
    q[k].rad[2] = 0.85;
    unsigned long long rs = 3000 + (unsigned long long)k;
    ex_random_config(&rs, q[k].n, q[k].rad, box, q[k].Y);
    double F[9], T[9], S[27];
    for (size_t j = 0; j < q[k].n; j++)
      for (int c = 0; c < 11; c++) {
        unit_source(j, c, F, T, S);
        size_t m = 11 * j + (size_t)c;
        if (!lattice_apply(q[k].n, q[k].rad, box, 1.0, q[k].Y, F, T, S, q[k].V[m], q[k].O[m],
                           q[k].E[m]))
          exit(2);
      }
  }
  ex_susp u;
  if (!ex_susp_make(&u, nsusp, 0.1, 7)) exit(2);
  static char erows[8192]; /* 18 rows of under 120 characters */
  erows[0] = 0;
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_TORQUES; lev++) {
    for (int e10 = 2; e10 <= 10; e10 += quick ? 4 : 1) {
      double tol = pow(10.0, -e10), err[2] = {0, 0};
      char msg[MS_MSG_LEN];
      for (int k = 0; k < ncfg; k++) {
        ms_fluid_params p = ex_periodic_params((ms_fcm_level)lev, box, tol);
        ms__spectral *s = NULL;
        ms__ewald *e = NULL;
        if (ms__spectral_create(&p, q[k].n, q[k].rad, &s, msg) != MS_OK ||
            ms__ewald_create(&p, q[k].n, q[k].rad, NULL, &e, msg) != MS_OK) {
          printf("# rule: %s\n", msg);
          exit(3);
        }
        /* the spectral grid of the torques level is the full level's and
         * gives every block; the split chooses per level and gives the
         * level's blocks: its torques row is the worse of the torques
         * level's blocks and every block of its full level */
        const int fo = lev == MS_FCM_FORCES;
        err[0] = fmax(err[0], cfg_error(&q[k], s, NULL, fo ? 3 : 11, !fo));
        err[1] = fmax(err[1], cfg_error(&q[k], NULL, e, fo ? 3 : 6, 0));
        ms__spectral_destroy(s);
        ms__ewald_destroy(e);
        if (!fo) {
          p.level = MS_FCM_FULL;
          if (ms__ewald_create(&p, q[k].n, q[k].rad, NULL, &e, msg) != MS_OK) {
            printf("# rule: %s\n", msg);
            exit(3);
          }
          err[1] = fmax(err[1], cfg_error(&q[k], NULL, e, 11, 1));
          ms__ewald_destroy(e);
        }
      }
      /* cost: the suspension's solve by each, alternated */
      ms_fluid_params p = ex_periodic_params((ms_fcm_level)lev, u.box, tol);
      ms__spectral *s = NULL;
      ms__ewald *e = NULL;
      if (ms__spectral_create(&p, u.n, u.rad, &s, msg) != MS_OK ||
          ms__ewald_create(&p, u.n, u.rad, NULL, &e, msg) != MS_OK) {
        printf("# rule: %s\n", msg);
        exit(3);
      }
      double w, c, ws = INFINITY, cs = INFINITY, we = INFINITY, ce = INFINITY;
      if (!solve_once(s, NULL, &u, &w, &c) || !solve_once(NULL, e, &u, &w, &c)) exit(3);
      for (int r = 0; r < (quick ? 1 : 5); r++) {
        if (!solve_once(s, NULL, &u, &w, &c)) exit(3);
        ws = fmin(ws, w);
        cs = fmin(cs, c);
        if (!solve_once(NULL, e, &u, &w, &c)) exit(3);
        we = fmin(we, w);
        ce = fmin(ce, c);
      }
      int g[3], sup;
      double sdx;
      ms__spectral_grid(s, g, &sup, &sdx);
      const ms__ewald_split *sp = ms__ewald_get_split(e);
      printf("rule.%s tol = %.0e spectral_grid = %d spectral_err_over_tol = %.3g "
             "spectral_cpu_solve = %.4g ewald_grid = %d ewald_rc = %.3g ewald_err_over_tol = %.3g "
             "ewald_cpu_solve = %.4g\n",
             lname[lev], tol, g[0], err[0] / tol, cs, sp->ng[0], sp->rc, err[1] / tol, ce);
      /* the columns of bench_spectral's rule rows (spectral_error_cost.gp):
       * col 4 sigma_X/dx (spectral) or r_c (split), col 14 the CPU time */
      if (csv) { /* the split's rows after all the spectral ones: one line per series */
        fprintf(csv, "rule,%s,%.0e,%.4f,%d,%d,%.4g,%.4g,%zu,%.5g,,,,%.5g\n", lname[lev], tol, sdx,
                sup, g[0], err[0], err[0] / tol, u.n, ws, cs);
        size_t used = strlen(erows);
        snprintf(erows + used, sizeof erows - used,
                 "ewald_rule,%s,%.0e,%.4f,%d,%d,%.4g,%.4g,%zu,%.5g,,,,%.5g\n", lname[lev], tol, sp->rc,
                 sp->support, sp->ng[0], err[1], err[1] / tol, u.n, we, ce);
      }
      fflush(stdout);
      ms__spectral_destroy(s);
      ms__ewald_destroy(e);
    }
  }
  if (csv) fputs(erows, csv);
  ex_susp_free(&u);
}

int main(int argc, char **argv) {
  ex_default_threads();
  int quick = 0, nmax_arg = 100000, spec_max_arg = 100000, section = -1, level = MS_FCM_TORQUES;
  double tol = 1e-4;
  const char *path = NULL;
  static const ex_choice sections[] = {{"scale", 0}, {"dilute", 1}, {"rule", 2}, {NULL, 0}};
  static const ex_choice levels[] = {
      {"forces", MS_FCM_FORCES}, {"torques", MS_FCM_TORQUES}, {"full", MS_FCM_FULL}, {NULL, 0}};
  const ex_opt opts[] = {
      {"quick", EX_FLAG, &quick, .help = "fewer cases; n up to 10^4"},
      {"nmax", EX_INT, &nmax_arg, .arg = "N", .help = "largest suspension of scale", .min = 1000,
       .max = 1000000, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"no-spectral-above", EX_INT, &spec_max_arg, .arg = "N",
       .help = "scale: run the spectral grid only up to this many particles", .min = 0,
       .max = 1000000, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"level", EX_CHOICE, &level, .choices = levels, .help = "scale and dilute: FCM level",
       .deflt = "torques"},
      {"tol", EX_DOUBLE, &tol, .help = "scale and dilute: grid_tol", .min = 1e-12, .max = 0.1,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"only", EX_CHOICE, &section, .choices = sections, .help = "run one section",
       .deflt = "all"},
      {"out.csv", EX_STRING, &path, .positional = 1, .help = "rows for the charts"},
      EX_OPT_END};
  const ex_cli cli = {"bench_ewald",
                      "The periodic Ewald split against the spectral grid, alternated.", opts,
                      NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  size_t nmax = (size_t)nmax_arg;
  if (quick && nmax > 10000) nmax = 10000;
  if (path) {
    csv = fopen(path, "w");
    if (!csv) {
      fprintf(stderr, "%s: cannot write %s\n", argv[0], path);
      return 1;
    }
    fprintf(csv, "# section,fields (see examples/bench_ewald.c)\n");
  }
  printf("bench_ewald quick = %d nmax = %zu threads = %d\n", quick, nmax, threads());
  if (section < 0 || section == 0)
    scale(nmax, (ms_fcm_level)level, tol, (size_t)spec_max_arg);
  if (section < 0 || section == 1) dilute(quick ? 200 : 1000, (ms_fcm_level)level, tol);
  if (section < 0 || section == 2) rule(quick, quick ? 200 : 1000);
  if (csv) fclose(csv);
  return 0;
}
