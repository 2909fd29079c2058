/* What the two-swimmer figure programs share; see pair_fig.h. */
#include "pair_fig.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int pair_cli_parse(int argc, char **argv, const char *prog, const char *what, int sweep,
                   pair_cli *o) {
  pair_config_default(&o->cfg);
  pair_point_default(&o->proto);
  o->n_sep = 0;
  o->out_dir = "docs/figures";
  o->gp = NULL;
  o->jobs = 2;
  o->retry_failed = o->fresh = o->quiet = 0;
  o->plot = 1;
  o->snapshots = 8;
  o->trajectory = NULL;
  o->trace = 0;
  static const ex_choice starts[] = {{"straight", 1}, {"warm", 0}, {NULL, 0}};
  int level = o->cfg.swimmer.level, no_plot = 0;
  const ex_opt common[] = {
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM multipoles"},
      {"tol", EX_DOUBLE, &o->cfg.swimmer.tol, .help = "adaptive step tolerance", .min = 0,
       .max = 1e-2, .bounds = EX_GT_MIN | EX_LT_MAX},
      {"pre", EX_INT, &o->proto.pre_periods, .help = "field periods before the window", .min = 0,
       .max = 100, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"window", EX_INT, &o->proto.window,
       .help = "window, in periods of the relative motion, even", .min = 2, .max = 100,
       .bounds = EX_GE_MIN | EX_LE_MAX, .multiple_of = 2},
      {"start", EX_CHOICE, &o->proto.straight, .choices = starts,
       .help = "start straight at t = 0, or both on the isolated\n"
               "swimmer's periodic orbit"},
      {"out-dir", EX_STRING, &o->out_dir, .arg = "DIR", .help = "where CSVs and PNGs go"},
      {"gp", EX_STRING, &o->gp, .help = "gnuplot script", .deflt = "docs/figures/<figure>.gp"},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not run gnuplot"},
      {"quiet", EX_FLAG, &o->quiet, .help = "no progress on stderr"},
      {"trace", EX_FLAG, &o->trace, .help = "one line per field period on stderr"}};
  const ex_opt for_sweep[] = {
      {"sep", EX_DOUBLES, o->sep, .count = &o->n_sep, .max_count = sizeof o->sep / sizeof o->sep[0],
       .distinct = 1, .sorted = 1, /* each curve's points in order in the CSV */
       .help = "initial separations", .deflt = "the defaults, near contact to ~5 L", EX_POSITIVE},
      {"jobs", EX_INT, &o->jobs, .help = "worker processes", .min = 1, .max = 64,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"retry-failed", EX_FLAG, &o->retry_failed, .help = "run again points recorded as failed"},
      {"fresh", EX_FLAG, &o->fresh, .help = "discard earlier results first"}};
  const ex_opt for_snapshots[] = {
      {"sep", EX_DOUBLES, o->sep, .count = &o->n_sep, .max_count = 1, .arg = "X",
       .help = "initial separation", .deflt = "the figure's", EX_POSITIVE},
      {"snapshots", EX_INT, &o->snapshots, .help = "states over the period", .min = 1, .max = 64,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"trajectory", EX_STRING, &o->trajectory, .arg = "FILE",
       .help = "the same states as a trajectory: FILE.xyz extended XYZ,\n"
               "FILE.pvd ParaView, no ending both (docs/trajectory.md)"}};
  enum { N_COMMON = sizeof common / sizeof common[0] };
  ex_opt opts[N_COMMON + 5];
  memcpy(opts, common, sizeof common);
  size_t n_extra = sweep ? sizeof for_sweep / sizeof for_sweep[0]
                         : sizeof for_snapshots / sizeof for_snapshots[0];
  memcpy(opts + N_COMMON, sweep ? for_sweep : for_snapshots, n_extra * sizeof(ex_opt));
  opts[N_COMMON + n_extra] = (ex_opt)EX_OPT_END;
  const ex_cli cli = {
      prog, what, opts,
      sweep ? "Interrupted sweeps resume when run again with the same --out-dir. Points are\n"
              "keyed by layout, field, coupling, level, tol and separation: use another\n"
              "--out-dir when changing --pre, --window or --start."
            : NULL};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return r;
  o->cfg.swimmer.level = (ms_fcm_level)level;
  o->plot = !no_plot;
  if (o->trace) o->proto.trace = stderr;
  if (o->proto.straight && o->proto.pre_periods < 1)
    return ex_cli_error(&cli,
                        "--start=straight needs --pre >= 1 (the straight start's "
                        "transient)");
  return EX_CLI_RUN;
}

ms_status pair_fig_isolated(const pair_cli *o, ms_field_kind field, pair_isolated *iso) {
  const char *f = pair_field_name(field);
  if (!o->quiet) fprintf(stderr, "pair: isolated %s swimmer (U_inf and <G^T>)\n", f);
  ms_status st = pair_isolated_run(&o->cfg, field, iso);
  if (st != MS_OK) {
    fprintf(stderr, "pair: isolated %s swimmer failed: %s\n", f, ms_strerror(st));
    return st;
  }
  const double L = iso->L;
  printf("%s_level = %s\n%s_tol = %.3g\n", f, ex_level_name(o->cfg.swimmer.level), f,
         o->cfg.swimmer.tol);
  printf("%s_U_inf = %.7f\n%s_U_inf_converge_run = %.7f\n%s_periods_to_converge = %d\n", f,
         iso->U_inf, f, iso->U_conv, f, iso->periods);
  printf("%s_mean_GS11 = %.6e\n%s_mean_GS22 = %.6e\n%s_mean_GS33 = %.6e\n%s_mean_GA23 = %.6e\n", f,
         iso->GS[0], f, iso->GS[4], f, iso->GS[8], f, iso->GA[5]);
  /* the far-field laws as C (L/s)^2 with s the separation */
  printf("%s_pred_repulsion_at_L = %.6e\n", f, pair_pred_repulsion(iso, L));
  printf("%s_pred_precession_at_L = %.6e\n", f, pair_pred_precession(iso, L));
  printf("%s_pred_difference_at_L = %.6e\n", f, pair_pred_difference(iso, L));
  printf("%s_isolated_wall_s = %.1f\n", f, iso->wall_s);
  return MS_OK;
}

int pair_fig_sweep(const pair_cli *o, const pair_isolated *iso_planar,
                   const pair_isolated *iso_rotating, const pair_item *items, size_t n,
                   const char *name, char *csv, size_t csvlen, double **values, int **status,
                   ex_sweep_summary *sum) {
  *values = NULL;
  *status = NULL;
  if ((size_t)snprintf(csv, csvlen, "%s/%s.csv", o->out_dir, name) >= csvlen) {
    fprintf(stderr, "pair: --out-dir too long\n");
    return 1;
  }
  if (o->fresh) {
    char part[4200];
    snprintf(part, sizeof part, "%s.part", csv);
    unlink(csv);
    unlink(part);
  }
  pair_sweep s = {.cfg = &o->cfg,
                  .iso = {iso_planar, iso_rotating},
                  .items = items,
                  .n_items = n,
                  .proto = o->proto,
                  .csv_path = csv,
                  .jobs = o->jobs,
                  .retry_failed = o->retry_failed,
                  .quiet = o->quiet};
  *values = malloc(n * PV_N * sizeof(double));
  *status = malloc(n * sizeof(int));
  if (!*values || !*status) {
    fprintf(stderr, "pair: out of memory\n");
    return 1;
  }
  int rc = pair_sweep_run(&s, *values, *status, sum);
  if (rc == EX_SWEEP_INTERRUPTED) return 130;
  return rc == EX_SWEEP_DONE ? 0 : 1;
}

const char *pair_fig_script(const pair_cli *o, const char *name, char *buf, size_t len) {
  if (o->gp) return o->gp;
  snprintf(buf, len, "docs/figures/%s.gp", name);
  return buf;
}

int pair_load(const pair_cli *o, const pair_item *items, size_t n, const char *csv, double *values,
              int *status) {
  return pair_sweep_load(&o->cfg, items, n, csv, values, status);
}

int pair_fig_plot(const pair_cli *o, const char *prog, const char *name, const char *csv,
                  const ex_plot_var *more) {
  char gp[4200];
  ex_plot_var vars[8] = {{"csv", csv, 0}, {"outdir", o->out_dir, 0}};
  for (size_t k = 2; more && more->name && k + 1 < sizeof vars / sizeof vars[0]; k++)
    vars[k] = *more++;
  return ex_plot(prog, pair_fig_script(o, name, gp, sizeof gp), vars);
}

int pair_snapshot_main(int argc, char **argv, const char *prog, const char *name, const char *what,
                       pair_layout layout, ms_field_kind field, double default_sep) {
  pair_cli o;
  int pr = pair_cli_parse(argc, argv, prog, what, 0, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  double w0 = ex_now();
  pair_isolated iso;
  if (pair_fig_isolated(&o, field, &iso) != MS_OK) return 1;
  pair_point p = o.proto;
  p.layout = layout;
  p.coupling = 1;
  p.sep0 = o.n_sep ? o.sep[0] : default_sep;
  char csv[4096], tmp[4200];
  if ((size_t)snprintf(csv, sizeof csv, "%s/%s.csv", o.out_dir, name) >= sizeof csv) {
    fprintf(stderr, "%s: --out-dir too long\n", prog);
    pair_isolated_free(&iso);
    return 2;
  }
  /* written to a temporary file renamed at the end, so a failed run keeps the old CSV */
  snprintf(tmp, sizeof tmp, "%s.tmp", csv);
  FILE *f = fopen(tmp, "w");
  if (!f) {
    fprintf(stderr, "%s: cannot write %s: %s\n", prog, tmp, strerror(errno));
    pair_isolated_free(&iso);
    return 1;
  }
  pair_result r;
  ms_status st = pair_snapshots(&o.cfg, &iso, &p, o.snapshots, f, o.trajectory, &r);
  int bad = fclose(f) != 0;
  if (st != MS_OK || bad || rename(tmp, csv) != 0) {
    fprintf(stderr, "%s: %s\n", prog, st != MS_OK ? ms_strerror(st) : "cannot write the CSV");
    remove(tmp);
    pair_isolated_free(&iso);
    return 1;
  }
  const double U = iso.U_inf;
  printf("layout = %s\nfield = %s\nsep0 = %g\npre_periods = %d\nstart = %s\nsnapshots = %d\n",
         pair_layout_name(layout), pair_field_name(field), p.sep0, p.pre_periods,
         p.straight ? "straight" : "warm", o.snapshots);
  printf("sep_start = %.4f\nsep_end = %.4f\nturn_rad = %.5f\n", r.sep_a, r.sep_b, r.turn);
  printf("U0_over_U_inf = %.5f\nU1_over_U_inf = %.5f\nU_par_over_U_inf = %.5f\n", r.U[0] / U,
         r.U[1] / U, r.U_par / U);
  if (layout == PAIR_SIDE) printf("U_perp_over_U_inf = %.5f\n", r.U_perp / U);
  printf("min_gap = %.4f\nmax_length_error = %.3g\nsteps = %llu\nrejected = %llu\ncsv = %s\n",
         r.min_gap, r.max_length_error, (unsigned long long)r.steps, (unsigned long long)r.rejected,
         csv);
  int ret = 0;
  if (o.plot) {
    char phase[64];
    /* the field's phase at the first snapshot: it is a whole number of
     * periods after t = 0 (straight) or after the isolated run's end */
    snprintf(phase, sizeof phase, "%.10g", iso.fp.phase);
    const ex_plot_var more[] = {{"phase0", phase, 1}, {NULL, NULL, 0}};
    if (pair_fig_plot(&o, prog, name, csv, more) != 0)
      ret = 1;
    else
      printf("png = %s/%s.png\n", o.out_dir, name);
  }
  if (o.trajectory) printf("trajectory = %s\n", o.trajectory);
  printf("wall_s = %.1f\n", ex_now() - w0);
  pair_isolated_free(&iso);
  return ret;
}

size_t pair_cli_items(const pair_cli *o, pair_layout layout, ms_field_kind field, int coupling,
                      pair_item *out, size_t max) {
  double sep[64];
  size_t n = o->n_sep ? o->n_sep : pair_default_separations(&o->cfg, layout, field, sep, 64);
  if (n > max) n = max;
  for (size_t i = 0; i < n; i++)
    out[i] = (pair_item){layout, field, coupling, o->n_sep ? o->sep[i] : sep[i]};
  return n;
}
