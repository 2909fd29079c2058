/* The force-dipole figures (Figs. 9 and 10): one swimmer run until its
 * speed per period has converged, then over one more period the state at
 * equally spaced times (true integrator states: the stepper lands on each
 * sample time) and its effective force dipole G^T about the tethered sphere
 * (A1), the stresslet G^S (A2) and the antisymmetric part G^A (A3). Writes
 * the nonzero components to a CSV, prints the period averages, the symmetry
 * and torque checks and the far-field check as `key = value` lines, and
 * plots with the figure's gnuplot script. One method for both figures; what
 * differs with the field (which components the symmetry keeps, the symmetry
 * itself) is the figure's description. Public API only. */
#ifndef EXAMPLES_DIPOLE_H
#define EXAMPLES_DIPOLE_H

#include "support.h"

/* A component of G^S (part 0) or G^A (part 1); idx = 3 i + j, 0-based. */
typedef struct dipole_comp {
  const char *name;
  int part, idx;
} dipole_comp;

typedef struct dipole_figure {
  const char *name;       /* "fig9": the CSV, the PNGs and the script are named after it */
  const char *prog;       /* the program's name */
  const char *number;     /* the figure's number in the paper */
  const char *field_text; /* "planar (23)" */
  ms_field_kind field;
  const dipole_comp *cols; /* the components the CSV holds */
  size_t n_cols;
  const dipole_comp *zeros; /* the components zero by the field's symmetry */
  size_t n_zeros;
  int torque_axis;         /* the axis of the field's mean torque, 0..2 */
  int torque_ga;           /* index of G^A equal to half that torque (farfield.h) */
  const char *torque_comp; /* its name */
  /* the symmetry check: how far the K + 1 sampled G^T (9 each, over one
   * period, dt_sample apart) are from the symmetry the field imposes,
   * relative to max |G^T|, printed as symmetry_key */
  double (*symmetry_defect)(const double *G, int K, double omega, double dt_sample);
  const char *symmetry_key;
  int constant_parts; /* 1: print the spread of G^A_23 and G^S_11 (constant when the
                         swimmer turns rigidly with the field) */
} dipole_figure;

/* The whole program: command line, run, CSV, report and plot. Returns the
 * exit status. */
int dipole_main(int argc, char **argv, const dipole_figure *fig);

/* out = Q G Q^T for 3 x 3 matrices (row-major). */
void dipole_transform(const double Q[9], const double G[9], double out[9]);

/* max |G_ij| of a 3 x 3 matrix. */
double dipole_max_abs9(const double G[9]);

#endif
