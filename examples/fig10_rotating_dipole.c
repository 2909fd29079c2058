/* Fig. 10 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): the force
 * dipole of the rotating (spiral) swimmer over one period of the field (26).
 * The method (dipole.h) is that of Fig. 9; this file says what the rotating
 * field's symmetry keeps. */
#include "dipole.h"

#include <math.h>

/* The rotating field (26) turns about x, and after the transient the
 * swimmer turns with it rigidly: G^T(t) = R_x(omega t) G^T(0) R_x^T. A
 * helix has no mirror plane, so every component is nonzero; G^S_11,
 * G^S_22 + G^S_33 and G^A_23 = T_x / 2 are constant, G^S_12, G^S_13,
 * G^A_12, G^A_13 turn at omega and G^S_22 - G^S_33, G^S_23 at 2 omega
 * (zero mean). */
static const dipole_comp cols[] = {{"GS11", 0, 0}, {"GS22", 0, 4}, {"GS33", 0, 8},
                                   {"GS12", 0, 1}, {"GS13", 0, 2}, {"GS23", 0, 5},
                                   {"GA12", 1, 1}, {"GA13", 1, 2}, {"GA23", 1, 5}};

/* The field at t is the field at t_0 turned by omega (t - t_0) about x, so
 * G^T(t) = R G^T(t_0) R^T. */
static double rotation_defect(const double *G, int K, double omega, double dt_sample) {
  double gmax = 0, worst = 0, g[9];
  for (int k = 0; k <= K; k++) gmax = fmax(gmax, dipole_max_abs9(G + 9 * k));
  for (int k = 0; k <= K; k++) {
    double ph = omega * dt_sample * k, c = cos(ph), s = sin(ph);
    const double R[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    dipole_transform(R, G, g);
    for (int i = 0; i < 9; i++) worst = fmax(worst, fabs(G[9 * k + i] - g[i]));
  }
  return gmax > 0 ? worst / gmax : 0;
}

int main(int argc, char **argv) {
  const dipole_figure fig = {.name = "fig10",
                             .prog = "fig10_rotating_dipole",
                             .number = "10",
                             .field_text = "rotating (26)",
                             .field = MS_FIELD_ROTATING,
                             .cols = cols,
                             .n_cols = sizeof cols / sizeof cols[0],
                             .zeros = NULL,
                             .n_zeros = 0,
                             .torque_axis = 0, /* G^A_23 = T_x / 2 */
                             .torque_ga = 5,
                             .torque_comp = "GA23",
                             .symmetry_defect = rotation_defect,
                             .symmetry_key = "rotation_symmetry_defect",
                             .constant_parts = 1};
  return dipole_main(argc, argv, &fig);
}
