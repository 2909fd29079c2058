/* Scenes of swimmer-like groups of particles for the tests of the far
 * fields between groups (test_fcm_far.c, test_mag_far.c). */
#ifndef MS_GROUP_SCENES_H
#define MS_GROUP_SCENES_H

#include "internal.h"
#include "ms_test.h"

#include <stdlib.h>

/* Swimmer-like groups: 15 beads of radius 1 2.2 apart on a line and a
 * sphere of radius 6 beyond the last (the default swimmer, straight),
 * centred on lattice sites `spacing` apart (jittered), random directions,
 * random forces, torques and stresslets. */
typedef struct scene {
  size_t n, ng;
  double *pos, *rad, *F, *T, *S;
  int *group;
} scene;

static inline void scene_make(scene *s, int side, double spacing, double jitter, uint64_t seed) {
  ms_rng rng = {seed};
  s->ng = (size_t)(side * side * side);
  s->n = 16 * s->ng;
  s->pos = malloc(3 * s->n * sizeof(double));
  s->rad = malloc(s->n * sizeof(double));
  s->F = malloc(3 * s->n * sizeof(double));
  s->T = malloc(3 * s->n * sizeof(double));
  s->S = malloc(5 * s->n * sizeof(double));
  s->group = malloc(s->n * sizeof(int));
  size_t i = 0;
  for (int gx = 0; gx < side; gx++)
    for (int gy = 0; gy < side; gy++)
      for (int gz = 0; gz < side; gz++) {
        double c[3] = {gx * spacing, gy * spacing, gz * spacing}, e[3];
        for (int k = 0; k < 3; k++) c[k] += ms_rng_range(&rng, -jitter, jitter);
        do {
          for (int k = 0; k < 3; k++) e[k] = ms_rng_range(&rng, -1, 1);
        } while (ms__dot3(e, e) > 1 || ms__dot3(e, e) < 0.1);
        double en = ms__norm3(e);
        for (int k = 0; k < 3; k++) e[k] /= en;
        for (int b = 0; b < 16; b++, i++) {
          double off = b < 15 ? 2.2 * (b - 7) : 2.2 * 7 + 7.2;
          for (int k = 0; k < 3; k++) s->pos[3 * i + k] = c[k] + (off - 5) * e[k];
          s->rad[i] = b < 15 ? 1.0 : 6.0;
          s->group[i] = (int)(i / 16);
        }
      }
  for (size_t k = 0; k < 3 * s->n; k++) {
    s->F[k] = ms_rng_range(&rng, -1, 1);
    s->T[k] = ms_rng_range(&rng, -1, 1);
  }
  for (size_t k = 0; k < 5 * s->n; k++) s->S[k] = ms_rng_range(&rng, -1, 1);
}

static inline void scene_free(scene *s) {
  free(s->pos);
  free(s->rad);
  free(s->F);
  free(s->T);
  free(s->S);
  free(s->group);
}

#endif
