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
