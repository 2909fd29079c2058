/* Shared by every compilation unit of the library; never installed.
 * Internal functions carry the `ms__` prefix so that even the static library
 * puts nothing but ms_-prefixed names into a user's link. */
#ifndef MS_INTERNAL_H
#define MS_INTERNAL_H

#include <magswim/status.h>

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Messages that name the offending parameter or particle pair are kept in
 * the handle that failed; 200 characters hold any of them. */
#define MS_MSG_LEN 200

/* Formats a message into buf (of MS_MSG_LEN) and returns status, so a
 * failing path reads `return ms__fail(h->msg, MS_ERR_INVALID, "...", ...);`. */
ms_status ms__fail(char *buf, ms_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Copies src into a caller's buffer of len bytes (NULL or 0: nothing). */
void ms__copy_msg(char *dst, size_t len, const char *src);

/* OpenMP, when the build has it (meson option `openmp`): MS__OMP(parallel for)
 * expands to the pragma, or to nothing, so builds without OpenMP see no
 * unknown pragmas. ms__threads() is the team size a parallel region would
 * get (1 without OpenMP). */
#ifdef MS_HAVE_OPENMP
#include <omp.h>
#define MS__PRAGMA(x) _Pragma(#x)
#define MS__OMP(x) MS__PRAGMA(omp x)
static inline int ms__threads(void) { return omp_in_parallel() ? 1 : omp_get_max_threads(); }
#else
#define MS__OMP(x)
static inline int ms__threads(void) { return 1; }
#endif

/* Pair sums sum_{i<j} over [s, e) that add each pair to rows i and j, on
 * threads with the serial bits. f(ctx, i0, i1, j0, j1) must do the pairs
 * i < j with i in [i0, i1), j in [j0, j1), in ascending i then j. The pairs
 * are cut into K x K tiles and the upper-triangle tiles (I, J) run by
 * anti-diagonals I + J = d: the tiles of one anti-diagonal touch disjoint
 * rows (I and J), and every row receives its tiles in ascending order of the
 * other index, so each output element sees exactly the serial sequence of
 * additions, whatever the thread count or tiling. Serial below nmin rows.
 * K near (e - s) / 3: more tiles balance the threads better (the diagonal
 * tiles have half the pairs), each of the 2K - 1 anti-diagonals costs a
 * barrier (~1 us); a model of both puts the speed-up on 2 threads at 1.5
 * (32 rows) to 1.8 (>= 100 rows), and balance gains little beyond 12 tiles
 * per thread. */
typedef void ms__tile_fn(void *ctx, size_t i0, size_t i1, size_t j0, size_t j1);

static inline void ms__pair_tiles(size_t s, size_t e, size_t nmin, ms__tile_fn *f, void *ctx) {
  const size_t n = e - s;
  const int nt = n >= nmin ? ms__threads() : 1;
  if (nt <= 1) {
    f(ctx, s, e, s, e);
    return;
  }
  size_t K = n / 3 < 12 * (size_t)nt ? n / 3 : 12 * (size_t)nt;
  if (K < 2 * (size_t)nt) K = 2 * (size_t)nt;
  MS__OMP(parallel num_threads(nt))
  for (size_t d = 0; d < 2 * K - 1; d++) {
    size_t lo = d < K ? 0 : d - (K - 1);
    MS__OMP(for schedule(dynamic, 1))
    for (size_t I = lo; I <= d / 2; I++) {
      size_t J = d - I;
      f(ctx, s + I * n / K, s + (I + 1) * n / K, s + J * n / K, s + (J + 1) * n / K);
    }
  }
}

static inline int ms__finite3(const double v[3]) {
  return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static inline double ms__dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void ms__cross3(const double a[3], const double b[3], double out[3]) {
  double x = a[1] * b[2] - a[2] * b[1];
  double y = a[2] * b[0] - a[0] * b[2];
  double z = a[0] * b[1] - a[1] * b[0];
  out[0] = x;
  out[1] = y;
  out[2] = z;
}

static inline double ms__norm3(const double a[3]) { return sqrt(ms__dot3(a, a)); }

/* Index of the first non-finite entry of v[0..n), or n when all are finite. */
static inline size_t ms__first_nonfinite(const double *v, size_t n) {
  for (size_t k = 0; k < n; k++)
    if (!isfinite(v[k])) return k;
  return n;
}

static inline int ms__all_finite(const double *v, size_t n) {
  return ms__first_nonfinite(v, n) == n;
}

/* Generalised vectors (a_i, b_i) per particle at 6i..6i+5 (forces and
 * torques, velocities and rotation rates) from and to two 3n arrays. */
static inline void ms__pack6(size_t n, const double *a, const double *b, double *g) {
  for (size_t i = 0; i < n; i++)
    for (int k = 0; k < 3; k++) {
      g[6 * i + k] = a[3 * i + k];
      g[6 * i + 3 + k] = b[3 * i + k];
    }
}

static inline void ms__unpack6(size_t n, const double *g, double *a, double *b) {
  for (size_t i = 0; i < n; i++)
    for (int k = 0; k < 3; k++) {
      a[3 * i + k] = g[6 * i + k];
      b[3 * i + k] = g[6 * i + 3 + k];
    }
}

/* sum_k a[k] b[k], in ascending k. */
static inline double ms__dot(size_t n, const double *a, const double *b) {
  double s = 0.0;
  for (size_t k = 0; k < n; k++) s += a[k] * b[k];
  return s;
}

/* Seconds on a monotonic clock (profiles and timings). */
double ms__clock(void);

/* Largest deviation of a frame (rows t, p, q) from orthonormal and
 * right-handed: max over |R R^T - I| entries and |t x p - q|. */
double ms__frame_defect(const double axes[9]);

/* Largest frame defect a swimmer's axes or a restored checkpoint may have. */
#define MS_FRAME_TOL 1e-9

/* Gram-Schmidt: t normalised, p made orthogonal to t and normalised, q = t x p. */
void ms__orthonormalise(double axes[9]);

/* Rotates every axis of a frame by the rotation vector phi (Rodrigues), then
 * re-orthonormalises (Gram-Schmidt in the order t, p; q = t x p). */
void ms__rotate_frame(const double phi[3], const double in[9], double out[9]);

#endif
