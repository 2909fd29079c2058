/* Fig. 7 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): two swimmers
 * one behind the other (separation (d, 0, 0); the pair swims towards -x,
 * so swimmer 0, at smaller x, is in front), in the planar field (23) and in
 * the rotating field (26). Fig. 7(a): the two speeds against d relative to
 * the isolated U_inf (the paper: the rear one faster, the front one slower,
 * their mean U_inf at nearly all d; within about 5% of U_inf for the
 * rotating field); Fig. 7(b): their difference on log-log axes with twice
 * |(30)| from the isolated swimmer's <G^S_11> (reached at about 2.5 L).
 * Writes <out-dir>/fig7.csv (resumable sweep, pair_sweep.h) and fig7.png. */
#include "pair_fig.h"

#include <math.h>
#include <stdlib.h>

#define NAME "fig7"
#define PROG "fig7_consecutive"

int main(int argc, char **argv) {
  pair_cli o;
  int pr = pair_cli_parse(argc, argv, PROG,
                   "Fig. 7 of Keaveny & Maxey (2008): speeds of two swimmers one behind the other\n"
                   "against d, planar and rotating field, and their difference with 2 |(30)|.",
                          1, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  double w0 = ex_now();
  pair_isolated iso[2];
  if (pair_fig_isolated(&o, MS_FIELD_PLANAR, &iso[0]) != MS_OK) return 1;
  if (pair_fig_isolated(&o, MS_FIELD_ROTATING, &iso[1]) != MS_OK) {
    pair_isolated_free(&iso[0]);
    return 1;
  }
  /* one list per field (the planar pairs start further apart), or --sep for both */
  pair_item items[128];
  size_t n[2];
  n[0] = pair_cli_items(&o, PAIR_CONSECUTIVE, MS_FIELD_PLANAR, 1, items, 64);
  n[1] = pair_cli_items(&o, PAIR_CONSECUTIVE, MS_FIELD_ROTATING, 1, items + n[0], 64);
  char csv[4096];
  double *v;
  int *status;
  ex_sweep_summary sum;
  int rc = pair_fig_sweep(&o, &iso[0], &iso[1], items, n[0] + n[1], NAME, csv, sizeof csv, &v, &status,
                          &sum);
  if (rc) {
    free(v);
    free(status);
    pair_isolated_free(&iso[0]);
    pair_isolated_free(&iso[1]);
    return rc;
  }
  const double L = iso[0].L;
  for (int f = 0; f < 2; f++) {
    const char *fn = pair_field_name(f ? MS_FIELD_ROTATING : MS_FIELD_PLANAR);
    const double U = iso[f].U_inf;
    printf("# %s: d_mid  d_mid/L  U_front/Uinf  U_rear/Uinf  mean/Uinf  diff/Uinf  2|(30)|/Uinf  "
           "diff/(30)  U_rel_yz/Uinf  min_gap\n",
           fn);
    int rear_faster = 1, nfar = 0;
    double max_mean_dev = 0, max_dev = 0, r_min = INFINITY, r_max = -INFINITY, reach = NAN;
    const size_t base = f ? n[0] : 0;
    for (size_t i = 0; i < n[f]; i++) {
      const double *p = v + (base + i) * PV_N;
      if (status[base + i] != 0) {
        printf("%-7g failed\n", items[base + i].sep0);
        continue;
      }
      double d = p[PV_SEP_MID], diff = p[PV_U1] - p[PV_U0], ratio = diff / p[PV_PRED_DIFF];
      double mean = 0.5 * (p[PV_U0] + p[PV_U1]);
      printf("%-8.3f  %.4f  %.5f  %.5f  %.5f  %.5f  %.5f  %.4f  %.1e  %.3f\n", d, d / L,
             p[PV_U0] / U, p[PV_U1] / U, mean / U, diff / U, p[PV_PRED_DIFF] / U, ratio,
             p[PV_LATERAL] / U, p[PV_MIN_GAP]);
      if (!(diff > 0)) rear_faster = 0;
      max_mean_dev = fmax(max_mean_dev, fabs(mean / U - 1));
      max_dev = fmax(max_dev, fmax(fabs(p[PV_U0] / U - 1), fabs(p[PV_U1] / U - 1)));
      if (d >= 2.5 * L) {
        r_min = fmin(r_min, ratio);
        r_max = fmax(r_max, ratio);
        nfar++;
      }
      /* the smallest d beyond which every point is within 10% of (30) */
      if (fabs(ratio - 1) > 0.1) reach = NAN;
      else if (isnan(reach)) reach = d;
    }
    printf("%s_U_inf = %.7f\n%s_rear_faster_everywhere = %s\n", fn, U, fn,
           rear_faster ? "yes" : "no");
    printf("%s_max_mean_deviation_over_U_inf = %.4f\n%s_max_speed_deviation_over_U_inf = %.4f\n", fn,
           max_mean_dev, fn, max_dev);
    printf("%s_points_beyond_2.5L = %d\n", fn, nfar);
    if (nfar) printf("%s_ratio_to_30_beyond_2.5L_min = %.4f\n%s_ratio_to_30_beyond_2.5L_max = %.4f\n",
                     fn, r_min, fn, r_max);
    printf("%s_within_10pc_of_30_from_d = %.3f\n%s_within_10pc_of_30_from_d_over_L = %.3f\n", fn,
           reach, fn, reach / L);
  }
  printf("L = %.4f\npoints = %zu\nfailed = %zu\nsweep_wall_s = %.1f\ncsv = %s\n", L, sum.total,
         sum.failed, sum.wall_s, csv);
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
  pair_isolated_free(&iso[0]);
  pair_isolated_free(&iso[1]);
  return ret;
}
