/* Writes the trajectories that tests/test_trajectory_read.py reads back
 * with ASE and VTK, and beside each the state in memory at every frame as
 * raw doubles, taken through the public getters (not through the writer):
 *   DIR/free.*      two swimmers in an unbounded fluid, every optional field
 *   DIR/periodic.*  one swimmer in a periodic box (the XYZ's Lattice)
 *   DIR/failed.*    a run whose field fails part-way
 * DIR/NAME.ref holds, per frame: t, then positions (3n), axes (9n), radii
 * (n), swimmer (n), index in swimmer (n), kind (n: 0 bead, 1 sphere), total
 * force (3n), moments (3n), velocities (3n), rotation rates (3n), all as
 * doubles; DIR/NAME.meta is "n frames status" in text.
 * Usage: test_trajectory_write DIR [periodic|no-periodic] (no-periodic: a
 * build without the periodic backend). Exit status 0 when every run went
 * as planned. */
#include <magswim/magswim.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define CHECK(call)                                                                       \
  do {                                                                                    \
    ms_status st_ = (call);                                                               \
    if (st_ != MS_OK) {                                                                   \
      fprintf(stderr, "%s:%d: %s: %s\n", __FILE__, __LINE__, #call, ms_status_name(st_)); \
      exit(1);                                                                            \
    }                                                                                     \
  } while (0)

typedef struct scene {
  size_t nswim, np;
  ms_swimmer *sw[2];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
} scene;

/* The field of the failing run: the planar field until t_fail, then an error. */
typedef struct failing {
  double t_fail;
} failing;

static ms_status failing_field(double t, double H[3], void *user) {
  const failing *f = user;
  if (t > f->t_fail) return MS_ERR_CALLBACK;
  H[0] = -1.7;
  H[1] = -1.7 * cos(t);
  H[2] = 0;
  return MS_OK;
}

/* nswim swimmers of 3 beads (short filaments keep a period cheap), side by
 * side along y, 7.3 bead radii apart. */
static void scene_make(scene *s, size_t nswim, int periodic, failing *fail) {
  memset(s, 0, sizeof *s);
  s->nswim = nswim;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = 3;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  CHECK(ms_dimensionless_to_params(&d, &sp, &fp));
  sp.sphere_radius = 1.5;
  if (fail) {
    fp.kind = MS_FIELD_CALLBACK;
    fp.callback = failing_field;
    fp.user = fail;
  }
  const double frame[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (size_t k = 0; k < nswim; k++) {
    CHECK(ms_swimmer_create(&sp, &s->sw[k]));
    const double c[3] = {0.25, 7.3 * (double)k + 0.5, -0.125};
    CHECK(ms_swimmer_place(s->sw[k], c, frame));
    s->np += ms_swimmer_n_particles(s->sw[k]);
  }
  CHECK(ms_field_create(&fp, &s->field));
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  if (periodic) {
    qp.backend = MS_FLUID_PERIODIC;
    qp.box[0] = 24.5;
    qp.box[1] = 20.25;
    qp.box[2] = 20.75;
    qp.level = MS_FCM_TORQUES;
  }
  CHECK(ms_fluid_create_for_swimmers(&qp, s->sw, nswim, &s->fluid));
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.dt = ms_field_period(s->field) / 200;
  tp.t0 = 0.375;
  CHECK(ms_stepper_create(&tp, s->sw, nswim, s->field, s->fluid, &s->st));
}

static void scene_free(scene *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  for (size_t k = 0; k < s->nswim; k++) ms_swimmer_destroy(s->sw[k]);
}

/* Appends the state in memory to the reference file. */
static void dump(const scene *s, FILE *ref) {
  size_t n = s->np;
  double *buf = calloc(31 * n + 1, sizeof(double));
  double *pos = buf + 1, *axes = pos + 3 * n, *rad = axes + 9 * n, *swi = rad + n, *idx = swi + n,
         *kind = idx + n, *force = kind + n, *mom = force + 3 * n, *vel = mom + 3 * n,
         *rot = vel + 3 * n;
  buf[0] = ms_stepper_time(s->st);
  size_t i0 = 0;
  for (size_t k = 0; k < s->nswim; k++) {
    size_t nk = ms_swimmer_n_particles(s->sw[k]);
    CHECK(ms_swimmer_get_positions(s->sw[k], pos + 3 * i0, 3 * nk));
    CHECK(ms_swimmer_get_axes(s->sw[k], axes + 9 * i0, 9 * nk));
    ms_swimmer_params p;
    CHECK(ms_swimmer_get_params(s->sw[k], &p));
    for (size_t i = 0; i < nk; i++) {
      rad[i0 + i] = i + 1 == nk ? p.sphere_radius : p.bead_radius;
      swi[i0 + i] = (double)k;
      idx[i0 + i] = (double)i;
      kind[i0 + i] = i + 1 == nk;
    }
    i0 += nk;
  }
  ms_evaluation ev = {.force = force, .moment = mom, .vel = vel, .rot = rot};
  CHECK(ms_stepper_evaluate(s->st, &ev, n));
  fwrite(buf, sizeof(double), 31 * n + 1, ref);
  free(buf);
}

/* Runs a scene frame by frame to t_end, dumping the state after each frame;
 * returns the status that ended the run. */
static ms_status run(const char *dir, const char *name, size_t nswim, int periodic, failing *fail,
                     unsigned formats, unsigned fields, double t_end) {
  scene s;
  scene_make(&s, nswim, periodic, fail);
  char path[512], refname[600];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  snprintf(refname, sizeof refname, "%s.ref", path);
  FILE *ref = fopen(refname, "wb");
  if (!ref) {
    fprintf(stderr, "cannot create %s\n", refname);
    exit(1);
  }
  ms_trajectory_params p;
  CHECK(ms_trajectory_params_default(&p));
  p.interval = ms_field_period(s.field) / 20;
  p.fields = fields;
  if (formats) p.formats = formats;
  ms_trajectory *w;
  char msg[256];
  ms_status st = ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg);
  if (st != MS_OK) {
    fprintf(stderr, "create %s: %s\n", path, msg);
    exit(1);
  }
  dump(&s, ref);
  while (ms_trajectory_next_time(w) <= t_end) {
    st = ms_trajectory_advance(w, ms_trajectory_next_time(w));
    if (st != MS_OK) break;
    dump(&s, ref);
  }
  fclose(ref);
  snprintf(refname, sizeof refname, "%s.meta", path);
  FILE *meta = fopen(refname, "w");
  if (!meta) exit(1);
  fprintf(meta, "%zu %llu %s\n", s.np, (unsigned long long)ms_trajectory_frames(w),
          ms_status_name(st));
  fclose(meta);
  if (st != MS_OK) printf("%s stopped as planned: %s\n", name, ms_trajectory_last_error(w));
  ms_trajectory_destroy(w);
  scene_free(&s);
  return st;
}

int main(int argc, char **argv) {
  int periodic = argc < 3 || strcmp(argv[2], "no-periodic") != 0;
  if (argc < 2 || argc > 3) {
    fprintf(stderr, "usage: %s DIR [periodic|no-periodic]\n", argv[0]);
    return 2;
  }
  const double T = 2 * M_PI;
  const unsigned all = MS_TRAJ_MOMENTS | MS_TRAJ_FORCES | MS_TRAJ_VELOCITIES;
  int bad = 0;
  bad |= run(argv[1], "free", 2, 0, NULL, 0, all, 0.375 + T / 2) != MS_OK;
  /* the same scene with the .vtp arrays as ASCII text */
  const unsigned ascii = MS_TRAJ_XYZ | MS_TRAJ_VTP | MS_TRAJ_VTP_ASCII;
  bad |= run(argv[1], "ascii", 2, 0, NULL, ascii, all, 0.375 + T / 4) != MS_OK;
  if (periodic) bad |= run(argv[1], "periodic", 1, 1, NULL, 0, 0, 0.375 + T / 5) != MS_OK;
  /* the field fails between frames 6 and 7 */
  failing f = {0.375 + 6.5 * T / 20};
  bad |= run(argv[1], "failed", 1, 0, &f, 0, MS_TRAJ_MOMENTS, 0.375 + T / 2) != MS_ERR_CALLBACK;
  return bad;
}
