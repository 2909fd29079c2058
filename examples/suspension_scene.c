/* Where the suspension's swimmers start, and how close they come; see
 * suspension.h. */
#include "suspension.h"

#include <math.h>
#include <stdio.h>

enum { PLACE_TRIES = 2000 };

double susp_region_size(const susp_layout *l) {
  double volume = (double)l->n / l->density; /* in L^3 */
  return l->region == SUSP_SPHERE ? cbrt(3 * volume / (4 * M_PI)) : cbrt(volume);
}

static double dist2(const double a[3], const double b[3], double box) {
  double d[3];
  susp_separation(a, b, box, d);
  return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* A point uniform in the region (size in a). */
static void random_point(susp_rng *r, susp_region region, double size, double x[3]) {
  if (region == SUSP_BOX) {
    for (int k = 0; k < 3; k++) x[k] = (susp_rng_uniform(r) - 0.5) * size;
    return;
  }
  double r2;
  do {
    for (int k = 0; k < 3; k++) x[k] = (2 * susp_rng_uniform(r) - 1) * size;
    r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  } while (r2 > size * size);
}

void susp_draw_axes(const susp_layout *l, double *axis) {
  susp_rng rng = {l->seed};
  const double minus_x[3] = {-1, 0, 0};
  for (size_t i = 0; i < l->n; i++) susp_random_direction(&rng, minus_x, l->spread, axis + 3 * i);
}

void susp_straight_path(size_t np, const double *along, const double b[3], double *x) {
  for (size_t k = 0; k < np; k++)
    for (int a = 0; a < 3; a++) x[3 * k + a] = along[k] * b[a];
}

/* 1 when swimmers i and j, at midpoints mi and mj, keep the gap at every
 * sample of their paths. */
static int apart(const susp_paths *p, size_t i, const double mi[3], size_t j, const double mj[3],
                 double reach, double gap, double box) {
  double dm[3];
  susp_separation(mi, mj, box, dm);
  double far = 2 * reach + gap;
  if (dm[0] * dm[0] + dm[1] * dm[1] + dm[2] * dm[2] > far * far) return 1;
  const size_t np = p->np;
  for (size_t s = 0; s < p->nsamp; s++) {
    const double *xi = p->x + 3 * np * (p->nsamp * i + s), *xj = p->x + 3 * np * (p->nsamp * j + s);
    for (size_t a = 0; a < np; a++)
      for (size_t b = 0; b < np; b++) {
        double d[3], need = p->radii[a] + p->radii[b] + gap;
        for (int k = 0; k < 3; k++) d[k] = dm[k] + xj[3 * b + k] - xi[3 * a + k];
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < need * need) return 0;
      }
  }
  return 1;
}

int susp_place(const susp_layout *l, double L, const susp_paths *p, double *mid, char *msg,
               size_t msglen) {
  /* a stream of its own, so the positions do not shift the axes */
  susp_rng rng = {l->seed ^ 0x5851f42d4c957f2dULL};
  const double size = susp_region_size(l) * L, box = l->periodic ? size : 0;
  /* how far any particle (its surface) gets from its swimmer's first midpoint */
  double reach = 0;
  for (size_t q = 0; q < l->n * p->nsamp * p->np; q++) {
    const double *x = p->x + 3 * q;
    reach = fmax(reach, sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) + p->radii[q % p->np]);
  }
  if (box > 0 && box < 2 * reach + l->gap) {
    snprintf(msg, msglen,
             "the periodic box, %.3g L a side, is narrower than a swimmer's reach (%.3g L): "
             "lower --density or raise --swimmers",
             size / L, (2 * reach + l->gap) / L);
    return -1;
  }
  for (size_t i = 0; i < l->n; i++) {
    int placed = 0;
    for (int t = 0; t < PLACE_TRIES && !placed; t++) {
      random_point(&rng, l->region, size, mid + 3 * i);
      placed = 1;
      for (size_t j = 0; j < i && placed; j++)
        placed = apart(p, i, mid + 3 * i, j, mid + 3 * j, reach, l->gap, box);
    }
    if (!placed) {
      snprintf(msg, msglen,
               "no room for swimmer %zu of %zu in %d tries at %g swimmers per L^3 with gaps of "
               "%g a: lower --density, --gap or --swimmers",
               i + 1, l->n, PLACE_TRIES, l->density, l->gap);
      return -1;
    }
  }
  if (msglen) msg[0] = '\0';
  return 0;
}

double susp_min_gap(const double *pos, size_t ns, size_t np, const double *radii, double reach,
                    double box) {
  double rmax = 0, best = INFINITY;
  for (size_t k = 0; k < np; k++) rmax = fmax(rmax, radii[k]);
  for (size_t a = 0; a < ns; a++)
    for (size_t b = a + 1; b < ns; b++) {
      const double *pa = pos + 3 * np * a, *pb = pos + 3 * np * b;
      double ma[3], mb[3];
      for (int k = 0; k < 3; k++) {
        ma[k] = 0.5 * (pa[k] + pa[3 * (np - 1) + k]);
        mb[k] = 0.5 * (pb[k] + pb[3 * (np - 1) + k]);
      }
      /* no particle pair of these two can be closer than this */
      double lower = sqrt(dist2(ma, mb, box)) - 2 * (reach + rmax);
      if (lower > best) continue;
      for (size_t i = 0; i < np; i++)
        for (size_t j = 0; j < np; j++) {
          double g = sqrt(dist2(pa + 3 * i, pb + 3 * j, box)) - radii[i] - radii[j];
          if (g < best) best = g;
        }
    }
  return best;
}
