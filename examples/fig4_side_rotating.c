/* Figs. 4 and 5 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): two
 * swimmers side by side (separation (0, 0, h)) in the rotating field (26).
 * Fig. 4(a): their speeds against h, relative to the isolated U_inf (the
 * paper: equal, below U_inf at every h, about 0.8 U_inf near contact);
 * Fig. 4(b): the precession U_perp and the repulsion U_par against h with
 * the far-field laws (28) and (29); Fig. 5: the same on log-log axes. The
 * pair turns about x, so each point is averaged over whole periods of the
 * motion relative to the pair, 2 pi / (omega - dtheta/dt) (docs/model.md#pairs).
 * Writes <out-dir>/fig4.csv (resumable sweep, pair_sweep.h), fig4.png, fig5.png. */
#include "pair_fig.h"

#include <math.h>
#include <stdlib.h>

#define NAME "fig4"
#define PROG "fig4_side_rotating"

/* Least-squares slope of log y against log x over the points that count. */
typedef struct fit {
  double sx, sy, sxx, sxy;
  int n;
} fit;

static void fit_add(fit *f, double x, double y) {
  if (!(x > 0) || !(y > 0)) return;
  f->sx += log(x);
  f->sy += log(y);
  f->sxx += log(x) * log(x);
  f->sxy += log(x) * log(y);
  f->n++;
}

static double fit_slope(const fit *f) {
  return f->n > 1 ? (f->n * f->sxy - f->sx * f->sy) / (f->n * f->sxx - f->sx * f->sx) : NAN;
}

int main(int argc, char **argv) {
  pair_cli o;
  int pr = pair_cli_parse(argc, argv, PROG,
                   "Figs. 4 and 5 of Keaveny & Maxey (2008): speeds, precession and repulsion of\n"
                   "two swimmers side by side in the rotating field against h, with (28), (29).",
                          1, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  double w0 = ex_now();
  pair_isolated iso;
  if (pair_fig_isolated(&o, MS_FIELD_ROTATING, &iso) != MS_OK) return 1;
  pair_item items[64];
  size_t n = pair_cli_items(&o, PAIR_SIDE, MS_FIELD_ROTATING, 1, items, 64);
  char csv[4096];
  double *v;
  int *status;
  ex_sweep_summary sum;
  int rc = pair_fig_sweep(&o, NULL, &iso, items, n, NAME, csv, sizeof csv, &v, &status, &sum);
  if (rc) {
    free(v);
    free(status);
    pair_isolated_free(&iso);
    return rc;
  }
  const double U = iso.U_inf, L = iso.L;
  const double far = 1.5 * (2 * iso.sp.sphere_radius + L + iso.sp.link_length);
  printf("# h_mid  h_mid/L  U0/Uinf  U1/Uinf  Upar/Uinf  (28)/Uinf  Uperp/Uinf  (29)/Uinf  "
         "Upar/(28)  Uperp/(29)  U0_hann  U1_hann  window/T  phase_miss  dUperp_half  min_gap\n");
  double min_ratio = INFINITY, h_min_ratio = NAN, max_ratio = -INFINITY, max_asym = 0;
  double near_h = NAN, near_U = NAN, r28[2] = {INFINITY, -INFINITY}, r29[2] = {INFINITY, -INFINITY};
  double max_miss = 0, max_tan_asym = 0, max_asym_hann = 0;
  fit f28 = {0}, f29 = {0};
  for (size_t i = 0; i < n; i++) {
    const double *p = v + i * PV_N;
    if (status[i] != 0) {
      printf("%-7g failed\n", items[i].sep0);
      continue;
    }
    double h = p[PV_SEP_MID];
    double a28 = p[PV_UPAR] / p[PV_PRED_PAR], a29 = p[PV_UPERP] / p[PV_PRED_PERP];
    printf("%-7.3f  %.4f  %.5f  %.5f  %.5f  %.5f  %.5f  %.5f  %.4f  %.4f  %.5f  %.5f  %.3f  %+.1e  "
           "%+.1e  %.3f\n",
           h, h / L, p[PV_U0] / U, p[PV_U1] / U, p[PV_UPAR] / U, p[PV_PRED_PAR] / U,
           p[PV_UPERP] / U, p[PV_PRED_PERP] / U, a28, a29, p[PV_U0_HANN] / U, p[PV_U1_HANN] / U,
           p[PV_WINDOW_T], p[PV_PHASE_MISS],
           (p[PV_UPERP_HALF] - p[PV_UPERP]) / U, p[PV_MIN_GAP]);
    for (int s = 0; s < 2; s++) {
      double r = p[PV_U0 + s] / U;
      if (r < min_ratio) {
        min_ratio = r;
        h_min_ratio = h;
      }
      max_ratio = fmax(max_ratio, r);
    }
    max_asym = fmax(max_asym, fabs(p[PV_U0] - p[PV_U1]) / U);
    max_asym_hann = fmax(max_asym_hann, fabs(p[PV_U0_HANN] - p[PV_U1_HANN]) / U);
    max_tan_asym = fmax(max_tan_asym, fabs(p[PV_UTAN0] - p[PV_UTAN1]) / U);
    max_miss = fmax(max_miss, fabs(p[PV_PHASE_MISS]));
    if (isnan(near_h) || h < near_h) {
      near_h = h;
      near_U = 0.5 * (p[PV_U0] + p[PV_U1]) / U;
    }
    if (h >= far) {
      r28[0] = fmin(r28[0], a28);
      r28[1] = fmax(r28[1], a28);
      r29[0] = fmin(r29[0], a29);
      r29[1] = fmax(r29[1], a29);
      fit_add(&f28, h, p[PV_UPAR]);
      fit_add(&f29, h, p[PV_UPERP]);
    }
  }
  printf("U_inf = %.7f\nL = %.4f\n", U, L);
  printf("min_speed_over_U_inf = %.4f\nmin_speed_at_h = %.3f\nmax_speed_over_U_inf = %.4f\n",
         min_ratio, h_min_ratio, max_ratio);
  printf("speed_nearest_over_U_inf = %.4f\nnearest_h = %.3f\n", near_U, near_h);
  printf("max_speed_asymmetry_over_U_inf = %.3e\nmax_speed_asymmetry_hann_over_U_inf = %.3e\n"
         "max_precession_share_asymmetry_over_U_inf = %.3e\n",
         max_asym, max_asym_hann, max_tan_asym);
  printf("max_abs_phase_miss = %.3e\n", max_miss);
  printf("far_threshold_h = %.3f\nfar_points = %d\n", far, f28.n);
  if (f28.n > 0)
    printf("far_ratio_to_28_min = %.4f\nfar_ratio_to_28_max = %.4f\n"
           "far_ratio_to_29_min = %.4f\nfar_ratio_to_29_max = %.4f\n",
           r28[0], r28[1], r29[0], r29[1]);
  printf("far_loglog_slope_repulsion = %.4f\nfar_loglog_slope_precession = %.4f\n",
         fit_slope(&f28), fit_slope(&f29));
  printf("points = %zu\nfailed = %zu\nsweep_wall_s = %.1f\ncsv = %s\n", sum.total, sum.failed,
         sum.wall_s, csv);
  int ret = sum.failed ? 3 : 0;
  if (o.plot) {
    if (pair_fig_plot(&o, PROG, NAME, csv, NULL) != 0)
      ret = 1;
    else
      printf("png = %s/fig4.png %s/fig5.png\n", o.out_dir, o.out_dir);
  }
  printf("wall_s = %.1f\n", ex_now() - w0);
  free(v);
  free(status);
  pair_isolated_free(&iso);
  return ret;
}
