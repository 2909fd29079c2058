/* Sweeps of two-swimmer runs over the separation; see pair_sweep.h. */
#include "pair_sweep.h"

#include <math.h>
#include <string.h>

const char pair_sweep_header[] =
    "layout,field,coupling,level,tol,sep0,"
    "sep_mid,U0,U1,U_par,U_r0,U_r1,U_perp,U_theta0,U_theta1,U_rel_x_or_yz,"
    "U0_half,U1_half,U_par_half,U_perp_half,U0_pre,U1_pre,U_par_pre,"
    "U_inf,pred_par,pred_perp,pred_diff,window_T,turn,phase_miss,min_gap,sep_a,sep_b,"
    "steps,rejected,max_length_error,wall_s,U0_hann,U1_hann,U_par_hann,U_perp_hann,status";

static void sweep_key(size_t i, char *buf, size_t len, void *user) {
  const pair_sweep *s = user;
  const pair_item *it = &s->items[i];
  snprintf(buf, len, "%s,%s,%s,%s,%.3g,%.6g", pair_layout_name(it->layout),
           pair_field_name(it->field), it->coupling ? "on" : "off",
           ex_level_name(s->cfg->swimmer.level), s->cfg->swimmer.tol, it->sep0);
}

static const char *sweep_status(int st) {
  return ms_status_name((ms_status)st);
}

static int sweep_point(size_t i, double *v, void *user) {
  const pair_sweep *s = user;
  const pair_item *it = &s->items[i];
  const pair_isolated *iso = s->iso[it->field == MS_FIELD_ROTATING ? 1 : 0];
  pair_point p = s->proto;
  p.layout = it->layout;
  p.coupling = it->coupling;
  p.sep0 = it->sep0;
  pair_result r;
  ms_status st = iso ? pair_run(s->cfg, iso, &p, &r) : MS_ERR_NULL;
  if (st != MS_OK && !iso) return (int)st;
  const double vals[PV_N] = {[PV_SEP_MID] = r.sep_mid,
                             [PV_U0] = r.U[0],
                             [PV_U1] = r.U[1],
                             [PV_UPAR] = r.U_par,
                             [PV_UAWAY0] = r.U_away[0],
                             [PV_UAWAY1] = r.U_away[1],
                             [PV_UPERP] = r.U_perp,
                             [PV_UTAN0] = r.U_tan[0],
                             [PV_UTAN1] = r.U_tan[1],
                             [PV_LATERAL] = r.lateral,
                             [PV_U0_HALF] = r.U_half[0],
                             [PV_U1_HALF] = r.U_half[1],
                             [PV_UPAR_HALF] = r.U_par_half,
                             [PV_UPERP_HALF] = r.U_perp_half,
                             [PV_U0_PRE] = r.U_pre[0],
                             [PV_U1_PRE] = r.U_pre[1],
                             [PV_UPAR_PRE] = r.U_par_pre,
                             [PV_UINF] = iso->U_inf,
                             [PV_PRED_PAR] = pair_pred_repulsion(iso, r.sep_mid),
                             [PV_PRED_PERP] = pair_pred_precession(iso, r.sep_mid),
                             [PV_PRED_DIFF] = pair_pred_difference(iso, r.sep_mid),
                             [PV_WINDOW_T] = r.window_T,
                             [PV_TURN] = r.turn,
                             [PV_PHASE_MISS] = r.phase_miss,
                             [PV_MIN_GAP] = r.min_gap,
                             [PV_SEP_A] = r.sep_a,
                             [PV_SEP_B] = r.sep_b,
                             [PV_STEPS] = (double)r.steps,
                             [PV_REJECTED] = (double)r.rejected,
                             [PV_MAX_LEN_ERR] = r.max_length_error,
                             [PV_WALL] = r.wall_s,
                             [PV_U0_HANN] = r.U_hann[0],
                             [PV_U1_HANN] = r.U_hann[1],
                             [PV_UPAR_HANN] = r.U_par_hann,
                             [PV_UPERP_HANN] = r.U_perp_hann};
  if (st == MS_OK) {
    memcpy(v, vals, sizeof vals);
  } else {
    /* a failed point keeps only its diagnostics */
    v[PV_MIN_GAP] = r.min_gap;
    v[PV_STEPS] = (double)r.steps;
    v[PV_REJECTED] = (double)r.rejected;
    v[PV_MAX_LEN_ERR] = r.max_length_error;
    v[PV_WALL] = r.wall_s;
    v[PV_UINF] = iso->U_inf;
  }
  return (int)st;
}

int pair_sweep_run(const pair_sweep *s, double *values, int *status, ex_sweep_summary *sum) {
  ex_sweep sw = {.n_points = s->n_items,
                 .n_values = PV_N,
                 .header = pair_sweep_header,
                 .csv_path = s->csv_path,
                 .key = sweep_key,
                 .run = sweep_point,
                 .status_name = sweep_status,
                 .user = (void *)s,
                 .jobs = s->jobs,
                 .retry_failed = s->retry_failed,
                 .quiet = s->quiet};
  int rc = ex_sweep_execute(&sw, sum);
  if (rc != EX_SWEEP_DONE) return rc;
  if (ex_sweep_load(&sw, values, status) != 0) return EX_SWEEP_ERROR;
  return EX_SWEEP_DONE;
}

size_t pair_default_separations(const pair_config *c, pair_layout layout, ms_field_kind field,
                                double *out, size_t max) {
  const double a = 1, l = 0.2; /* the defaults of ms_swimmer_params */
  const double L = c->swimmer.N * (2 * a + l) - l;
  double list[32];
  size_t n = 0;
  if (layout == PAIR_SIDE) {
    /* sphere surface gaps of 0.5a to 8a, then 10 log steps from 2R + 8 to 7 L */
    static const double gap[] = {0.5, 1, 2, 3.5, 5.5, 8};
    for (size_t i = 0; i < sizeof gap / sizeof gap[0]; i++) list[n++] = 2 * c->swimmer.R + gap[i];
    double h1 = 2 * c->swimmer.R + 8, h2 = 7 * L, q = pow(h2 / h1, 1.0 / 10);
    for (int k = 1; k <= 10; k++) list[n++] = h1 * pow(q, k);
  } else {
    /* The rear free end's surface g behind the front sphere's (contact at
     * d = 2R + L + l for straight swimmers), then 9 log steps to 8 L. In the
     * planar field the rear one gains about 0.8a per period near contact
     * (1.5a in the first period from the straight start), so those pairs
     * start 5a further apart to reach the window without touching. */
    const double touch = 2 * c->swimmer.R + L + l, extra = field == MS_FIELD_PLANAR ? 5 : 0;
    static const double gap[] = {1, 2, 3.5, 5.5, 8};
    for (size_t i = 0; i < sizeof gap / sizeof gap[0]; i++) list[n++] = touch + extra + gap[i];
    double d1 = touch + extra + 8, d2 = 8 * L, q = pow(d2 / d1, 1.0 / 9);
    for (int k = 1; k <= 9; k++) list[n++] = d1 * pow(q, k);
  }
  size_t m = n < max ? n : max;
  for (size_t i = 0; i < m; i++) out[i] = round(list[i] * 100) / 100; /* readable keys */
  return m;
}

int pair_sweep_load(const pair_config *cfg, const pair_item *items, size_t n, const char *csv,
                    double *values, int *status) {
  pair_sweep s = {.cfg = cfg, .items = items, .n_items = n, .csv_path = csv};
  ex_sweep sw = {.n_points = n,
                 .n_values = PV_N,
                 .header = pair_sweep_header,
                 .csv_path = csv,
                 .key = sweep_key,
                 .run = sweep_point,
                 .user = &s};
  return ex_sweep_load(&sw, values, status);
}
