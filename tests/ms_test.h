/* Test helpers shared by the unit test programs. Debian's cmocka 1.1.5 has
 * no double-precision assert (its float assert casts to float), so this file
 * supplies one that prints both values and treats NaN as a failure. */
#ifndef MS_TEST_H
#define MS_TEST_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Passes when |got - want| <= atol + rtol * |want|; fails on NaN or Inf in
 * either value, printing both values, the difference and the bound. */
static inline void ms_check_close(double got, double want, double rtol, double atol,
                                  const char *expr, const char *file, int line) {
  double diff = fabs(got - want);
  double bound = atol + rtol * fabs(want);
  if (!isfinite(got) || !isfinite(want) || !(diff <= bound)) {
    print_error("%s: got %.17g, want %.17g, |diff| %.3g > bound %.3g (rtol %.3g, atol %.3g)\n",
                expr, got, want, diff, bound, rtol, atol);
    _fail(file, line);
  }
}

#define assert_close(got, want, rtol, atol) \
  ms_check_close((got), (want), (rtol), (atol), #got, __FILE__, __LINE__)

/* Asserts a status equals the expected one, printing both names. */
#define assert_status(got, want)                                                     \
  do {                                                                               \
    ms_status ms_got_ = (got);                                                       \
    ms_status ms_want_ = (want);                                                     \
    if (ms_got_ != ms_want_) {                                                       \
      print_error("%s: got %s, want %s\n", #got, ms_status_name(ms_got_),           \
                  ms_status_name(ms_want_));                                         \
      _fail(__FILE__, __LINE__);                                                     \
    }                                                                                \
  } while (0)

/* A diagnostic line in the test log; the "# " prefix keeps it a TAP comment. */
#define test_note(...)        \
  do {                        \
    printf("# ");             \
    printf(__VA_ARGS__);      \
    fflush(stdout);           \
  } while (0)

/* A small deterministic generator (xorshift64*) so property tests are
 * reproducible without global state. */
typedef struct ms_rng {
  uint64_t s;
} ms_rng;

static inline double ms_rng_uniform(ms_rng *r) {
  r->s ^= r->s >> 12;
  r->s ^= r->s << 25;
  r->s ^= r->s >> 27;
  return (double)((r->s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

/* Uniform in [lo, hi). */
static inline double ms_rng_range(ms_rng *r, double lo, double hi) {
  return lo + (hi - lo) * ms_rng_uniform(r);
}

#endif
