/* Fig. 2 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): two planar
 * swimmers side by side (separation (0, 0, h), field (23)) repel; the
 * repulsion U_par against h, linear and log-log, with the far-field law (27)
 * from the isolated swimmer's own period mean <G^S_33>. Also the two
 * speeds against the isolated U_inf (the paper: equal, at most about 3%
 * below U_inf). Writes <out-dir>/fig2.csv (a resumable sweep on worker
 * processes, pair_sweep.h) and fig2.png, and prints the comparison as
 * key = value lines. */
#include "pair_fig.h"

#include <math.h>
#include <stdlib.h>

#define NAME "fig2"
#define PROG "fig2_side_planar"

int main(int argc, char **argv) {
  pair_cli o;
  int pr = pair_cli_parse(argc, argv, PROG,
                   "Fig. 2 of Keaveny & Maxey (2008): repulsion of two planar swimmers side by\n"
                   "side against the separation h, with (27); and their speeds.",
                          1, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  double w0 = ex_now();
  pair_isolated iso;
  if (pair_fig_isolated(&o, MS_FIELD_PLANAR, &iso) != MS_OK) return 1;
  pair_item items[64];
  size_t n = pair_cli_items(&o, PAIR_SIDE, MS_FIELD_PLANAR, 1, items, 64);
  char csv[4096];
  double *v;
  int *status;
  ex_sweep_summary sum;
  int rc = pair_fig_sweep(&o, &iso, NULL, items, n, NAME, csv, sizeof csv, &v, &status, &sum);
  if (rc) {
    free(v);
    free(status);
    pair_isolated_free(&iso);
    return rc;
  }
  const double U = iso.U_inf, L = iso.L;
  const double far = 1.5 * (2 * iso.sp.sphere_radius + L + iso.sp.link_length);
  printf("# h_mid  h_mid/L  U0/Uinf  U1/Uinf  Upar/Uinf  (27)/Uinf  Upar/(27)  half-window  "
         "pre-window  min_gap\n");
  double max_deficit = 0, h_deficit = NAN, max_asym = 0, rmin = INFINITY, rmax = -INFINITY;
  double near_rep = NAN, near_h = NAN, max_half = 0, max_pre = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  int nfar = 0;
  for (size_t i = 0; i < n; i++) {
    const double *p = v + i * PV_N;
    if (status[i] != 0) {
      printf("%-7g failed\n", items[i].sep0);
      continue;
    }
    double h = p[PV_SEP_MID], ratio = p[PV_UPAR] / p[PV_PRED_PAR];
    double dhalf = (p[PV_UPAR_HALF] - p[PV_UPAR]) / U, dpre = (p[PV_UPAR_PRE] - p[PV_UPAR]) / U;
    printf("%-7.3f  %.4f  %.5f  %.5f  %.5f  %.5f  %.4f  %+.1e  %+.1e  %.3f\n", h, h / L,
           p[PV_U0] / U, p[PV_U1] / U, p[PV_UPAR] / U, p[PV_PRED_PAR] / U, ratio, dhalf, dpre,
           p[PV_MIN_GAP]);
    for (int s = 0; s < 2; s++) {
      double def = 1 - p[PV_U0 + s] / U;
      if (def > max_deficit) {
        max_deficit = def;
        h_deficit = h;
      }
    }
    max_asym = fmax(max_asym, fabs(p[PV_U0] - p[PV_U1]) / U);
    max_half = fmax(max_half, fabs(dhalf));
    max_pre = fmax(max_pre, fabs(dpre));
    if (isnan(near_h) || h < near_h) {
      near_h = h;
      near_rep = p[PV_UPAR] / U;
    }
    if (h >= far) {
      rmin = fmin(rmin, ratio);
      rmax = fmax(rmax, ratio);
      double x = log(h), y = log(p[PV_UPAR]);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
      nfar++;
    }
  }
  printf("U_inf = %.7f\nL = %.4f\n", U, L);
  printf("max_speed_deficit = %.4f\nmax_speed_deficit_at_h = %.3f\n", max_deficit, h_deficit);
  printf("max_speed_asymmetry_over_U_inf = %.3e\n", max_asym);
  printf("repulsion_nearest_over_U_inf = %.4f\nrepulsion_nearest_at_h = %.3f\n", near_rep, near_h);
  printf("far_threshold_h = %.3f\nfar_points = %d\n", far, nfar);
  if (nfar > 0) printf("far_ratio_to_27_min = %.4f\nfar_ratio_to_27_max = %.4f\n", rmin, rmax);
  if (nfar > 1)
    printf("far_loglog_slope = %.4f\n", (nfar * sxy - sx * sy) / (nfar * sxx - sx * sx));
  printf("max_half_window_change_over_U_inf = %.2e\nmax_pre_window_change_over_U_inf = %.2e\n",
         max_half, max_pre);
  printf("points = %zu\nfailed = %zu\nsweep_wall_s = %.1f\ncsv = %s\n", sum.total, sum.failed,
         sum.wall_s, csv);
  int ret = sum.failed ? 3 : 0;
  if (o.plot) {
    if (pair_fig_plot(&o, PROG, NAME, csv, NULL) != 0)
      ret = 1;
    else
      printf("png = %s/" NAME ".png\n", o.out_dir);
  }
  printf("wall_s = %.1f\n", ex_now() - w0);
  free(v);
  free(status);
  pair_isolated_free(&iso);
  return ret;
}
