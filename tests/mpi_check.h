/* The MPI tests' check (test_mpi_fluid.c, test_mpi_stepper.c): a failed
 * condition is counted and reported with the rank; main() sums the counts
 * over the ranks for its exit status. */
#ifndef MS_MPI_CHECK_H
#define MS_MPI_CHECK_H

#include <stdio.h>

static int rank, nranks, failures;

#define CHECK(cond, ...)                                             \
  do {                                                               \
    if (!(cond)) {                                                   \
      failures++;                                                    \
      fprintf(stderr, "rank %d: %s:%d: ", rank, __FILE__, __LINE__); \
      fprintf(stderr, __VA_ARGS__);                                  \
      fputc('\n', stderr);                                           \
    }                                                                \
  } while (0)

#endif
