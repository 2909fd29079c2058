/* The sweep machinery of the examples (examples/sweep.c): every point
 * recorded once and in order, failures and crashes recorded without
 * stopping the sweep, resume from a journal (including a torn last line),
 * Ctrl-C keeping what finished, concurrent appends never mixing, refusals.
 * The points here are instant functions, so the whole program takes about a
 * second. The sweep comes from the examples' support library, linked. */
#include "sweep.h"

#include <magswim/status.h>

#include "ms_test.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* %.10g keeps ten significant digits: a value read back is within half a
 * unit of the tenth digit, 5e-10 relative; 1e-9 leaves a factor 2. */
#define ROUNDTRIP_RTOL 1e-9

enum mode { PLAIN, FAILING, INTERRUPTING };

typedef struct ctx {
  char dir[64], csv[96], part[104], calls[96];
  enum mode mode;
  size_t n_values;
} ctx;

static double value(size_t i, size_t k) {
  return (double)i + 0.25 + sqrt((double)k + 2.385);
}

static void key(size_t i, char *buf, size_t len, void *user) {
  (void)user;
  snprintf(buf, len, "%zu,p%zu", i, i);
}

static const char *name(int code) {
  return code == MS_ERR_NOCONV ? "NOCONV" : NULL;
}

/* Records the call in the calls file (one write on O_APPEND, as the sweep
 * does), then computes, fails, crashes or interrupts as the mode says. */
static int run(size_t i, double *v, void *user) {
  const ctx *c = user;
  int fd = open(c->calls, O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd >= 0) {
    char b[32];
    int n = snprintf(b, sizeof b, "%zu\n", i);
    if (write(fd, b, (size_t)n) != n) _exit(99);
    close(fd);
  }
  if (c->mode == FAILING && i == 5) raise(SIGKILL); /* like the OOM killer */
  if (c->mode == FAILING && i % 7 == 3) return MS_ERR_NOCONV;
  if (c->mode == INTERRUPTING && i == 3) {
    kill(getppid(), SIGINT); /* Ctrl-C reaching the sweep */
    sleep(30);               /* stopped by the sweep's SIGTERM long before */
  }
  for (size_t k = 0; k < c->n_values; k++) v[k] = value(i, k);
  return 0;
}

static ex_sweep make(ctx *c, size_t n, const char *header, int jobs) {
  return (ex_sweep){.n_points = n,
                    .n_values = c->n_values,
                    .header = header,
                    .csv_path = c->csv,
                    .key = key,
                    .run = run,
                    .status_name = name,
                    .user = c,
                    .jobs = jobs,
                    .quiet = 1};
}

/* Counts lines of the calls file equal to i (all lines if i < 0). */
static int calls(const ctx *c, long i) {
  FILE *f = fopen(c->calls, "r");
  if (!f) return 0;
  long v;
  int n = 0;
  while (fscanf(f, "%ld", &v) == 1) n += i < 0 || v == i;
  fclose(f);
  return n;
}

static int exists(const char *path) {
  return access(path, F_OK) == 0;
}

static void put(const char *path, const char *text, const char *how) {
  FILE *f = fopen(path, how);
  assert_non_null(f);
  fputs(text, f);
  fclose(f);
}

static int setup(void **state) {
  ctx *c = calloc(1, sizeof *c);
  if (!c) return -1;
  snprintf(c->dir, sizeof c->dir, "/tmp/ms_sweep_XXXXXX");
  if (!mkdtemp(c->dir)) return -1;
  snprintf(c->csv, sizeof c->csv, "%s/s.csv", c->dir);
  snprintf(c->part, sizeof c->part, "%s.part", c->csv);
  snprintf(c->calls, sizeof c->calls, "%s/calls", c->dir);
  c->n_values = 2;
  *state = c;
  return 0;
}

static int teardown(void **state) {
  ctx *c = *state;
  char tmp[112];
  snprintf(tmp, sizeof tmp, "%s.tmp", c->csv);
  unlink(c->csv);
  unlink(c->part);
  unlink(tmp);
  unlink(c->calls);
  rmdir(c->dir);
  free(c);
  return 0;
}

static const char H2[] = "i,name,a,b,status";

/* Every point runs once and lands in the CSV in index order; a point that
 * fails and one whose worker is killed are recorded as failed and the
 * others still run. */
static void test_records_every_point_failures_included(void **state) {
  ctx *c = *state;
  c->mode = FAILING;
  const size_t n = 24;
  ex_sweep s = make(c, n, H2, 3);
  ex_sweep_summary sum;
  assert_int_equal(ex_sweep_execute(&s, &sum), EX_SWEEP_DONE);
  size_t want_failed = 1; /* i = 5 killed */
  for (size_t i = 0; i < n; i++) want_failed += i % 7 == 3;
  assert_int_equal(sum.ran, n);
  assert_int_equal(sum.earlier, 0);
  assert_int_equal(sum.failed, want_failed);
  assert_int_equal(sum.missing, 0);
  assert_false(exists(c->part));
  assert_int_equal(calls(c, -1), (int)n);

  double v[24 * 2] = {0};
  int st[24] = {0};
  assert_int_equal(ex_sweep_load(&s, v, st), 0);
  for (size_t i = 0; i < n; i++) {
    int failed = i == 5 || i % 7 == 3;
    assert_int_equal(st[i], failed);
    if (failed) {
      assert_true(isnan(v[2 * i]) && isnan(v[2 * i + 1]));
    } else {
      assert_close(v[2 * i], value(i, 0), ROUNDTRIP_RTOL, 0);
      assert_close(v[2 * i + 1], value(i, 1), ROUNDTRIP_RTOL, 0);
    }
  }
  /* the file itself: header, then the points in order with their status */
  FILE *f = fopen(c->csv, "r");
  assert_non_null(f);
  char line[256];
  assert_non_null(fgets(line, sizeof line, f));
  assert_string_equal(line, "i,name,a,b,status\n");
  for (size_t i = 0; i < n; i++) {
    assert_non_null(fgets(line, sizeof line, f));
    size_t idx;
    assert_int_equal(sscanf(line, "%zu,", &idx), 1);
    assert_int_equal(idx, i);
    const char *tail = strrchr(line, ',') + 1;
    assert_string_equal(tail, i == 5 ? "signal 9\n" : i % 7 == 3 ? "NOCONV\n" : "ok\n");
  }
  assert_null(fgets(line, sizeof line, f));
  fclose(f);
}

/* A journal left by an interrupted run: its points are not run again, a
 * torn last line and a malformed one are, a failed one is kept until
 * retry_failed; a complete CSV makes a rerun do nothing. */
static void test_resumes_from_journal(void **state) {
  ctx *c = *state;
  c->mode = PLAIN;
  const size_t n = 10;
  put(c->part,
      "0,p0,1000,1,ok\n"
      "1,p1,1001,1,ok\n"
      "2,p2,1002,1,NOCONV\n"
      "2,p2,1002.5,1,ok\n" /* a later ok line of the same point wins */
      "7,p7,3,ok\n"        /* wrong field count */
      "8,p8,nan,nan,NOCONV\n"
      "4,p4,1004,1,ok\n"
      "6,p6,1006,1,o", /* torn: no newline */
      "w");
  ex_sweep s = make(c, n, H2, 2);
  ex_sweep_summary sum;
  assert_int_equal(ex_sweep_execute(&s, &sum), EX_SWEEP_DONE);
  assert_int_equal(sum.earlier, 5); /* 0, 1, 2, 4 and the failed 8 */
  assert_int_equal(sum.ran, n - 5);
  assert_int_equal(sum.failed, 1);
  for (long i = 0; i < (long)n; i++)
    assert_int_equal(calls(c, i), i == 0 || i == 1 || i == 2 || i == 4 || i == 8 ? 0 : 1);
  double v[10 * 2] = {0};
  int st[10] = {0};
  assert_int_equal(ex_sweep_load(&s, v, st), 0);
  assert_close(v[0], 1000, 0, 0); /* small integers and .5 are exact in decimal */
  assert_close(v[2 * 2], 1002.5, 0, 0);
  assert_close(v[2 * 4], 1004, 0, 0);
  assert_close(v[2 * 6], value(6, 0), ROUNDTRIP_RTOL, 0);
  assert_close(v[2 * 7], value(7, 0), ROUNDTRIP_RTOL, 0);
  assert_int_equal(st[8], 1);

  /* complete: nothing runs; with retry_failed only the failed point */
  unlink(c->calls);
  assert_int_equal(ex_sweep_execute(&s, &sum), EX_SWEEP_DONE);
  assert_int_equal(sum.ran, 0);
  assert_int_equal(calls(c, -1), 0);
  s.retry_failed = 1;
  assert_int_equal(ex_sweep_execute(&s, &sum), EX_SWEEP_DONE);
  assert_int_equal(sum.ran, 1);
  assert_int_equal(calls(c, 8), 1);
  assert_int_equal(sum.failed, 0);
  assert_int_equal(ex_sweep_load(&s, v, st), 0);
  assert_int_equal(st[8], 0);
  assert_close(v[2 * 8], value(8, 0), ROUNDTRIP_RTOL, 0);
}

/* Ctrl-C: the sweep stops its workers promptly, reaps them, keeps the
 * finished points in the journal, and the next run does only the rest. */
static void test_interrupt_keeps_finished_points(void **state) {
  ctx *c = *state;
  c->mode = INTERRUPTING;
  const size_t n = 8;
  ex_sweep s = make(c, n, H2, 2);
  ex_sweep_summary sum;
  double t0 = now_s();
  assert_int_equal(ex_sweep_execute(&s, &sum), EX_SWEEP_INTERRUPTED);
  /* point 3 would sleep 30 s: stopping must not wait for it. 10 s allows
   * for a loaded machine (the stop itself is a kill and a reap) */
  assert_true(now_s() - t0 < 10);
  assert_true(sum.interrupted);
  assert_true(sum.missing >= 1); /* point 3 at least */
  /* a worker stopped between its write and its exit recorded its point
   * without being counted in ran */
  assert_true(sum.ran + sum.missing <= n);
  assert_int_equal(waitpid(-1, NULL, WNOHANG), -1); /* no worker left behind */
  assert_int_equal(errno, ECHILD);
  assert_true(exists(c->part));
  assert_false(exists(c->csv));
  size_t done_before = n - sum.missing;

  c->mode = PLAIN;
  unlink(c->calls);
  assert_int_equal(ex_sweep_execute(&s, &sum), EX_SWEEP_DONE);
  assert_int_equal(sum.earlier, done_before);
  assert_int_equal(sum.ran, n - done_before);
  assert_int_equal(calls(c, -1), (int)(n - done_before));
  assert_int_equal(calls(c, 3), 1);
  double v[8 * 2] = {0};
  int st[8] = {0};
  assert_int_equal(ex_sweep_load(&s, v, st), 0);
  for (size_t i = 0; i < n; i++) {
    assert_int_equal(st[i], 0);
    assert_close(v[2 * i + 1], value(i, 1), ROUNDTRIP_RTOL, 0);
  }
}

/* Many workers appending long lines at once: every line must come back
 * whole (a mixed line would fail validation and leave its point missing). */
static void test_concurrent_appends_never_mix(void **state) {
  ctx *c = *state;
  c->mode = PLAIN;
  c->n_values = 64; /* lines of about 1.1 kB */
  const size_t n = 160;
  char header[1024];
  size_t len = (size_t)snprintf(header, sizeof header, "i,name");
  for (size_t k = 0; k < c->n_values; k++)
    len += (size_t)snprintf(header + len, sizeof header - len, ",v%zu", k);
  snprintf(header + len, sizeof header - len, ",status");
  ex_sweep s = make(c, n, header, 8);
  ex_sweep_summary sum;
  assert_int_equal(ex_sweep_execute(&s, &sum), EX_SWEEP_DONE);
  assert_int_equal(sum.ran, n);
  double *v = malloc(n * c->n_values * sizeof *v);
  int *st = malloc(n * sizeof *st);
  assert_non_null(v);
  assert_non_null(st);
  assert_int_equal(ex_sweep_load(&s, v, st), 0);
  for (size_t i = 0; i < n; i++) {
    assert_int_equal(st[i], 0);
    for (size_t k = 0; k < c->n_values; k += 21)
      assert_close(v[i * c->n_values + k], value(i, k), ROUNDTRIP_RTOL, 0);
  }
  free(v);
  free(st);
}

/* Bad descriptions and a foreign CSV are refused and leave files alone;
 * so is a second sweep while another holds the journal. */
static void test_refusals(void **state) {
  ctx *c = *state;
  c->mode = PLAIN;
  ex_sweep s = make(c, 4, H2, 1);
  s.header = "i,name,a,status"; /* one value column short */
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_ERROR);
  s = make(c, 4, H2, 1);
  s.n_values = 0;
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_ERROR);
  s = make(c, 4, H2, 1);
  s.run = NULL;
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_ERROR);
  assert_int_equal(ex_sweep_execute(NULL, NULL), EX_SWEEP_ERROR);
  assert_int_equal(calls(c, -1), 0);

  put(c->csv, "x,y,a,b,status\n", "w");
  s = make(c, 4, H2, 1);
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_ERROR);
  FILE *f = fopen(c->csv, "r");
  char line[64] = "";
  assert_non_null(fgets(line, sizeof line, f));
  fclose(f);
  assert_string_equal(line, "x,y,a,b,status\n");
  assert_int_equal(calls(c, -1), 0);
  unlink(c->csv);

  /* another process holds the journal's lock: it says "locked" through
   * one pipe and waits for "release" on the other */
  int locked[2], release[2];
  assert_int_equal(pipe(locked), 0);
  assert_int_equal(pipe(release), 0);
  pid_t holder = fork();
  assert_true(holder >= 0);
  if (holder == 0) {
    int fd = open(c->part, O_WRONLY | O_CREAT | O_APPEND, 0644);
    struct flock lk = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
    char b;
    close(locked[0]);
    close(release[1]);
    if (fd < 0 || fcntl(fd, F_SETLK, &lk) != 0 || write(locked[1], "x", 1) != 1) _exit(1);
    if (read(release[0], &b, 1) != 1) _exit(1);
    _exit(0);
  }
  close(locked[1]);
  close(release[0]);
  char b;
  assert_int_equal(read(locked[0], &b, 1), 1); /* the lock is held now */
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_ERROR);
  assert_int_equal(calls(c, -1), 0);
  assert_int_equal(write(release[1], "y", 1), 1);
  close(locked[0]);
  close(release[1]);
  int ws;
  assert_int_equal(waitpid(holder, &ws, 0), holder);
  assert_true(WIFEXITED(ws) && WEXITSTATUS(ws) == 0);
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_DONE);
  assert_int_equal(calls(c, -1), 4);
}

/* Keys must be unique and have as many columns as the header says. */
static void dup_key(size_t i, char *buf, size_t len, void *user) {
  (void)user;
  snprintf(buf, len, "%zu,p", i / 2);
}
static void short_key(size_t i, char *buf, size_t len, void *user) {
  (void)user;
  snprintf(buf, len, "%zu", i);
}

static void test_refuses_bad_keys(void **state) {
  ctx *c = *state;
  c->mode = PLAIN;
  ex_sweep s = make(c, 4, H2, 1);
  s.key = dup_key;
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_ERROR);
  s.key = short_key;
  assert_int_equal(ex_sweep_execute(&s, NULL), EX_SWEEP_ERROR);
  assert_int_equal(calls(c, -1), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_records_every_point_failures_included, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resumes_from_journal, setup, teardown),
      cmocka_unit_test_setup_teardown(test_interrupt_keeps_finished_points, setup, teardown),
      cmocka_unit_test_setup_teardown(test_concurrent_appends_never_mix, setup, teardown),
      cmocka_unit_test_setup_teardown(test_refusals, setup, teardown),
      cmocka_unit_test_setup_teardown(test_refuses_bad_keys, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
