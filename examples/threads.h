/* The examples' thread defaults, unless the user chose counts
 * (OPENBLAS_NUM_THREADS, OMP_NUM_THREADS). OpenBLAS's threads spin on every
 * call: on a busy machine two of them were slower than one at every scene
 * size measured, 1.9 to 4.5 times from 16 to 128 particles and 1.2 times at
 * 256; on two idle cores two were slower up to 64 particles (1.1 to 1.4
 * times) and faster from 128 (1.17 times at 128, 1.35 at 256)
 * (docs/performance.md, "OpenBLAS threads"). So a second BLAS thread goes
 * only to scenes of 128 particles (8 swimmers) and more, and only when the
 * 1-minute load leaves a core idle. The library's OpenMP kernels gain on
 * idle cores (1.5x for a periodic solve on two) but their waiting threads
 * spin too, a busy core stalls every barrier, and a sweep's worker
 * processes would each start a team on every core: one OpenMP thread. */
#ifndef EXAMPLES_THREADS_H
#define EXAMPLES_THREADS_H

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

void openblas_set_num_threads(int num_threads);

/* Scenes of at least this many particles get two BLAS threads on a machine
 * with a core to spare. */
#define EX_BLAS_TWO_THREADS_PARTICLES 128

/* 1 when the 1-minute load leaves a core idle (Linux /proc/loadavg; 0 when
 * it cannot be read). */
static inline int ex_core_to_spare(void) {
  long cores = sysconf(_SC_NPROCESSORS_ONLN);
  double load = 0;
  FILE *f = fopen("/proc/loadavg", "r");
  if (!f) return 0;
  int ok = fscanf(f, "%lf", &load) == 1;
  fclose(f);
  return ok && cores >= 2 && load + 1 <= (double)cores;
}

/* BLAS threads for a scene of n_particles (see the note at the top). */
static inline int ex_blas_threads_for(size_t n_particles) {
  return n_particles >= EX_BLAS_TWO_THREADS_PARTICLES && ex_core_to_spare() ? 2 : 1;
}

static inline void ex_default_threads_for(size_t n_particles) {
  if (!getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(ex_blas_threads_for(n_particles));
#ifdef _OPENMP
  if (!getenv("OMP_NUM_THREADS")) omp_set_num_threads(1);
#endif
}

/* For programs whose scenes are small (benchmarks of one swimmer's parts). */
static inline void ex_default_threads(void) { ex_default_threads_for(0); }

#endif
