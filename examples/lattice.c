/* The benchmarks' jittered lattice of swimmers (lattice.h). */
#include "lattice.h"

#include <math.h>

/* A linear congruential generator: the same numbers on every machine. */
static double uniform(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

int ex_lattice_swimmers(const ms_swimmer_params *sp, int S, double spacing, double L,
                        unsigned long long seed, ms_swimmer **sw) {
  int side = 1;
  while (side * side * side < S) side++;
  unsigned long long rng = seed;
  for (int k = 0; k < S; k++) {
    double c[3] = {(k % side) * spacing * L, (k / side % side) * spacing * L,
                   (double)(k / (side * side)) * spacing * L};
    for (int e = 0; e < 3; e++) c[e] += (uniform(&rng) - 0.5) * 0.2 * L;
    double a = (uniform(&rng) - 0.5) * 0.4;
    double frame[9] = {cos(a), sin(a), 0, -sin(a), cos(a), 0, 0, 0, 1};
    if (ms_swimmer_create(sp, &sw[k]) != MS_OK) return k;
    if (ms_swimmer_place(sw[k], c, frame) != MS_OK) {
      ms_swimmer_destroy(sw[k]);
      sw[k] = NULL;
      return k;
    }
  }
  return -1;
}
