/* The main job: the paper's default swimmer and field. Until the stepper
 * lands this program builds them and prints the derived parameters. */
#include <magswim/magswim.h>

#include <stdio.h>
#include <stdlib.h>

int main(void) {
  ms_dimensionless d;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_dimensionless_default(&d);
  ms_field_params_default(&fp);
  ms_status st = ms_dimensionless_to_params(&d, &sp, &fp);
  ms_swimmer *sw = NULL;
  ms_field *f = NULL;
  if (st == MS_OK) st = ms_swimmer_create(&sp, &sw);
  if (st == MS_OK) st = ms_field_create(&fp, &f);
  if (st != MS_OK) {
    fprintf(stderr, "swim: %s\n", ms_strerror(st));
    return 1;
  }
  double L, Kb;
  ms_swimmer_params_derived(&sp, &L, &Kb);
  printf("version = %s\n", ms_version_string());
  printf("N = %d\nMn = %.6g\nSp = %.6g\nh0 = %.6g\n", sp.n_beads, d.Mn, d.Sp, d.h0);
  printf("L = %.10g\nK_b = %.10g\nkappa = %.10g\nC = %.10g\nR = %.10g\n", L, Kb, sp.kappa,
         sp.twist_modulus, sp.sphere_radius);
  printf("H0 = %.10g\nomega = %.10g\nT = %.10g\n", fp.H0, fp.omega, ms_field_period(f));
  ms_field_destroy(f);
  ms_swimmer_destroy(sw);
  return 0;
}
