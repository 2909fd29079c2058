/* A suspension of magnetic swimmers (the paper's Sec. IV question: do
 * many swimmers reorient, or change their wave motion, through their
 * hydrodynamic interactions?): the scene, the measurement per field period
 * and the analysis it is made of. Public API only (through support.h).
 *
 * Conventions (docs/suspension.md):
 * - The body axis b of a swimmer is the unit vector from its tethered
 *   sphere's centre to its free end bead (bead 1): the direction it swims
 *   in, -x for a swimmer straight along the field's axis.
 * - A swimmer's position is its midpoint, halfway between the free end bead
 *   and the sphere's centre.
 * - Speeds are scaled by L omega, lengths by L unless said otherwise. */
#ifndef EXAMPLES_SUSPENSION_H
#define EXAMPLES_SUSPENSION_H

#include "support.h"

#include <stddef.h>
#include <stdint.h>

/* ---- analysis (suspension_analysis.c): pure functions, no scene ---- */

/* A seeded generator (splitmix64): the same seed gives the same scene. */
typedef struct susp_rng {
  uint64_t s;
} susp_rng;

double susp_rng_uniform(susp_rng *r); /* in [0, 1) */

/* A unit vector drawn uniformly from the spherical cap of half-angle
 * `spread` (radians, in [0, pi]) about the unit vector `axis`: cos of the
 * angle to the axis uniform in [cos spread, 1], azimuth uniform. pi gives
 * an isotropic sample. */
void susp_random_direction(susp_rng *r, const double axis[3], double spread, double out[3]);

/* Order of n unit vectors u (3n doubles). */
typedef struct susp_order {
  double polar;      /* |<u>| */
  double nematic;    /* largest eigenvalue of Q = <(3 u u - I) / 2> */
  double director[3]; /* its unit eigenvector (sign arbitrary) */
  double mean[3];    /* <u> */
} susp_order;

void susp_order_of(const double *u, size_t n, susp_order *o);

/* Eigenvalues of a symmetric 3 x 3 matrix (row-major), descending. */
void susp_sym3_eigenvalues(const double A[9], double lambda[3]);

/* The first harmonic at frequency omega of K samples x_k taken at times
 * t_k equally spaced over one period 2 pi / omega:
 * c = (1/K) sum x_k exp(-i omega t_k). */
void susp_first_harmonic(const double *x, const double *t, size_t K, double omega, double *re,
                         double *im);

/* The tail beat from the free end's lateral displacement (dp, dq: its
 * components along a right-handed lateral basis (p, q) of the swimmer's
 * axis) at K equally spaced times t over one period:
 * - planar field: dp = A cos(omega t + phi): A = 2 |c(dp)|, phi = arg c(dp);
 * - rotating field: dp + i dq = A exp(i (omega t + phi)) (the free end
 *   circling the axis as the field turns, eq. 26): A = |c(dp + i dq)|,
 *   phi = arg c(dp + i dq). */
void susp_beat(ms_field_kind field, const double *dp, const double *dq, const double *t, size_t K,
               double omega, double *amplitude, double *phase);

/* The frame (rows e1, e2, e3) of a swimmer with body axis b (unit): e1 = -b
 * (ms_swimmer_place runs the chain along -e1 from the sphere), e2 the lab's
 * y (z for an axis within 26 degrees of y) made normal to it, e3 = e1 x e2.
 * (e2, e3) is the lateral basis (p, q) of the beat: (y, z) for b = -x. */
void susp_frame_for_axis(const double b[3], double F[9]);

/* x wrapped into (-pi, pi]. */
double susp_wrap_angle(double x);

/* The displacement b - a, by the minimum image in a periodic box of side
 * `box` (0: unbounded). */
void susp_separation(const double a[3], const double b[3], double box, double d[3]);

/* Phase locking of n swimmers with phases phi at positions x (3n): the mean
 * of cos(phi_i - phi_j) over the pairs closer than r (lock_nb, NaN without
 * such a pair; their number in *pairs_nb) and over all pairs (lock_all, NaN
 * for n < 2). It is the real part of <exp(i (phi_i - phi_j))> over ordered
 * pairs (the imaginary part cancels between (i, j) and (j, i)): 1 for equal
 * phases, 0 on average for independent uniform ones. */
void susp_phase_lock(const double *phi, const double *x, size_t n, double r, double box,
                     double *lock_nb, size_t *pairs_nb, double *lock_all);

/* The turn of n points about the x axis through their centroid from x0 to
 * x1 (3n each), in radians, positive from +y towards +z: 2 atan(w / 2),
 * w = sum (r x d)_x / sum |r|^2 over the points' (y, z) parts, r the
 * midway position and d the displacement, both from the centroid. Exact
 * for a rigid turn of the points about that axis (any angle below pi) and
 * the least-squares turn otherwise; NaN when the points are all on the
 * axis. */
double susp_swirl(const double *x0, const double *x1, size_t n);

/* Mean and (population) standard deviation, smallest and largest of n
 * values (NaN for n = 0). */
void susp_stats(const double *v, size_t n, double *mean, double *std, double *min, double *max);

/* ---- the scene (suspension_scene.c) ---- */

typedef enum susp_region { SUSP_SPHERE = 0, SUSP_BOX = 1 } susp_region;

/* How the swimmers are placed. */
typedef struct susp_layout {
  size_t n;          /* swimmers */
  double density;    /* swimmers per L^3 */
  susp_region region;
  double spread;     /* half-angle of the cone of initial axes about -x, radians */
  double gap;        /* smallest surface gap between swimmers along their paths, in a */
  uint64_t seed;
  int periodic;      /* the box is periodic (region SUSP_BOX): gaps by the minimum image */
} susp_layout;

/* The size of the region: the sphere's radius or the box's side, for n
 * swimmers at the density, in units of L. */
double susp_region_size(const susp_layout *l);

/* The initial axes of the l->n swimmers (3n), drawn from the cap of
 * l->spread about -x with the seed. */
void susp_draw_axes(const susp_layout *l, double *axis);

/* Each swimmer's particles over its motion alone (no other swimmer), from
 * its straight start: x[3 (np (nsamp i + s) + k) + a] is component a of
 * particle k of swimmer i at sample s (the same times for every swimmer),
 * relative to the swimmer's midpoint at the start; in a. */
typedef struct susp_paths {
  size_t nsamp, np;
  const double *x;
  const double *radii; /* np */
} susp_paths;

/* The path of one sample: a straight swimmer of np particles at `along`
 * (signed distances from the midpoint along the axis) on the axis b. */
void susp_straight_path(size_t np, const double *along, const double b[3], double *x);

/* Places l->n swimmers at random: midpoints uniform in the region (of
 * size susp_region_size(l) L, L in a), each kept only if at every sample of
 * the paths no particle of it comes within l->gap (surface to surface) of
 * a particle of the swimmers already placed at the same sample: swimmers
 * that beat in step with the field are judged by their shapes at the same
 * time, not by the volumes they sweep. Writes the midpoints (3n, in a).
 * Returns 0, or -1 with a message when a swimmer finds no place in 2000
 * tries. */
int susp_place(const susp_layout *l, double L, const susp_paths *p, double *mid, char *msg,
               size_t msglen);

/* The smallest surface gap between particles of different swimmers (pos:
 * ns swimmers of np particles each, the free end first and the sphere
 * last; radii per particle of one swimmer). `reach` bounds the distance of
 * any particle's centre from its swimmer's midpoint (half the contour
 * length from the free end to the sphere does, however the swimmer bends).
 * box: periodic side, 0 unbounded. */
double susp_min_gap(const double *pos, size_t ns, size_t np, const double *radii, double reach,
                    double box);

/* ---- the run (suspension_run.c) ---- */

typedef struct susp_options {
  ex_config c;       /* field, level, backend, tol, Mn, Sp, h0 (the paper's swimmer) */
  susp_layout layout;
  int periods;       /* field periods [30] */
  int check_periods; /* periods of each swimmer's lone motion the placement checks [2] */
  int samples;       /* equally spaced states per period for the means and the beat [16] */
  int frames;        /* trajectory frames per period (0: none) [1] */
  const char *trajectory; /* its file: the formats from the name (ex_output_formats);
                           * NULL: PREFIX.xyz */
  int coupling;      /* magnetic forces between swimmers [1] */
  double neighbour;  /* neighbour distance for the phase locking, in L [1.5] */
  int snapshot_every; /* periods between snapshots (0: the start and the end) [10] */
  const char *out;   /* prefix of the files [suspension] */
  const char *gp_dir; /* where the gnuplot scripts are [docs/figures] */
  int plot;          /* run gnuplot at the end */
  int checkpoint;    /* write checkpoints at the end of every period */
  int resume;        /* continue from the checkpoints */
  int quiet;         /* no progress on stderr */
} susp_options;

/* Each of n swimmers alone in the unbounded fluid (fluid parameters qp,
 * stepper parameters tp, the field), from its straight start on its axis
 * (axes, 3n) at time 0: nsamp samples at the increasing times (times[0] =
 * 0) into x as susp_paths has them. same = 1: the axes are all equal, one
 * run serves. Returns 0, or 1 with the reason on stderr. */
int susp_lone_paths(const ms_swimmer_params *sp, const ms_field *field, const ms_fluid_params *qp,
                    const ms_stepper_params *tp, const double *along, const double *axes,
                    size_t n, int same, const double *times, size_t nsamp, int quiet,
                    double *x);

/* The times at which the placement compares the lone paths over `periods`
 * periods of length T from t = 0: 512 samples in the first period (the
 * straight start's fold) and 128 in each later one, both ends included;
 * susp_check_samples(periods) of them. */
size_t susp_check_samples(int periods);
void susp_check_times(double T, int periods, double *times);

/* Parses suspension's command line into o (defaults first): EX_CLI_RUN,
 * EX_CLI_DONE or EX_CLI_BAD (message printed). */
int susp_parse(int argc, char **argv, susp_options *o);

/* What a run ends with (the last period's figures, for the summary). */
typedef struct susp_summary {
  int periods;       /* periods completed in total */
  double U_iso, U_mean, U_std;
  double polar0, nematic0, polar, nematic;
  double beat_ratio_mean, dphi_rms, lock_nb, lock_all;
  double min_gap;    /* smallest gap between swimmers at any period end, in a */
  double cpu_s;      /* CPU seconds of this invocation */
} susp_summary;

/* Builds the scene and runs it: PREFIX.csv (one row per period, and the
 * start as period 0), PREFIX_snapshots.csv, the trajectory (o->trajectory)
 * and, with checkpoint, PREFIX.ckpt and PREFIX_isolated.ckpt.
 * Returns 0, or 1 with the reason on stderr (the files keep every finished
 * period). */
int susp_run(const susp_options *o, susp_summary *sum);

#endif
