/* A suspension of the paper's swimmers in the planar or the rotating field,
 * beside one isolated swimmer: per field period the speeds, the order of
 * the body axes, the tail beat against the isolated swimmer's and the phase
 * locking of neighbours (PREFIX.csv), snapshots (PREFIX_snapshots.csv), the
 * trajectory (PREFIX.xyz), and two charts (PREFIX_order.png,
 * PREFIX_snapshots.png). The measurement is described in
 * docs/suspension.md; the run is in suspension_run.c. */
#include "plot.h"
#include "suspension.h"

#include <stdio.h>

static int plot(const susp_options *o, const char *script, const char *what) {
  char gp[4200], csv[4200], png[4200], title[256];
  snprintf(gp, sizeof gp, "%s/%s", o->gp_dir, script);
  snprintf(csv, sizeof csv, "%s%s.csv", o->out, what[0] ? "_snapshots" : "");
  snprintf(png, sizeof png, "%s_%s.png", o->out, what[0] ? what : "order");
  snprintf(title, sizeof title, "%zu swimmers, %s field, %g per L^3, %s level", o->layout.n,
           o->c.field == MS_FIELD_ROTATING ? "rotating" : "planar", o->layout.density,
           ex_level_name(o->c.level));
  const ex_plot_var vars[] = {
      {"csv", csv, 0}, {"png", png, 0}, {"title", title, 0}, {NULL, NULL, 0}};
  if (ex_plot("suspension", gp, vars) != 0) return 1;
  printf("png = %s\n", png);
  return 0;
}

int main(int argc, char **argv) {
  susp_options o;
  int pr = susp_parse(argc, argv, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  susp_summary s;
  int rc = susp_run(&o, &s);
  static const char *const region[] = {"sphere", "box"};
  printf("units = lengths in bead radii a, times in 1/omega; speeds in L omega\n");
  printf("field = %s\nlevel = %s\nbackend = %s\nswimmers = %zu\ndensity = %g\nregion = %s\n",
         o.c.field == MS_FIELD_ROTATING ? "rotating" : "planar", ex_level_name(o.c.level),
         o.c.backend == MS_FLUID_PERIODIC         ? "periodic"
         : o.c.backend == MS_FLUID_PERIODIC_EWALD ? "ewald"
                                                  : "unbounded",
         o.layout.n,
         o.layout.density, region[o.layout.region]);
  printf("periods = %d\nU_isolated = %.7f\nU_mean = %.7f\nU_std = %.7f\n", s.periods, s.U_iso,
         s.U_mean, s.U_std);
  printf("polar_start = %.6f\nnematic_start = %.6f\npolar = %.6f\nnematic = %.6f\n", s.polar0,
         s.nematic0, s.polar, s.nematic);
  printf("beat_ratio_mean = %.6f\ndphi_rms = %.6f\nlock_neighbours = %.6f\nlock_all = %.6f\n",
         s.beat_ratio_mean, s.dphi_rms, s.lock_nb, s.lock_all);
  printf("min_gap = %.4f\ncpu_s = %.1f\ncsv = %s.csv\n", s.min_gap, s.cpu_s, o.out);
  if (rc == 0 && o.plot) {
    if (plot(&o, "suspension_order.gp", "")) rc = 1;
    if (plot(&o, "suspension_snapshots.gp", "snapshots")) rc = 1;
  }
  return rc;
}
