/* Small helpers used by several units. */
#include "internal.h"

#include <time.h>

ms_status ms__fail(char *buf, ms_status status, const char *fmt, ...) {
  if (buf) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, MS_MSG_LEN, fmt, ap);
    va_end(ap);
  }
  return status;
}

void ms__copy_msg(char *dst, size_t len, const char *src) {
  if (!dst || len == 0) return;
  snprintf(dst, len, "%s", src);
}

double ms__frame_defect(const double axes[9]) {
  double worst = 0.0;
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      double d = ms__dot3(axes + 3 * i, axes + 3 * j) - (i == j ? 1.0 : 0.0);
      if (!(fabs(d) <= worst)) worst = fabs(d); /* NaN propagates as worst */
    }
  }
  double tp[3];
  ms__cross3(axes, axes + 3, tp);
  for (int k = 0; k < 3; k++) {
    double d = fabs(tp[k] - axes[6 + k]);
    if (!(d <= worst)) worst = d;
  }
  return worst;
}

double ms__clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void ms__orthonormalise(double a[9]) {
  double n = ms__norm3(a);
  for (int k = 0; k < 3; k++) a[k] /= n;
  double d = ms__dot3(a, a + 3);
  for (int k = 0; k < 3; k++) a[3 + k] -= d * a[k];
  n = ms__norm3(a + 3);
  for (int k = 0; k < 3; k++) a[3 + k] /= n;
  ms__cross3(a, a + 3, a + 6);
}

void ms__rotate_frame(const double phi[3], const double in[9], double out[9]) {
  double th = ms__norm3(phi);
  /* Rodrigues: v' = v + s (phi x v) + c phi x (phi x v), with s = sin(th)/th
   * and c = (1 - cos th)/th^2, by series below th = 1e-4 (error < th^4/120) */
  double sc, cc;
  if (th < 1e-4) {
    sc = 1 - th * th / 6;
    cc = 0.5 - th * th / 24;
  } else {
    sc = sin(th) / th;
    cc = (1 - cos(th)) / (th * th);
  }
  for (int r = 0; r < 3; r++) {
    double c1[3], c2[3];
    ms__cross3(phi, in + 3 * r, c1);
    ms__cross3(phi, c1, c2);
    for (int k = 0; k < 3; k++) out[3 * r + k] = in[3 * r + k] + sc * c1[k] + cc * c2[k];
  }
  ms__orthonormalise(out);
}
