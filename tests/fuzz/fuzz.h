/* Shared by the fuzz targets: a reader that turns fuzz bytes into values
 * (mostly from tables of interesting numbers, sometimes raw bit patterns,
 * so NaN, infinities, subnormals and huge values all occur), and the
 * invariant check that turns a broken contract into a crash the fuzzer
 * reports. Each target defines LLVMFuzzerInitialize and
 * LLVMFuzzerTestOneInput; replay.c drives them without libFuzzer. */
#ifndef MS_FUZZ_H
#define MS_FUZZ_H

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct fz {
  const uint8_t *p;
  size_t n;
} fz;

static inline uint8_t fz_u8(fz *f) {
  if (!f->n) return 0;
  f->n--;
  return *f->p++;
}

static inline uint32_t fz_u32(fz *f) {
  uint32_t v = 0;
  for (int k = 0; k < 4; k++) v = (v << 8) | fz_u8(f);
  return v;
}

/* A double: one control byte picks a table entry, a small multiple of 1/8,
 * or the next 8 bytes as a raw IEEE pattern. */
static inline double fz_double(fz *f) {
  static const double table[] = {
      0.0,     -0.0,    1.0,      -1.0,     2.385,   0.2,      6.0,     1e-3,    1e-12,
      0.1,     0.5,     1e-320,   DBL_MIN,  DBL_MAX, 1e200,    1e308,   -1e308,  NAN,
      INFINITY, -INFINITY, 1e6,   100.0,    1e-2,    3.0,      10.0,    15.0,    1e-10,
      0.4999,  0.5001,  2e-4,     6.2831853071795862, 1e-300, -2.385,  8.0,     40.0,
      1e-9,    4.0,     64.0,     1e9,      0.05};
  uint8_t c = fz_u8(f);
  if (c < 160) return table[c % (sizeof table / sizeof table[0])];
  if (c < 224) return (double)((int)c - 192) / 8.0;
  uint64_t bits = ((uint64_t)fz_u32(f) << 32) | fz_u32(f);
  double v;
  memcpy(&v, &bits, sizeof v);
  return v;
}

/* An int: table entries (limits and the library's boundaries) or raw. */
static inline int fz_int(fz *f) {
  static const int table[] = {0, 1, -1, 2, 3, 4, 5, 7, 8, 9, 10, 15, 16, 200, 201, 500,
                              100000, 100001, INT_MAX, INT_MIN, 64, 63, 12};
  uint8_t c = fz_u8(f);
  if (c < 200) return table[c % (sizeof table / sizeof table[0])];
  return (int)fz_u32(f);
}

/* Strict mode also fails on a success that carries a non-finite result.
 * It is on by default now that the library refuses such inputs (the cases
 * found are replayed from regressions/); MS_FUZZ_STRICT=0 turns it off. */
static inline int fz_strict(void) {
  const char *s = getenv("MS_FUZZ_STRICT");
  return !(s && s[0] == '0');
}

/* A broken contract: print it and abort, which libFuzzer and replay.c
 * report as a crash with the input saved. */
#define FZ_REQUIRE(cond, ...)                                            \
  do {                                                                   \
    if (!(cond)) {                                                       \
      fprintf(stderr, "fuzz invariant broken at %s:%d: ", __FILE__, __LINE__); \
      fprintf(stderr, __VA_ARGS__);                                      \
      fprintf(stderr, "\n");                                             \
      abort();                                                           \
    }                                                                    \
  } while (0)

static inline int fz_all_finite(const double *v, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

#endif
