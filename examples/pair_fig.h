/* What the two-swimmer figure programs share: the command line, the
 * isolated swimmer's report, the sweep with its CSV, the plot, and the whole
 * of a snapshot program (Figs. 3 and 6). */
#ifndef EXAMPLES_PAIR_FIG_H
#define EXAMPLES_PAIR_FIG_H

#include "pair_sweep.h"
#include "plot.h"

#include <stdio.h>

typedef struct pair_cli {
  pair_config cfg;
  pair_point proto;
  double sep[64];
  size_t n_sep;        /* 0: the defaults */
  const char *out_dir; /* [docs/figures] */
  const char *gp;      /* gnuplot script; NULL: the figure's own in docs/figures */
  int jobs;            /* [2] */
  int snapshots;       /* snapshot programs: states over the period [8] */
  const char *trajectory; /* snapshot programs: the states as a trajectory file, or NULL */
  int trace;           /* --trace: per-period lines on stderr */
  int retry_failed, fresh, plot, quiet;
} pair_cli;

/* Parses the options common to the sweep programs (sweep = 1) or to the
 * snapshot programs (sweep = 0); `what` heads --help. Returns EX_CLI_RUN,
 * EX_CLI_DONE (help printed) or EX_CLI_BAD (message printed). */
int pair_cli_parse(int argc, char **argv, const char *prog, const char *what, int sweep,
                   pair_cli *o);

/* Writes the sweep items of one layout, field and coupling into out: one per
 * separation of --sep, or of pair_default_separations() without it. At most
 * max items; returns their number. */
size_t pair_cli_items(const pair_cli *o, pair_layout layout, ms_field_kind field, int coupling,
                      pair_item *out, size_t max);

/* A figure program's isolated swimmer: runs it and prints its key = value
 * lines (U_inf, the period means, the predictions' coefficients) with the
 * field's name as prefix. */
ms_status pair_fig_isolated(const pair_cli *o, ms_field_kind field, pair_isolated *iso);

/* A figure program's sweep: csv = <out-dir>/<name>.csv (emptied first with
 * --fresh), runs it and loads the results into *values and *status
 * (allocated, the caller frees). Returns 0, or 1 (failure), 130 (interrupted). */
int pair_fig_sweep(const pair_cli *o, const pair_isolated *iso_planar,
                   const pair_isolated *iso_rotating, const pair_item *items, size_t n,
                   const char *name, char *csv, size_t csvlen, double **values, int **status,
                   ex_sweep_summary *sum);

/* pair_sweep_load() with the command line's configuration. */
int pair_load(const pair_cli *o, const pair_item *items, size_t n, const char *csv, double *values,
              int *status);

/* The whole of a snapshot program (Figs. 3 and 6): one pair at --sep
 * (default_sep), pre-run, then --snapshots states over one field period into
 * <out-dir>/<name>.csv, key = value lines on stdout, and the plot. */
int pair_snapshot_main(int argc, char **argv, const char *prog, const char *name, const char *what,
                       pair_layout layout, ms_field_kind field, double default_sep);

/* The gnuplot script of a figure: --gp, else docs/figures/<name>.gp. */
const char *pair_fig_script(const pair_cli *o, const char *name, char *buf, size_t len);

/* Plots a figure: its script (pair_fig_script) with csv and outdir set and
 * the variables in more (may be NULL). Returns 0 on success. */
int pair_fig_plot(const pair_cli *o, const char *prog, const char *name, const char *csv,
                  const ex_plot_var *more);

#endif
