/* The examples' thread defaults: one OpenBLAS thread and one OpenMP thread
 * unless the user chose counts (OPENBLAS_NUM_THREADS, OMP_NUM_THREADS).
 * OpenBLAS's threads spin on every call, which on matrices of a hundred
 * rows costs far more than it saves (a period of the default swimmer took
 * 23 s instead of 2.7 s on two busy cores); the library's OpenMP kernels
 * gain on idle cores (1.5x for a periodic solve on two) but their waiting
 * threads spin too, a busy core stalls every barrier, and a sweep's worker
 * processes would each start a team on every core. Threads are opt-in. */
#ifndef EXAMPLES_THREADS_H
#define EXAMPLES_THREADS_H

#include <stdlib.h>

#ifdef _OPENMP
#include <omp.h>
#endif

void openblas_set_num_threads(int num_threads);

static inline void ex_default_threads(void) {
  if (!getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(1);
#ifdef _OPENMP
  if (!getenv("OMP_NUM_THREADS")) omp_set_num_threads(1);
#endif
}

#endif
