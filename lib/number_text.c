/* Numbers as text; see number_text.h.
 *
 * ms__g17: x = m 2^q (m the 53-bit significand). Seventeen significant
 * digits are N = round(x 10^k) with 10^16 <= N < 10^17, k = 16 - e, e the
 * decimal exponent. For 1e-6 <= |x| < 1e17, k lies in 0..22, so
 * m 10^k < 2^53 10^22 < 2^127 and 2^q is a shift of at most 72 bits: N and
 * the discarded remainder are exact in 128-bit integers, and rounding half
 * to even on them is what a correctly rounding printf does in the default
 * rounding mode. The digits are then laid out as %g lays them out. */
#include "number_text.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const uint64_t pow10_u64[20] = {1ull,
                                       10ull,
                                       100ull,
                                       1000ull,
                                       10000ull,
                                       100000ull,
                                       1000000ull,
                                       10000000ull,
                                       100000000ull,
                                       1000000000ull,
                                       10000000000ull,
                                       100000000000ull,
                                       1000000000000ull,
                                       10000000000000ull,
                                       100000000000000ull,
                                       1000000000000000ull,
                                       10000000000000000ull,
                                       100000000000000000ull,
                                       1000000000000000000ull,
                                       10000000000000000000ull};

size_t ms__u64_text(uint64_t v, char *out) {
  char d[20];
  size_t n = 0;
  do {
    d[n++] = (char)('0' + v % 10);
    v /= 10;
  } while (v);
  for (size_t i = 0; i < n; i++) out[i] = d[n - 1 - i];
  return n;
}

/* The 17 digits d[0..16] of |x| = 0.d * 10^(e+1) in %.17g's layout, with
 * the sign; trailing zeros of the fraction dropped as %g drops them. */
static size_t layout(int neg, const char d[17], int e, char *out) {
  size_t n = 0, nd = 17;
  while (nd > 1 && d[nd - 1] == '0') nd--;
  if (neg) out[n++] = '-';
  if (e >= -4 && e < 17) {
    if (e >= 0) {
      for (int i = 0; i <= e; i++) out[n++] = d[i]; /* zeros past nd are d's own */
      if (nd > (size_t)e + 1) {
        out[n++] = '.';
        for (size_t i = (size_t)e + 1; i < nd; i++) out[n++] = d[i];
      }
    } else {
      out[n++] = '0';
      out[n++] = '.';
      for (int i = -1; i > e; i--) out[n++] = '0';
      for (size_t i = 0; i < nd; i++) out[n++] = d[i];
    }
  } else {
    out[n++] = d[0];
    if (nd > 1) {
      out[n++] = '.';
      for (size_t i = 1; i < nd; i++) out[n++] = d[i];
    }
    out[n++] = 'e';
    out[n++] = e < 0 ? '-' : '+';
    unsigned a = (unsigned)(e < 0 ? -e : e);
    if (a < 10) out[n++] = '0';
    n += ms__u64_text(a, out + n);
  }
  out[n] = '\0';
  return n;
}

/* printf's "%.17g" with the C locale's '.' whatever LC_NUMERIC says (a
 * program that set a locale with a decimal comma would otherwise write
 * files no reader parses): the digits, signs, exponent and the letters of
 * inf and nan are kept, any other run of bytes is the radix and becomes '.'. */
static size_t g17_printf(double x, char *out) {
  char tmp[64];
  int r = snprintf(tmp, sizeof tmp, "%.17g", x);
  if (r <= 0 || (size_t)r >= sizeof tmp) {
    out[0] = '\0';
    return 0;
  }
  size_t n = 0;
  for (size_t i = 0; tmp[i] && n + 1 < MS__G17_LEN;) {
    char c = tmp[i];
    if ((c >= '0' && c <= '9') || c == '-' || c == '+' || (c >= 'a' && c <= 'z') ||
        (c >= 'A' && c <= 'Z')) {
      out[n++] = c;
      i++;
    } else {
      out[n++] = '.';
      while (tmp[i] && !(tmp[i] >= '0' && tmp[i] <= '9')) i++;
    }
  }
  out[n] = '\0';
  return n;
}

#if defined(__SIZEOF_INT128__)
__extension__ typedef unsigned __int128 ms__u128;

/* floor(|x| 10^k) into *N, and how the discarded part compares with one
 * half: -1 below, 0 equal, 1 above. */
static int scaled(uint64_t m, int q, int k, ms__u128 *N) {
  ms__u128 p10 = k <= 19 ? (ms__u128)pow10_u64[k] : (ms__u128)pow10_u64[19] * pow10_u64[k - 19];
  if (q >= 0) {
    *N = ((ms__u128)m << q) * p10;
    return -1;
  }
  ms__u128 P = (ms__u128)m * p10;
  const int s = -q;
  *N = P >> s;
  ms__u128 rem = P & ((((ms__u128)1) << s) - 1), half = ((ms__u128)1) << (s - 1);
  return rem < half ? -1 : rem > half;
}

size_t ms__g17(double x, char *out) {
  double ax = fabs(x);
  if (ax == 0) { /* "0" or "-0": a good part of a frame (axes, planar runs) */
    size_t n = 0;
    if (signbit(x)) out[n++] = '-';
    out[n++] = '0';
    out[n] = '\0';
    return n;
  }
  if (!(ax >= 1e-6 && ax < 1e17)) return g17_printf(x, out); /* and inf, nan */
  uint64_t bits;
  memcpy(&bits, &x, sizeof bits);
  const int bexp = (int)((bits >> 52) & 0x7ff); /* normal here: ax >= 1e-6 */
  const uint64_t m = (bits & ((1ull << 52) - 1)) | (1ull << 52);
  const int q = bexp - 1075, E = bexp - 1023; /* x = m 2^q, 2^E <= ax < 2^(E+1) */
  /* e_est = floor(E log10 2) <= e = floor(log10 ax) <= e_est + 1 */
  const int e_est = (int)floor(E * 0.30102999566398120);
  int k = 16 - e_est;
  if (k < 0 || k > 22) return g17_printf(x, out);
  ms__u128 N;
  int half = scaled(m, q, k, &N);
  if (N >= pow10_u64[17]) { /* e = e_est + 1 */
    if (--k < 0) return g17_printf(x, out);
    half = scaled(m, q, k, &N);
  }
  uint64_t n = (uint64_t)N;
  if (half > 0 || (half == 0 && (n & 1))) n++;
  int e = 16 - k;
  if (n == pow10_u64[17]) { /* rounded up to the next power of ten */
    n = pow10_u64[16];
    e++;
  }
  char d[17];
  for (int i = 16; i >= 0; i--) {
    d[i] = (char)('0' + n % 10);
    n /= 10;
  }
  return layout(bits >> 63, d, e, out);
}
#else
size_t ms__g17(double x, char *out) { return g17_printf(x, out); }
#endif

size_t ms__base64(const void *data, size_t n, char *out) {
  static const char abc[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const unsigned char *b = data;
  size_t o = 0, i = 0;
  for (; i + 3 <= n; i += 3) {
    uint32_t v = (uint32_t)b[i] << 16 | (uint32_t)b[i + 1] << 8 | b[i + 2];
    out[o++] = abc[v >> 18];
    out[o++] = abc[(v >> 12) & 63];
    out[o++] = abc[(v >> 6) & 63];
    out[o++] = abc[v & 63];
  }
  if (i < n) {
    uint32_t v = (uint32_t)b[i] << 16 | (i + 1 < n ? (uint32_t)b[i + 1] << 8 : 0);
    out[o++] = abc[v >> 18];
    out[o++] = abc[(v >> 12) & 63];
    out[o++] = i + 1 < n ? abc[(v >> 6) & 63] : '=';
    out[o++] = '=';
  }
  return o;
}
