/* Fig. 8 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008) (Sec. III C):
 * planar swimmers with the magnetic forces between beads of different
 * swimmers left out (ms_stepper_params.magnetic_cross_coupling = 0), against
 * the full simulations: (a) the side-by-side repulsion (with fig2.csv),
 * (b) the two speeds one behind the other (with fig7.csv). The paper: only
 * the near-contact side-by-side repulsion changes appreciably; the
 * consecutive speeds change only modestly. Writes <out-dir>/fig8.csv
 * (resumable sweep, pair_sweep.h) and fig8.png; the coupled runs are read from
 * <out-dir>/fig2.csv and fig7.csv (run fig2_side_planar and fig7_consecutive
 * first), compared point by point at the same starting separation. */
#include "pair_fig.h"

#include <math.h>
#include <stdlib.h>

#define NAME "fig8"
#define PROG "fig8_no_magnetic"

int main(int argc, char **argv) {
  pair_cli o;
  int pr = pair_cli_parse(argc, argv, PROG,
                   "Fig. 8 of Keaveny & Maxey (2008): planar pairs without the magnetic forces\n"
                   "between the swimmers, side by side (repulsion) and one behind the other\n"
                   "(speeds), against fig2.csv and fig7.csv.",
                          1, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  double w0 = ex_now();
  pair_isolated iso;
  if (pair_fig_isolated(&o, MS_FIELD_PLANAR, &iso) != MS_OK) return 1;
  pair_item items[128], on[128];
  size_t n[2];
  n[0] = pair_cli_items(&o, (pair_layout)0, MS_FIELD_PLANAR, 0, items, 64);
  n[1] = pair_cli_items(&o, (pair_layout)1, MS_FIELD_PLANAR, 0, items + n[0], 64);
  const size_t m = n[0] + n[1];
  for (size_t i = 0; i < m; i++) {
    on[i] = items[i];
    on[i].coupling = 1;
  }
  char csv[4096];
  double *v;
  int *status;
  ex_sweep_summary sum;
  int rc = pair_fig_sweep(&o, &iso, NULL, items, m, NAME, csv, sizeof csv, &v, &status, &sum);
  if (rc) {
    free(v);
    free(status);
    pair_isolated_free(&iso);
    return rc;
  }
  /* the coupled runs of the same separations */
  double *von = malloc(m * PV_N * sizeof(double));
  int *son = malloc(m * sizeof(int));
  char csv2[4200], csv7[4200];
  snprintf(csv2, sizeof csv2, "%s/fig2.csv", o.out_dir);
  snprintf(csv7, sizeof csv7, "%s/fig7.csv", o.out_dir);
  int have2 = 0, have7 = 0;
  if (von && son) {
    for (size_t i = 0; i < m; i++) son[i] = -1;
    have2 = pair_load(&o, on, n[0], csv2, von, son) == 0;
    have7 = pair_load(&o, on + n[0], n[1], csv7, von + n[0] * PV_N, son + n[0]) == 0;
  }
  if (!have2 || !have7)
    fprintf(stderr, PROG ": %s%s%s missing: run fig2_side_planar and fig7_consecutive for the comparison\n",
            have2 ? "" : csv2, !have2 && !have7 ? " and " : "", have7 ? "" : csv7);
  const double U = iso.U_inf, L = iso.L;
  printf("# side by side: h_mid(off)  Upar(off)/Uinf  h_mid(on)  Upar(on)/Uinf  off/on  "
         "U(off)/Uinf  U(on)/Uinf\n");
  double rep_near = NAN, rep_far_max = 0, speed_side_max = 0;
  for (size_t i = 0; i < n[0]; i++) {
    const double *p = v + i * PV_N, *q = von ? von + i * PV_N : NULL;
    if (status[i] != 0) {
      printf("%-7g failed\n", items[i].sep0);
      continue;
    }
    int both = q && son[i] == 0;
    double ratio = both ? p[PV_UPAR] / q[PV_UPAR] : NAN;
    printf("%-8.3f  %.5f  %8.3f  %.5f  %.4f  %.5f  %.5f\n", p[PV_SEP_MID], p[PV_UPAR] / U,
           both ? q[PV_SEP_MID] : NAN, both ? q[PV_UPAR] / U : NAN, ratio, p[PV_U0] / U,
           both ? q[PV_U0] / U : NAN);
    if (!both) continue;
    if (isnan(rep_near)) rep_near = ratio;
    if (p[PV_SEP_MID] > 2 * L) rep_far_max = fmax(rep_far_max, fabs(ratio - 1));
    speed_side_max = fmax(speed_side_max, fabs(p[PV_U0] - q[PV_U0]) / U);
  }
  printf("# one behind the other: d_mid(off)  front(off)  rear(off)  d_mid(on)  front(on)  rear(on)"
         "  (all / Uinf)\n");
  double cons_max = 0, cons_near_front = NAN, cons_near_rear = NAN;
  for (size_t i = 0; i < n[1]; i++) {
    const size_t j = n[0] + i;
    const double *p = v + j * PV_N, *q = von ? von + j * PV_N : NULL;
    if (status[j] != 0) {
      printf("%-7g failed\n", items[j].sep0);
      continue;
    }
    int both = q && son[j] == 0;
    printf("%-8.3f  %.5f  %.5f  %8.3f  %.5f  %.5f\n", p[PV_SEP_MID], p[PV_U0] / U, p[PV_U1] / U,
           both ? q[PV_SEP_MID] : NAN, both ? q[PV_U0] / U : NAN, both ? q[PV_U1] / U : NAN);
    if (!both) continue;
    double df = (p[PV_U0] - q[PV_U0]) / U, dr = (p[PV_U1] - q[PV_U1]) / U;
    if (isnan(cons_near_front)) {
      cons_near_front = df;
      cons_near_rear = dr;
    }
    cons_max = fmax(cons_max, fmax(fabs(df), fabs(dr)));
  }
  printf("U_inf = %.7f\nL = %.4f\n", U, L);
  printf("side_repulsion_off_over_on_nearest = %.4f\n", rep_near);
  printf("side_repulsion_max_relative_change_beyond_2L = %.4f\n", rep_far_max);
  printf("side_speed_max_change_over_U_inf = %.4f\n", speed_side_max);
  printf("consecutive_front_change_nearest_over_U_inf = %.4f\n", cons_near_front);
  printf("consecutive_rear_change_nearest_over_U_inf = %.4f\n", cons_near_rear);
  printf("consecutive_max_speed_change_over_U_inf = %.4f\n", cons_max);
  printf("points = %zu\nfailed = %zu\nsweep_wall_s = %.1f\ncsv = %s\n", sum.total, sum.failed,
         sum.wall_s, csv);
  int ret = sum.failed ? 3 : 0;
  if (o.plot) {
    const ex_plot_var more[] = {{"csv2", csv2, 0}, {"csv7", csv7, 0}, {NULL, NULL, 0}};
    if (pair_fig_plot(&o, PROG, NAME, csv, more) != 0)
      ret = 1;
    else
      printf("png = %s/" NAME ".png\n", o.out_dir);
  }
  printf("wall_s = %.1f\n", ex_now() - w0);
  free(v);
  free(status);
  free(von);
  free(son);
  pair_isolated_free(&iso);
  return ret;
}
