/* The periodic benchmarks' scenes (periodic_scenes.h). */
#include "periodic_scenes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

double ex_urand(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) * (1.0 / 9007199254740992.0);
}

ms_fluid_params ex_periodic_params(ms_fcm_level level, const double box[3], double tol) {
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = MS_FLUID_PERIODIC;
  p.level = level;
  p.stresslet_tol = 1e-6;
  p.stresslet_iter_max = 1000;
  for (int d = 0; d < 3; d++) p.box[d] = box[d];
  p.grid_tol = tol;
  return p;
}

void ex_susp_free(ex_susp *u) {
  free(u->rad);
  free(u->Y);
  free(u->F);
  free(u->T);
  free(u->V);
  free(u->O);
  free(u->S);
  memset(u, 0, sizeof *u);
}

int ex_susp_make(ex_susp *u, size_t n, double phi, unsigned long long seed) {
  memset(u, 0, sizeof *u);
  u->n = n;
  double L = cbrt((double)n * 4 * M_PI / 3 / phi);
  u->box[0] = u->box[1] = u->box[2] = L;
  u->rad = malloc(n * sizeof(double));
  u->Y = malloc(3 * n * sizeof(double));
  u->F = malloc(3 * n * sizeof(double));
  u->T = malloc(3 * n * sizeof(double));
  u->V = malloc(3 * n * sizeof(double));
  u->O = malloc(3 * n * sizeof(double));
  u->S = calloc(9 * n, sizeof(double));
  if (!u->rad || !u->Y || !u->F || !u->T || !u->V || !u->O || !u->S) {
    ex_susp_free(u);
    return 0;
  }
  unsigned long long rs = seed;
  for (size_t i = 0; i < n; i++) {
    u->rad[i] = 1;
    for (int k = 0; k < 3; k++) {
      u->Y[3 * i + k] = L * ex_urand(&rs);
      u->F[3 * i + k] = ex_urand(&rs) - 0.5;
      u->T[3 * i + k] = ex_urand(&rs) - 0.5;
    }
  }
  return 1;
}

void ex_random_config(unsigned long long *rs, size_t n, const double *rad, const double box[3],
                      double *Y) {
  for (size_t i = 0; i < n; i++) {
    for (int tries = 0; tries < 1000; tries++) {
      for (int d = 0; d < 3; d++) Y[3 * i + d] = box[d] * ex_urand(rs);
      int ok = 1;
      for (size_t j = 0; j < i && ok; j++) {
        double r2 = 0;
        for (int d = 0; d < 3; d++) {
          double x = Y[3 * i + d] - Y[3 * j + d];
          x -= box[d] * round(x / box[d]);
          r2 += x * x;
        }
        ok = r2 > pow(0.6 * (rad[i] + rad[j]), 2);
      }
      if (ok) break;
    }
  }
}
