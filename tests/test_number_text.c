/* The trajectory files' number text (lib/number_text.c) against the C
 * library: ms__g17 must write what printf's "%.17g" writes, byte for byte,
 * and strtod must give the same double back, bit for bit, over random bit
 * patterns (every exponent, subnormals, inf, nan), random values of the
 * integer fast path's range, exact halfway cases (where rounding to even
 * decides) and the edges of the fast path. Integers against "%llu", base64
 * against RFC 4648's vectors and a decoder. */
#include "ms_test.h"

#include "comma_locale.h"
#include "number_text.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* xorshift64*: the same sequence on every run and platform */
static uint64_t next(uint64_t *s) {
  *s ^= *s >> 12;
  *s ^= *s << 25;
  *s ^= *s >> 27;
  return *s * 2685821657736338717ull;
}

typedef struct tally {
  size_t checked, fast;
} tally;

/* One double: the same text as printf, and the same bits back. */
static void check(double x, tally *t) {
  char mine[MS__G17_LEN], ref[MS__G17_LEN];
  memset(mine, 'x', sizeof mine);
  size_t n = ms__g17(x, mine);
  int r = snprintf(ref, sizeof ref, "%.17g", x);
  if (r < 0 || n != (size_t)r || memcmp(mine, ref, n + 1) != 0) {
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    print_error("x = %a (bits %016llx): ms__g17 '%.*s' (%zu), printf '%s'\n", x,
                (unsigned long long)b, (int)n, mine, n, ref);
    fail();
  }
  if (!isnan(x)) {
    double back = strtod(mine, NULL);
    if (memcmp(&back, &x, sizeof x) != 0) {
      print_error("'%s' reads back as %a, not %a\n", mine, back, x);
      fail();
    }
  }
  t->checked++;
  double ax = fabs(x);
  if (ax >= 1e-6 && ax < 1e17) t->fast++;
}

static double from_bits(uint64_t b) {
  double x;
  memcpy(&x, &b, sizeof x);
  return x;
}

static void test_random_bits(void **state) {
  (void)state;
  /* all 2^64 patterns equally: mostly huge and tiny exponents, so these
   * exercise the fallback, the subnormals and the non-finite values */
  uint64_t s = 0x9e3779b97f4a7c15ull;
  tally t = {0, 0};
  for (int i = 0; i < 200000; i++) check(from_bits(next(&s)), &t);
  /* subnormals and their neighbourhood */
  for (int i = 0; i < 20000; i++) check(from_bits(next(&s) >> 12 | (next(&s) & 1) << 63), &t);
  print_message("# %zu random bit patterns, %zu in the integer path\n", t.checked, t.fast);
}

static void test_fast_range(void **state) {
  (void)state;
  /* log-uniform over the integer path's range and a decade either side:
   * every significand bit pattern at every binary exponent of the range */
  uint64_t s = 12345;
  tally t = {0, 0};
  for (int i = 0; i < 1000000; i++) {
    double u = (double)(next(&s) >> 11) / 9007199254740992.0; /* [0, 1) */
    double x = pow(10.0, -7.0 + 25.0 * u);
    if (next(&s) & 1) x = -x;
    /* the value's own random significand, not pow's rounding pattern */
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    b = (b & ~((1ull << 52) - 1)) | (next(&s) >> 12);
    check(from_bits(b), &t);
  }
  print_message("# %zu values of 1e-7 .. 1e18, %zu in the integer path\n", t.checked, t.fast);
  assert_true(t.fast > t.checked / 2);
}

static void test_halfway(void **state) {
  (void)state;
  /* x = J / 2^(k+1), J odd: x 10^k = J 5^k / 2 is an integer plus one
   * half exactly, so the 17th digit is decided by rounding half to even.
   * J runs over the odd numbers below 2^53 that put J 5^k / 2 in
   * [1e16, 1e17) (17 digits), for each k that has any. */
  uint64_t s = 777;
  tally t = {0, 0};
  int ks = 0;
  for (int k = 1; k <= 22; k++) {
    double p5 = pow(5.0, k);
    double lo = 2e16 / p5, hi = fmin(2e17 / p5, 9007199254740991.0);
    if (!(lo < hi) || hi < 1) continue;
    ks++;
    for (int i = 0; i < 2000; i++) {
      double u = (double)(next(&s) >> 11) / 9007199254740992.0;
      uint64_t J = (uint64_t)(lo + u * (hi - lo)) | 1;
      if (J > 9007199254740991ull) J = 9007199254740991ull;
      check(ldexp((double)J, -(k + 1)), &t);
      check(-ldexp((double)J, -(k + 1)), &t);
    }
  }
  print_message("# %zu halfway cases over %d decimal scales\n", t.checked, ks);
  assert_true(ks >= 10);
  assert_int_equal(t.fast, t.checked);
}

static void test_edges(void **state) {
  (void)state;
  tally t = {0, 0};
  const double fixed[] = {0.0,     -0.0,     1.0,      -1.0,    0.1,     0.5,     2.0 / 3.0,
                          M_PI,    1e-6,     1e-5,     1e-4,    1e-3,    1e15,    1e16,
                          1e17,    9e15,     0x1p52,   0x1p53,  0x1p53 + 2, 0x1p-20, 0x1p-19,
                          DBL_MAX, DBL_MIN,  DBL_TRUE_MIN, DBL_EPSILON, INFINITY, -INFINITY, NAN,
                          123456789012345678.0, 0.30000000000000004, 99999999999999999.0};
  for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) check(fixed[i], &t);
  /* each power of ten from 1e-8 to 1e18 and its neighbours, where the
   * decimal exponent and the fixed/exponent layout change */
  for (int p = -8; p <= 18; p++) {
    double x = pow(10.0, p);
    double y = x;
    for (int j = 0; j < 4; j++) y = nextafter(y, 0.0);
    for (int j = 0; j < 9; j++, y = nextafter(y, INFINITY)) {
      check(y, &t);
      check(-y, &t);
    }
  }
  /* small integers, binary fractions and their thirds */
  for (int i = 1; i <= 20000; i++) {
    check((double)i, &t);
    check(i / 8.0, &t);
    check(i / 3.0, &t);
  }
}

static void test_integers(void **state) {
  (void)state;
  uint64_t s = 99;
  const uint64_t edge[] = {0, 1, 9, 10, 99, 100, UINT32_MAX, (uint64_t)UINT32_MAX + 1, UINT64_MAX};
  for (size_t i = 0; i < sizeof edge / sizeof edge[0] + 100000; i++) {
    uint64_t v = i < sizeof edge / sizeof edge[0] ? edge[i] : next(&s) >> (next(&s) % 64);
    char mine[24], ref[24];
    size_t n = ms__u64_text(v, mine);
    mine[n] = '\0';
    snprintf(ref, sizeof ref, "%llu", (unsigned long long)v);
    assert_string_equal(mine, ref);
  }
}

static int b64_value(char c) {
  const char *abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const char *p = strchr(abc, c);
  return c && p ? (int)(p - abc) : -1;
}

static void test_base64(void **state) {
  (void)state;
  /* RFC 4648, section 10 */
  const char *in[] = {"", "f", "fo", "foo", "foob", "fooba", "foobar"};
  const char *want[] = {"", "Zg==", "Zm8=", "Zm9v", "Zm9vYg==", "Zm9vYmE=", "Zm9vYmFy"};
  char out[64];
  for (int i = 0; i < 7; i++) {
    size_t n = ms__base64(in[i], strlen(in[i]), out);
    assert_int_equal(n, ms__base64_len(strlen(in[i])));
    out[n] = '\0';
    assert_string_equal(out, want[i]);
  }
  /* random bytes of every length up to 200 decode back */
  uint64_t s = 5;
  unsigned char bytes[200], back[200];
  char text[280];
  for (size_t len = 0; len <= sizeof bytes; len++) {
    for (size_t i = 0; i < len; i++) bytes[i] = (unsigned char)next(&s);
    size_t n = ms__base64(bytes, len, text);
    assert_int_equal(n, ms__base64_len(len));
    size_t m = 0;
    for (size_t i = 0; i < n; i += 4) {
      int v[4];
      for (int j = 0; j < 4; j++) v[j] = text[i + j] == '=' ? 0 : b64_value(text[i + j]);
      for (int j = 0; j < 4; j++) assert_true(v[j] >= 0);
      uint32_t w = (uint32_t)v[0] << 18 | (uint32_t)v[1] << 12 | (uint32_t)v[2] << 6 | (uint32_t)v[3];
      for (int j = 0; j < 3 && m < len; j++) back[m++] = (unsigned char)(w >> (16 - 8 * j));
    }
    assert_int_equal(m, len);
    assert_memory_equal(back, bytes, len);
  }
}

static void test_decimal_comma_locale(void **state) {
  (void)state;
  /* a program that sets a locale with a decimal comma: the text is still
   * the C locale's (every reader of the files parses '.') on both paths,
   * the integer one and printf's */
  enum { NV = 20000 };
  static double v[NV];
  static char ref[NV][MS__G17_LEN];
  const double fixed[] = {0.5, -1234.5678, 1e-7, -2.5e-5, 1e-300, 1.5e300, DBL_TRUE_MIN,
                          123456789012345678.0, 0.0, -0.0, INFINITY, -INFINITY, NAN};
  const size_t nf = sizeof fixed / sizeof fixed[0];
  uint64_t s = 31;
  for (size_t i = 0; i < NV; i++) {
    v[i] = i < nf ? fixed[i] : i % 2 ? from_bits(next(&s)) : ldexp((double)next(&s), -80);
    snprintf(ref[i], MS__G17_LEN, "%.17g", v[i]); /* in the C locale */
  }
  char dir[64];
  if (!tf_comma_locale(dir)) {
    tf_comma_locale_end(dir);
    print_message("# no locale with a decimal comma here (none installed, localedef failed)\n");
    skip();
  }
  char probe[16];
  snprintf(probe, sizeof probe, "%.1f", 0.5);
  assert_string_not_equal(probe, "0.5"); /* the locale is in force */
  size_t differ = 0;
  for (size_t i = 0; i < NV; i++) {
    char mine[MS__G17_LEN], theirs[MS__G17_LEN];
    ms__g17(v[i], mine);
    snprintf(theirs, sizeof theirs, "%.17g", v[i]);
    if (strcmp(theirs, ref[i]) != 0) differ++;
    if (strcmp(mine, ref[i]) != 0) {
      tf_comma_locale_end(dir);
      print_error("x = %a in %s: ms__g17 '%s', the C locale's '%s'\n", v[i], probe, mine, ref[i]);
      fail();
    }
  }
  tf_comma_locale_end(dir);
  print_message("# %d values, %zu of which printf writes otherwise in that locale\n", (int)NV,
                differ);
  assert_true(differ > NV / 2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_random_bits), cmocka_unit_test(test_fast_range),
      cmocka_unit_test(test_halfway),     cmocka_unit_test(test_edges),
      cmocka_unit_test(test_integers),    cmocka_unit_test(test_base64),
      cmocka_unit_test(test_decimal_comma_locale),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
