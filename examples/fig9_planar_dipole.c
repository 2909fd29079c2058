/* Fig. 9 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): the force
 * dipole of the planar swimmer over one period of the field (23). The
 * method (dipole.h) is that of Fig. 10; this file says what the planar
 * field's symmetry keeps. */
#include "dipole.h"

#include <math.h>

/* The planar field (23) lies in the xy plane and the swimmer starts in it:
 * z -> -z maps the state to itself, so every F^n and Y_n - Y_{N+1} has no
 * z part, every torque is along z and every stresslet has S_13 = S_23 = 0.
 * Hence G^S_13 = G^S_23 = G^A_13 = G^A_23 = 0 and the nonzero components
 * are G^S_11, G^S_22, G^S_33 (= -G^S_11 - G^S_22, from the stresslets and
 * the trace) and G^S_12, and G^A_12 = T_z / 2: the paper's "four nonzero
 * components" of G^S and one of G^A. */
static const dipole_comp cols[] = {
    {"GS11", 0, 0}, {"GS22", 0, 4}, {"GS33", 0, 8}, {"GS12", 0, 1}, {"GA12", 1, 1}};
static const dipole_comp zeros[] = {{"GS13", 0, 2}, {"GS23", 0, 5}, {"GA13", 1, 2}, {"GA23", 1, 5}};

/* The field at t + T/2 is the field at t reflected in y -> -y, so
 * G^T(t + T/2) = M G^T(t) M with M = diag(1, -1, 1) (G^T is a true tensor:
 * G = -F d for a couple), which makes <G^S_12> = <G^A_12> = 0. */
static double halfperiod_defect(const double *G, int K, double omega, double dt_sample) {
  (void)omega;
  (void)dt_sample;
  double gmax = 0, worst = 0, g[9];
  for (int k = 0; k <= K; k++) gmax = fmax(gmax, dipole_max_abs9(G + 9 * k));
  const double M[9] = {1, 0, 0, 0, -1, 0, 0, 0, 1};
  for (int k = 0; k + K / 2 <= K; k++) {
    dipole_transform(M, G + 9 * k, g);
    for (int i = 0; i < 9; i++) worst = fmax(worst, fabs(G[9 * (k + K / 2) + i] - g[i]));
  }
  return gmax > 0 ? worst / gmax : 0;
}

int main(int argc, char **argv) {
  const dipole_figure fig = {.name = "fig9",
                             .prog = "fig9_planar_dipole",
                             .number = "9",
                             .field_text = "planar (23)",
                             .field = MS_FIELD_PLANAR,
                             .cols = cols,
                             .n_cols = sizeof cols / sizeof cols[0],
                             .zeros = zeros,
                             .n_zeros = sizeof zeros / sizeof zeros[0],
                             .torque_axis = 2, /* G^A_12 = T_z / 2 */
                             .torque_ga = 1,
                             .torque_comp = "GA12",
                             .symmetry_defect = halfperiod_defect,
                             .symmetry_key = "halfperiod_symmetry_defect"};
  return dipole_main(argc, argv, &fig);
}
