/* The trajectory writer's contract: refusals that name the culprit, frames
 * landing on the output times, no effect on the run it records, and files
 * that stay whole when the run or a write fails part-way. The files'
 * content is read back by independent readers in test_trajectory_read.py. */
#include "ms_test.h"

#include "comma_locale.h"

#include <magswim/magswim.h>

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct scene {
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np;
  double T;
} scene;

/* A three-bead swimmer (a period costs milliseconds) at the paper's Mn and
 * Sp, starting at t0 = 0.625 so that frame times are not multiples of dt
 * from zero. */
static void scene_make(scene *s, ms_field_fn fn, void *user) {
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = 3;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  assert_status(ms_dimensionless_to_params(&d, &sp, &fp), MS_OK);
  sp.sphere_radius = 1.5;
  if (fn) {
    fp.kind = MS_FIELD_CALLBACK;
    fp.callback = fn;
    fp.user = user;
  }
  assert_status(ms_swimmer_create(&sp, &s->sw), MS_OK);
  assert_status(ms_field_create(&fp, &s->field), MS_OK);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  assert_status(ms_fluid_create_for_swimmers(&qp, &s->sw, 1, &s->fluid), MS_OK);
  s->T = ms_field_period(s->field);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.dt = s->T / 100;
  tp.t0 = 0.625;
  assert_status(ms_stepper_create(&tp, &s->sw, 1, s->field, s->fluid, &s->st), MS_OK);
  s->np = ms_swimmer_n_particles(s->sw);
}

static void scene_free(scene *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  ms_swimmer_destroy(s->sw);
}

/* A fresh directory for one test's files, and a path inside it. */
static char *temp_dir(void) {
  const char *base = getenv("TMPDIR");
  char tmpl[512];
  snprintf(tmpl, sizeof tmpl, "%s/ms_traj_XXXXXX", base && *base ? base : "/tmp");
  char *d = mkdtemp(tmpl);
  assert_non_null(d);
  return strdup(d);
}

static void remove_tree(const char *dir) {
  char cmd[700];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  assert_int_equal(system(cmd), 0);
}

static char *read_file(const char *path, long *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  *len = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *buf = malloc((size_t)*len + 1);
  assert_int_equal(fread(buf, 1, (size_t)*len, f), (size_t)*len);
  buf[*len] = '\0';
  fclose(f);
  return buf;
}

static size_t count(const char *text, const char *needle) {
  size_t n = 0;
  for (const char *p = strstr(text, needle); p; p = strstr(p + 1, needle)) n++;
  return n;
}

/* A whole extended XYZ file of frames of np particles: the count line, the
 * comment line and np particle lines per frame, nothing after. Returns the
 * number of frames, or -1. */
static long xyz_frames(const char *text, size_t np) {
  long frames = 0;
  const char *p = text;
  while (*p) {
    if (strtoul(p, NULL, 10) != np) return -1;
    for (size_t l = 0; l < np + 2; l++) {
      p = strchr(p, '\n');
      if (!p) return -1;
      p++;
    }
    frames++;
  }
  return frames;
}

/* The .pvd is well-formed: its closing tags end the file and it lists
 * exactly frames data sets. */
static void assert_pvd(const char *path, size_t frames) {
  long len;
  char *t = read_file(path, &len);
  assert_non_null(t);
  const char *end = "</Collection>\n</VTKFile>\n";
  assert_true((size_t)len > strlen(end));
  assert_string_equal(t + len - strlen(end), end);
  assert_int_equal(count(t, "<DataSet "), frames);
  free(t);
}

static void test_params(void **state) {
  (void)state;
  ms_trajectory_params p;
  char msg[200];
  assert_status(ms_trajectory_params_default(NULL), MS_ERR_NULL);
  assert_status(ms_trajectory_params_default(&p), MS_OK);
  assert_int_equal(p.formats, MS_TRAJ_XYZ | MS_TRAJ_VTP);
  assert_int_equal(p.fields, 0);
  /* the interval has no unit-free default: unset is refused, by name */
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "interval"));
  p.interval = -0.25;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "interval = -0.25"));
  p.interval = NAN;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_NONFINITE);
  assert_non_null(strstr(msg, "interval"));
  p.interval = 0.3;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_OK);
  assert_string_equal(msg, "");
  p.formats = 0;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "formats"));
  p.formats = 8;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  /* the ASCII encoding alone, or with XYZ only, is no VTP */
  p.formats = MS_TRAJ_VTP_ASCII;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  p.formats = MS_TRAJ_XYZ | MS_TRAJ_VTP_ASCII;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "MS_TRAJ_VTP_ASCII (4) needs MS_TRAJ_VTP (2)"));
  p.formats = MS_TRAJ_VTP | MS_TRAJ_VTP_ASCII;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_OK);
  p.formats = MS_TRAJ_XYZ;
  p.fields = 8;
  assert_status(ms_trajectory_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "fields"));
  assert_status(ms_trajectory_params_check(NULL, msg, sizeof msg), MS_ERR_NULL);
  assert_status(ms_trajectory_params_check(NULL, NULL, 0), MS_ERR_NULL);
}

static void test_create_refusals(void **state) {
  (void)state;
  scene s;
  scene_make(&s, NULL, NULL);
  char *dir = temp_dir();
  char path[600], msg[200];
  snprintf(path, sizeof path, "%s/run", dir);
  ms_trajectory_params p;
  ms_trajectory_params_default(&p);
  p.interval = s.T / 20;
  ms_trajectory *w = (ms_trajectory *)&s; /* must be reset to NULL on failure */
  assert_status(ms_trajectory_create(NULL, s.st, path, &w, msg, sizeof msg), MS_ERR_NULL);
  assert_null(w);
  assert_non_null(strstr(msg, "params"));
  assert_status(ms_trajectory_create(&p, NULL, path, &w, msg, sizeof msg), MS_ERR_NULL);
  assert_non_null(strstr(msg, "stepper"));
  assert_status(ms_trajectory_create(&p, s.st, NULL, &w, msg, sizeof msg), MS_ERR_NULL);
  assert_non_null(strstr(msg, "path"));
  assert_status(ms_trajectory_create(&p, s.st, path, NULL, msg, sizeof msg), MS_ERR_NULL);
  assert_status(ms_trajectory_create(&p, s.st, path, NULL, NULL, 0), MS_ERR_NULL);
  /* bad parameters give ms_trajectory_params_check's message */
  p.interval = 0;
  assert_status(ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg), MS_ERR_INVALID);
  assert_null(w);
  assert_non_null(strstr(msg, "interval"));
  p.interval = s.T / 20;
  /* no file name left */
  assert_status(ms_trajectory_create(&p, s.st, "", &w, msg, sizeof msg), MS_ERR_INVALID);
  assert_status(ms_trajectory_create(&p, s.st, ".xyz", &w, msg, sizeof msg), MS_ERR_INVALID);
  snprintf(path, sizeof path, "%s/", dir);
  assert_status(ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "directory"));
  /* a directory that does not exist: MS_ERR_IO naming the file, each format */
  unsigned formats[2] = {MS_TRAJ_XYZ, MS_TRAJ_VTP};
  for (int k = 0; k < 2; k++) {
    p.formats = formats[k];
    snprintf(path, sizeof path, "%s/missing/run", dir);
    assert_status(ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg), MS_ERR_IO);
    assert_null(w);
    assert_non_null(strstr(msg, path));
    assert_non_null(strstr(msg, "No such file or directory"));
  }
  /* the stepper is untouched by the refusals */
  assert_true(ms_stepper_time(s.st) == 0.625);
  assert_int_equal(ms_stepper_steps(s.st), 0);
  remove_tree(dir);
  free(dir);
  scene_free(&s);
}

static void test_schedule(void **state) {
  (void)state;
  scene s;
  scene_make(&s, NULL, NULL);
  char *dir = temp_dir();
  char path[600], msg[200];
  snprintf(path, sizeof path, "%s/run.xyz", dir);
  ms_trajectory_params p;
  ms_trajectory_params_default(&p);
  const double iv = s.T / 20, t0 = 0.625;
  p.interval = iv;
  ms_trajectory *w;
  assert_status(ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg), MS_OK);
  assert_string_equal(msg, "");
  /* the first frame is the state at creation */
  assert_int_equal(ms_trajectory_frames(w), 1);
  assert_true(ms_trajectory_next_time(w) == t0 + iv);
  /* to 3.5 intervals: frames 1..3 on the way, the stepper ends on t_end */
  assert_status(ms_trajectory_advance(w, t0 + 3.5 * iv), MS_OK);
  assert_int_equal(ms_trajectory_frames(w), 4);
  assert_true(ms_stepper_time(s.st) == t0 + 3.5 * iv);
  assert_true(ms_trajectory_next_time(w) == t0 + 4 * iv);
  /* a t_end one rounding short of a frame time still reaches the frame */
  double t6 = t0 + 6 * iv;
  assert_status(ms_trajectory_advance(w, nextafter(t6, 0)), MS_OK);
  assert_int_equal(ms_trajectory_frames(w), 7);
  assert_true(ms_stepper_time(s.st) == t6);
  /* the same time again: nothing to do */
  assert_status(ms_trajectory_advance(w, t6), MS_OK);
  assert_int_equal(ms_trajectory_frames(w), 7);
  /* refusals, each leaving everything as it was */
  assert_status(ms_trajectory_advance(NULL, t6), MS_ERR_NULL);
  assert_status(ms_trajectory_advance(w, NAN), MS_ERR_NONFINITE);
  assert_status(ms_trajectory_advance(w, t0), MS_ERR_INVALID);
  assert_non_null(strstr(ms_trajectory_last_error(w), "before"));
  /* a frame in the past: the time of the last frame again */
  assert_status(ms_trajectory_write(w), MS_ERR_STATE);
  assert_non_null(strstr(ms_trajectory_last_error(w), "not after the last frame"));
  assert_status(ms_trajectory_write(NULL), MS_ERR_NULL);
  assert_int_equal(ms_trajectory_frames(w), 7);
  /* the stepper moved past the next frame by other calls */
  assert_status(ms_stepper_advance(s.st, t0 + 7.5 * iv), MS_OK);
  assert_status(ms_trajectory_advance(w, t0 + 9 * iv), MS_ERR_STATE);
  assert_non_null(strstr(ms_trajectory_last_error(w), "past the next frame"));
  assert_true(ms_stepper_time(s.st) == t0 + 7.5 * iv);
  /* a frame written by hand there puts the schedule back on track */
  assert_status(ms_trajectory_write(w), MS_OK);
  assert_int_equal(ms_trajectory_frames(w), 8);
  assert_true(ms_trajectory_next_time(w) == t0 + 8 * iv);
  assert_status(ms_trajectory_advance(w, t0 + 9 * iv), MS_OK);
  assert_int_equal(ms_trajectory_frames(w), 10);
  ms_trajectory_destroy(w);
  ms_trajectory_destroy(NULL);
  assert_int_equal(ms_trajectory_frames(NULL), 0);
  assert_true(isnan(ms_trajectory_next_time(NULL)));
  assert_non_null(ms_trajectory_last_error(NULL));
  /* ".xyz" was dropped from the prefix; the files hold every frame */
  long len;
  snprintf(path, sizeof path, "%s/run.xyz", dir);
  char *t = read_file(path, &len);
  assert_non_null(t);
  assert_int_equal(xyz_frames(t, s.np), 10);
  free(t);
  snprintf(path, sizeof path, "%s/run.pvd", dir);
  assert_pvd(path, 10);
  snprintf(path, sizeof path, "%s/run_000009.vtp", dir);
  struct stat sb;
  assert_int_equal(stat(path, &sb), 0);
  remove_tree(dir);
  free(dir);
  scene_free(&s);
}

/* Recording a run must not change it: with every optional field (an
 * evaluation and a fluid solve per frame), the state after ten frames is
 * bit for bit that of the same stepper advanced to the same times alone. */
static void test_does_not_perturb(void **state) {
  (void)state;
  scene a, b;
  scene_make(&a, NULL, NULL);
  scene_make(&b, NULL, NULL);
  char *dir = temp_dir();
  char path[600];
  snprintf(path, sizeof path, "%s/run", dir);
  ms_trajectory_params p;
  ms_trajectory_params_default(&p);
  p.interval = a.T / 20;
  p.fields = MS_TRAJ_MOMENTS | MS_TRAJ_FORCES | MS_TRAJ_VELOCITIES;
  ms_trajectory *w;
  assert_status(ms_trajectory_create(&p, a.st, path, &w, NULL, 0), MS_OK);
  assert_status(ms_trajectory_advance(w, 0.625 + 10 * p.interval), MS_OK);
  for (int k = 1; k <= 10; k++)
    assert_status(ms_stepper_advance(b.st, 0.625 + k * p.interval), MS_OK);
  assert_int_equal(ms_stepper_steps(a.st), ms_stepper_steps(b.st));
  double *pa = malloc(12 * a.np * sizeof(double)), *pb = malloc(12 * a.np * sizeof(double));
  ms_swimmer_get_positions(a.sw, pa, 3 * a.np);
  ms_swimmer_get_positions(b.sw, pb, 3 * a.np);
  ms_swimmer_get_axes(a.sw, pa + 3 * a.np, 9 * a.np);
  ms_swimmer_get_axes(b.sw, pb + 3 * a.np, 9 * a.np);
  assert_memory_equal(pa, pb, 12 * a.np * sizeof(double));
  /* and the swimmer moved: the comparison is not of two untouched states */
  assert_true(fabs(pa[0] - (-6.85)) > 1e-6);
  free(pa);
  free(pb);
  ms_trajectory_destroy(w);
  remove_tree(dir);
  free(dir);
  scene_free(&a);
  scene_free(&b);
}

/* A field that fails after t_fail stops the run between two frames. */
static ms_status failing_field(double t, double H[3], void *user) {
  if (t > *(const double *)user) return MS_ERR_CALLBACK;
  H[0] = -1.7;
  H[1] = -1.7 * cos(t);
  H[2] = 0;
  return MS_OK;
}

/* A writer of both formats with moments at dir/run, 20 frames a period. */
static ms_trajectory *record_moments(const scene *s, const char *dir) {
  char path[600];
  snprintf(path, sizeof path, "%s/run", dir);
  ms_trajectory_params p;
  ms_trajectory_params_default(&p);
  p.interval = s->T / 20;
  p.fields = MS_TRAJ_MOMENTS;
  ms_trajectory *w;
  assert_status(ms_trajectory_create(&p, s->st, path, &w, NULL, 0), MS_OK);
  return w;
}

static void test_failed_run_leaves_whole_files(void **state) {
  (void)state;
  double t_fail = 0.625 + 4.5 * (2 * M_PI / 20);
  scene s;
  scene_make(&s, failing_field, &t_fail);
  char *dir = temp_dir();
  char path[600];
  ms_trajectory *w = record_moments(&s, dir);
  assert_status(ms_trajectory_advance(w, 0.625 + s.T), MS_ERR_CALLBACK);
  assert_non_null(strstr(ms_trajectory_last_error(w), "callback"));
  /* frames 0..4 written; the stepper kept its last good state before t_fail */
  assert_int_equal(ms_trajectory_frames(w), 5);
  assert_true(ms_stepper_time(s.st) <= t_fail);
  /* the files are whole before the writer is destroyed */
  long len;
  snprintf(path, sizeof path, "%s/run.xyz", dir);
  char *t = read_file(path, &len);
  assert_int_equal(xyz_frames(t, s.np), 5);
  free(t);
  snprintf(path, sizeof path, "%s/run.pvd", dir);
  assert_pvd(path, 5);
  ms_trajectory_destroy(w);
  remove_tree(dir);
  free(dir);
  scene_free(&s);
}

/* I/O failures part-way: a file-size limit cuts an XYZ frame short (the
 * partial frame is removed again) and a .vtp short (the partial file is
 * removed, the .pvd does not name it), and a directory that vanishes makes
 * the next .vtp impossible (the .pvd keeps its earlier frames, whole). */
static void test_io_failure_mid_run(void **state) {
  (void)state;
  scene s;
  scene_make(&s, NULL, NULL);
  char *dir = temp_dir();
  char path[700], msg[200];
  snprintf(path, sizeof path, "%s/a", dir);
  ms_trajectory_params p;
  ms_trajectory_params_default(&p);
  p.interval = s.T / 20;
  p.formats = MS_TRAJ_XYZ;
  ms_trajectory *w;
  assert_status(ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg), MS_OK);
  assert_status(ms_trajectory_advance(w, 0.625 + 2 * p.interval), MS_OK);
  snprintf(path, sizeof path, "%s/a.xyz", dir);
  long len;
  char *t = read_file(path, &len);
  free(t);
  struct rlimit old, lim;
  getrlimit(RLIMIT_FSIZE, &old);
  lim = old;
  lim.rlim_cur = (rlim_t)len + 100; /* a frame is over 1000 bytes */
  void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
  ms_status st = ms_trajectory_advance(w, 0.625 + 3 * p.interval);
  setrlimit(RLIMIT_FSIZE, &old);
  signal(SIGXFSZ, prev);
  assert_status(st, MS_ERR_IO);
  assert_non_null(strstr(ms_trajectory_last_error(w), path));
  assert_int_equal(ms_trajectory_frames(w), 3);
  long len2;
  t = read_file(path, &len2);
  assert_int_equal(len2, len);
  assert_int_equal(xyz_frames(t, s.np), 3);
  free(t);
  /* the limit gone, the same frame goes through */
  assert_status(ms_trajectory_write(w), MS_OK);
  assert_int_equal(ms_trajectory_frames(w), 4);
  ms_trajectory_destroy(w);

  /* a .vtp cut short: the limit at half of the first frame's file, which
   * the .pvd (a few hundred bytes) stays below */
  p.formats = MS_TRAJ_VTP;
  snprintf(path, sizeof path, "%s/c", dir);
  assert_status(ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg), MS_OK);
  assert_status(ms_trajectory_advance(w, ms_trajectory_next_time(w)), MS_OK);
  snprintf(path, sizeof path, "%s/c_000001.vtp", dir);
  t = read_file(path, &len);
  free(t);
  lim.rlim_cur = (rlim_t)len / 2;
  prev = signal(SIGXFSZ, SIG_IGN);
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
  st = ms_trajectory_advance(w, ms_trajectory_next_time(w));
  setrlimit(RLIMIT_FSIZE, &old);
  signal(SIGXFSZ, prev);
  assert_status(st, MS_ERR_IO);
  snprintf(path, sizeof path, "%s/c_000002.vtp", dir);
  assert_non_null(strstr(ms_trajectory_last_error(w), path));
  assert_int_equal(access(path, F_OK), -1);
  assert_int_equal(ms_trajectory_frames(w), 2);
  snprintf(path, sizeof path, "%s/c.pvd", dir);
  assert_pvd(path, 2);
  assert_status(ms_trajectory_write(w), MS_OK);
  assert_pvd(path, 3);
  ms_trajectory_destroy(w);

  p.formats = MS_TRAJ_XYZ | MS_TRAJ_VTP;
  char sub[620], moved[640];
  snprintf(sub, sizeof sub, "%s/sub", dir);
  snprintf(moved, sizeof moved, "%s/moved", dir);
  assert_int_equal(mkdir(sub, 0700), 0);
  snprintf(path, sizeof path, "%s/b", sub);
  assert_status(ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg), MS_OK);
  assert_status(ms_trajectory_advance(w, ms_trajectory_next_time(w)), MS_OK);
  assert_int_equal(rename(sub, moved), 0);
  assert_status(ms_trajectory_advance(w, ms_trajectory_next_time(w)), MS_ERR_IO);
  assert_non_null(strstr(ms_trajectory_last_error(w), sub));
  assert_int_equal(ms_trajectory_frames(w), 2);
  ms_trajectory_destroy(w);
  snprintf(path, sizeof path, "%s/b.pvd", moved);
  assert_pvd(path, 2);
  remove_tree(dir);
  free(dir);
  scene_free(&s);
}

/* The time a .vtp carries as its TimeValue field data, or NAN. */
static double vtp_time(const char *path) {
  long len;
  char *t = read_file(path, &len);
  if (!t) return NAN;
  const char *key = "Name=\"TimeValue\"";
  const char *p = strstr(t, key);
  p = p ? strchr(p, '>') : NULL;
  double v = p ? strtod(p + 1, NULL) : NAN;
  free(t);
  return v;
}

/* A second run into the same prefix, with frames at other times, replaces
 * the first run's .vtp files (removed before each rename) and leaves no
 * temporary file behind. */
static void test_rerun_replaces_files(void **state) {
  (void)state;
  char *dir = temp_dir();
  char path[600];
  snprintf(path, sizeof path, "%s/run", dir);
  const int per_period[2] = {20, 8};
  double T = 0;
  for (int run = 0; run < 2; run++) {
    scene s;
    scene_make(&s, NULL, NULL);
    T = s.T;
    ms_trajectory_params p;
    ms_trajectory_params_default(&p);
    p.formats = MS_TRAJ_VTP;
    p.interval = s.T / per_period[run];
    ms_trajectory *w;
    assert_status(ms_trajectory_create(&p, s.st, path, &w, NULL, 0), MS_OK);
    assert_status(ms_trajectory_advance(w, 0.625 + 2 * p.interval), MS_OK);
    assert_int_equal(ms_trajectory_frames(w), 3);
    ms_trajectory_destroy(w);
    scene_free(&s);
  }
  /* the second run's times: 0.625 + k T / 8; the first run's frame 2 was at
   * 0.625 + T / 10, far from 0.625 + T / 4. The stepper lands on each frame
   * time up to the round-off of t0 + k interval (a few ulps of t). */
  for (int k = 0; k < 3; k++) {
    char name[640];
    snprintf(name, sizeof name, "%s/run_%06d.vtp", dir, k);
    assert_close(vtp_time(name), 0.625 + k * (T / 8), 0, 1e-12 * T);
    snprintf(name, sizeof name, "%s/run_%06d.vtp.part", dir, k);
    assert_int_equal(access(name, F_OK), -1);
  }
  snprintf(path, sizeof path, "%s/run.pvd", dir);
  assert_pvd(path, 3);
  remove_tree(dir);
  free(dir);
}

/* In a program whose LC_NUMERIC has a decimal comma, every number of the
 * files (the times in the XYZ comment line, the .vtp field data and the
 * .pvd index as well as the columns) keeps its '.': no file has a comma. */
static void test_decimal_comma_locale(void **state) {
  (void)state;
  char ldir[64];
  if (!tf_comma_locale(ldir)) {
    tf_comma_locale_end(ldir);
    print_message("# no locale with a decimal comma here (none installed, localedef failed)\n");
    skip();
  }
  scene s;
  scene_make(&s, NULL, NULL);
  char *dir = temp_dir();
  ms_trajectory *w = record_moments(&s, dir);
  assert_status(ms_trajectory_advance(w, 0.625 + 2 * (s.T / 20)), MS_OK);
  char probe[16];
  snprintf(probe, sizeof probe, "%.1f", 0.5);
  tf_comma_locale_end(ldir);
  ms_trajectory_destroy(w);
  assert_string_equal(probe, "0,5"); /* the locale was in force */
  const char *files[] = {"run.xyz", "run.pvd", "run_000000.vtp", "run_000002.vtp"};
  for (int k = 0; k < 4; k++) {
    char name[700];
    snprintf(name, sizeof name, "%s/%s", dir, files[k]);
    long len;
    char *t = read_file(name, &len);
    assert_non_null(t);
    if (strchr(t, ',')) {
      print_error("%s has a comma: %.80s\n", files[k], strchr(t, ','));
      fail();
    }
    /* frame 0 is at t0 = 0.625, which a comma locale's printf writes 0,625 */
    if (k == 0) assert_non_null(strstr(t, "Time=0.625 "));
    if (k == 2) assert_non_null(strstr(t, ">0.625</DataArray>"));
    free(t);
  }
  remove_tree(dir);
  free(dir);
  scene_free(&s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_params),
      cmocka_unit_test(test_create_refusals),
      cmocka_unit_test(test_schedule),
      cmocka_unit_test(test_does_not_perturb),
      cmocka_unit_test(test_failed_run_leaves_whole_files),
      cmocka_unit_test(test_io_failure_mid_run),
      cmocka_unit_test(test_rerun_replaces_files),
      cmocka_unit_test(test_decimal_comma_locale),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
