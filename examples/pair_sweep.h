/* Sweeps of two-swimmer runs (pair.h) over the separation, on worker
 * processes with a resumable journal (sweep.h): one CSV row per point, the
 * columns of pair_sweep_header. */
#ifndef EXAMPLES_PAIR_SWEEP_H
#define EXAMPLES_PAIR_SWEEP_H

#include "pair.h"
#include "sweep.h"

/* One point of a sweep. */
typedef struct pair_item {
  pair_layout layout;
  ms_field_kind field;
  int coupling;
  double sep0;
} pair_item;

/* Values per point, in CSV column order (pair_sweep_header). */
enum {
  PV_SEP_MID,
  PV_U0,
  PV_U1,
  PV_UPAR,
  PV_UAWAY0,
  PV_UAWAY1,
  PV_UPERP,
  PV_UTAN0,
  PV_UTAN1,
  PV_LATERAL,
  PV_U0_HALF,
  PV_U1_HALF,
  PV_UPAR_HALF,
  PV_UPERP_HALF,
  PV_U0_PRE,
  PV_U1_PRE,
  PV_UPAR_PRE,
  PV_UINF,
  PV_PRED_PAR,
  PV_PRED_PERP,
  PV_PRED_DIFF,
  PV_WINDOW_T,
  PV_TURN,
  PV_PHASE_MISS,
  PV_MIN_GAP,
  PV_SEP_A,
  PV_SEP_B,
  PV_STEPS,
  PV_REJECTED,
  PV_MAX_LEN_ERR,
  PV_WALL,
  PV_U0_HANN,
  PV_U1_HANN,
  PV_UPAR_HANN,
  PV_UPERP_HANN,
  PV_N
};

/* The CSV header of every pair sweep (key columns, PV_N values, status). */
extern const char pair_sweep_header[];

typedef struct pair_sweep {
  const pair_config *cfg;
  const pair_isolated *iso[2]; /* indexed by ms_field_kind: planar, rotating */
  const pair_item *items;
  size_t n_items;
  pair_point proto; /* pre_periods, window, straight; layout, coupling
                       and sep0 come from each item */
  const char *csv_path;
  int jobs, retry_failed, quiet;
} pair_sweep;

/* Runs the sweep on worker processes (resumable, sweep.h) and loads it:
 * values has n_items * PV_N doubles, status n_items ints (0 ok). Returns
 * EX_SWEEP_DONE or another ex_sweep_execute / load code (EX_SWEEP_ERROR for
 * a load failure); the summary may be NULL. */
int pair_sweep_run(const pair_sweep *s, double *values, int *status, ex_sweep_summary *sum);

/* Loads the points of items from a pair sweep's CSV (another figure's);
 * values n * PV_N, status n (0 ok, 1 failed, -1 missing). Returns 0, or -1
 * if the file cannot be read or has another header. */
int pair_sweep_load(const pair_config *cfg, const pair_item *items, size_t n, const char *csv,
                    double *values, int *status);

/* The default separations: side by side from sphere surfaces 0.5a apart
 * (h = 2R + 0.5) out to 7 L; one behind the other from the rear free end's
 * surface 1a behind the front sphere's (d = 2R + L + l + 1; 5a more in the
 * planar field, where the rear one closes in fast) out to 8 L; log-spaced at
 * large separation. Writes at most max values into out and returns their
 * number. */
size_t pair_default_separations(const pair_config *c, pair_layout layout, ms_field_kind field,
                                double *out, size_t max);

#endif
