/* Numbers as text for the trajectory files, fast: doubles exactly as
 * printf's "%.17g" writes them (so a reader gets the same double back, bit
 * for bit), integers in decimal, bytes in base64. */
#ifndef MS_NUMBER_TEXT_H
#define MS_NUMBER_TEXT_H

#include <stddef.h>
#include <stdint.h>

/* Room a double's text needs, with its NUL ("-2.2250738585072014e-308" is 24). */
#define MS__G17_LEN 32

/* Writes x as snprintf(out, MS__G17_LEN, "%.17g", x) would, byte for byte,
 * and returns its length. Exact integer arithmetic for 1e-6 <= |x| < 1e17,
 * zero written directly, the C library's printf for the rest (tiny, huge,
 * subnormal, inf, nan). The radix is '.' in every locale. */
size_t ms__g17(double x, char *out);

/* Writes v in decimal (at most 20 characters, no NUL); returns the length. */
size_t ms__u64_text(uint64_t v, char *out);

/* Characters base64 takes for n bytes (padded to a multiple of 4). */
static inline size_t ms__base64_len(size_t n) { return (n + 2) / 3 * 4; }

/* Writes n bytes as base64 (RFC 4648, padded, no line breaks) into out,
 * which holds ms__base64_len(n) characters; returns that length. */
size_t ms__base64(const void *data, size_t n, char *out);

#endif
