/* Parallel, resumable sweeps; see sweep.h for the contract. */
#include "sweep.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static void noop_handler(int sig) {
  (void)sig;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One line of a results file, mapped to the point whose key it carries. */
typedef struct record {
  char *line;  /* without the newline */
  size_t klen; /* length of its key (the first key_cols fields) */
  int point;   /* index in the list, or -1 for a point of another list */
  int ok;      /* its status column is "ok" */
} record;

typedef struct store {
  record *r;
  size_t n, cap;
} store;

/* What the loader needs to know about the sweep. */
typedef struct shape {
  const ex_sweep *s;
  char **keys; /* n_points keys */
  size_t key_cols, cols;
} shape;

static size_t count_fields(const char *line, size_t len) {
  size_t n = 1;
  for (size_t i = 0; i < len; i++) n += line[i] == ',';
  return n;
}

static void store_free(store *st) {
  for (size_t i = 0; i < st->n; i++) free(st->r[i].line);
  free(st->r);
  *st = (store){0};
}

/* Checks a line's shape (field count, numeric values, a status) and adds
 * it; malformed lines are skipped and counted. Returns -1 on no memory. */
static int store_add(store *st, const shape *sh, const char *line, size_t len, size_t *bad) {
  if (len == 0) return 0;
  if (count_fields(line, len) != sh->cols) {
    (*bad)++;
    return 0;
  }
  /* Walk to the first value field, then check each value parses whole. */
  const char *p = line, *end = line + len;
  for (size_t k = 0; k < sh->key_cols; k++) p = memchr(p, ',', (size_t)(end - p)) + 1;
  size_t klen = (size_t)(p - line) - 1;
  for (size_t v = 0; v < sh->s->n_values; v++) {
    char *e;
    strtod(p, &e);
    if (e == p || *e != ',') {
      (*bad)++;
      return 0;
    }
    p = e + 1;
  }
  if (p >= end) {
    (*bad)++;
    return 0;
  }
  if (st->n == st->cap) {
    size_t cap = st->cap ? 2 * st->cap : 64;
    record *r = realloc(st->r, cap * sizeof *r);
    if (!r) return -1;
    st->r = r;
    st->cap = cap;
  }
  record *r = &st->r[st->n];
  r->line = malloc(len + 1);
  if (!r->line) return -1;
  memcpy(r->line, line, len);
  r->line[len] = '\0';
  r->klen = klen;
  r->ok = (size_t)(end - p) == 2 && memcmp(p, "ok", 2) == 0;
  r->point = -1;
  for (size_t i = 0; i < sh->s->n_points; i++)
    if (strlen(sh->keys[i]) == klen && memcmp(sh->keys[i], line, klen) == 0) {
      r->point = (int)i;
      break;
    }
  st->n++;
  return 0;
}

/* Adds the lines of a file (missing: nothing). With want_header the first
 * line must equal the header. Returns 0, or -1 with a message. */
static int store_read(store *st, const shape *sh, const char *path, int want_header) {
  FILE *f = fopen(path, "r");
  if (!f) {
    if (errno == ENOENT) return 0;
    fprintf(stderr, "sweep: cannot read %s: %s\n", path, strerror(errno));
    return -1;
  }
  char *buf = NULL;
  size_t cap = 0, bad = 0;
  ssize_t got;
  int rc = 0, first = 1;
  while ((got = getline(&buf, &cap, f)) >= 0) {
    size_t len = (size_t)got;
    int complete = len > 0 && buf[len - 1] == '\n';
    if (complete) len--;
    if (first && want_header) {
      first = 0;
      if (!complete || strlen(sh->s->header) != len || memcmp(buf, sh->s->header, len) != 0) {
        fprintf(stderr, "sweep: %s has another header than \"%s\"; move it away first\n", path,
                sh->s->header);
        rc = -1;
        break;
      }
      continue;
    }
    if (!complete) { /* cut short by a crash: its point runs again */
      bad++;
      continue;
    }
    if (store_add(st, sh, buf, len, &bad) != 0) {
      fprintf(stderr, "sweep: out of memory reading %s\n", path);
      rc = -1;
      break;
    }
  }
  if (rc == 0 && ferror(f)) {
    fprintf(stderr, "sweep: cannot read %s: %s\n", path, strerror(errno));
    rc = -1;
  }
  if (rc == 0 && bad)
    fprintf(stderr, "sweep: %s: ignored %zu malformed line(s); their points run again\n", path,
            bad);
  free(buf);
  fclose(f);
  return rc;
}

/* For each point the record to keep: an ok line if any, else the last one
 * (later lines supersede earlier ones). best[i] = -1: no line. */
static void pick_best(const store *st, size_t n_points, long *best) {
  for (size_t i = 0; i < n_points; i++) best[i] = -1;
  for (size_t j = 0; j < st->n; j++) {
    int i = st->r[j].point;
    if (i < 0) continue;
    if (best[i] < 0 || st->r[j].ok || !st->r[best[i]].ok) best[i] = (long)j;
  }
}

/* Writes everything as one write() (retrying only a call interrupted
 * before it wrote anything). Returns 0 or -1. */
static int write_line(int fd, const char *buf, size_t len) {
  ssize_t w;
  do w = write(fd, buf, len);
  while (w < 0 && errno == EINTR);
  return w == (ssize_t)len ? 0 : -1;
}

/* Formats "key,v1,...,vn,status\n"; returns its length or 0 if too long. */
static size_t format_line(char *out, const ex_sweep *s, const char *key, const double *v,
                          const char *status) {
  size_t n = (size_t)snprintf(out, EX_SWEEP_LINE_MAX, "%s", key);
  for (size_t k = 0; k < s->n_values && n < EX_SWEEP_LINE_MAX; k++)
    n += (size_t)snprintf(out + n, EX_SWEEP_LINE_MAX - n, ",%.10g", v[k]);
  if (n >= EX_SWEEP_LINE_MAX) return 0;
  size_t start = n + 1;
  n += (size_t)snprintf(out + n, EX_SWEEP_LINE_MAX - n, ",%s\n", status);
  if (n >= EX_SWEEP_LINE_MAX) return 0;
  for (size_t k = start; k + 1 < n; k++) /* the status must stay one field */
    if (out[k] == ',' || out[k] == '\n' || out[k] == '\r') out[k] = '_';
  return n;
}

static const char *status_text(const ex_sweep *s, int code, char *buf, size_t len) {
  if (code == 0) return "ok";
  const char *name = s->status_name ? s->status_name(code) : NULL;
  if (name && name[0]) return name;
  snprintf(buf, len, "error %d", code);
  return buf;
}

/* Worker exit codes. */
enum { WORKER_OK = 0, WORKER_FAILED = 1, WORKER_NOWRITE = 3 };

/* The body of a worker: compute, append one line, fsync, exit. */
static void worker(const ex_sweep *s, const shape *sh, size_t i, int fd, double *values,
                   const sigset_t *mask, const struct sigaction *chld) {
  sigaction(SIGCHLD, chld, NULL);       /* the caller's signal state, */
  sigprocmask(SIG_SETMASK, mask, NULL); /* so a Ctrl-C pending since fork kills us here */
  for (size_t k = 0; k < s->n_values; k++) values[k] = NAN;
  int code = s->run(i, values, s->user);
  char line[EX_SWEEP_LINE_MAX], nb[32];
  size_t len = format_line(line, s, sh->keys[i], values, status_text(s, code, nb, sizeof nb));
  if (len == 0 || write_line(fd, line, len) != 0) _exit(WORKER_NOWRITE);
  fsync(fd);
  _exit(code == 0 ? WORKER_OK : WORKER_FAILED);
}

static void hms(double t, char *buf, size_t len) {
  long s = (long)(t + 0.5);
  if (s >= 3600)
    snprintf(buf, len, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    snprintf(buf, len, "%ld:%02ld", s / 60, s % 60);
}

typedef struct slot {
  pid_t pid;
  size_t point;
  double t0;
} slot;

/* Everything one call owns, freed in one place. */
typedef struct run_state {
  shape sh;
  store st;
  long *best;
  size_t *todo;
  slot *slots;
  double *values;
  char *journal, *tmp;
  int fd;
} run_state;

static void run_state_free(run_state *r) {
  if (r->sh.keys)
    for (size_t i = 0; i < r->sh.s->n_points; i++) free(r->sh.keys[i]);
  free(r->sh.keys);
  store_free(&r->st);
  free(r->best);
  free(r->todo);
  free(r->slots);
  free(r->values);
  free(r->journal);
  free(r->tmp);
  if (r->fd >= 0) close(r->fd);
}

/* Checks the sweep description and builds the keys. */
static int prepare(const ex_sweep *s, run_state *r) {
  if (!s->header || !s->csv_path || !s->key || !s->run || s->n_points < 1 || s->n_values < 1 ||
      s->n_values > 64 || s->jobs < 0) {
    fprintf(stderr, "sweep: invalid sweep description\n");
    return -1;
  }
  size_t hcols = count_fields(s->header, strlen(s->header));
  if (hcols < s->n_values + 2 || strchr(s->header, '\n')) {
    fprintf(stderr, "sweep: header \"%s\" needs key columns, %zu values and status\n", s->header,
            s->n_values);
    return -1;
  }
  r->sh.s = s;
  r->sh.cols = hcols;
  r->sh.key_cols = hcols - s->n_values - 1;
  r->sh.keys = calloc(s->n_points, sizeof *r->sh.keys);
  r->best = malloc(s->n_points * sizeof *r->best);
  r->todo = malloc(s->n_points * sizeof *r->todo);
  r->values = malloc(s->n_values * sizeof *r->values);
  size_t plen = strlen(s->csv_path);
  r->journal = malloc(plen + 6);
  r->tmp = malloc(plen + 5);
  if (!r->sh.keys || !r->best || !r->todo || !r->values || !r->journal || !r->tmp) {
    fprintf(stderr, "sweep: out of memory\n");
    return -1;
  }
  snprintf(r->journal, plen + 6, "%s.part", s->csv_path);
  snprintf(r->tmp, plen + 5, "%s.tmp", s->csv_path);
  for (size_t i = 0; i < s->n_points; i++) {
    char k[EX_SWEEP_KEY_MAX] = "";
    s->key(i, k, sizeof k, s->user);
    size_t len = strlen(k);
    if (len == 0 || len + 1 >= sizeof k || strpbrk(k, "\n\r") ||
        count_fields(k, len) != r->sh.key_cols) {
      fprintf(stderr, "sweep: key \"%s\" of point %zu is empty, too long or not %zu column(s)\n", k,
              i, r->sh.key_cols);
      return -1;
    }
    for (size_t j = 0; j < i; j++)
      if (strcmp(r->sh.keys[j], k) == 0) {
        fprintf(stderr, "sweep: points %zu and %zu share the key \"%s\"\n", j, i, k);
        return -1;
      }
    if (!(r->sh.keys[i] = strdup(k))) {
      fprintf(stderr, "sweep: out of memory\n");
      return -1;
    }
  }
  return 0;
}

/* Reads the CSV and the journal into r->st and picks each point's line. */
static int load_all(run_state *r) {
  store_free(&r->st);
  if (store_read(&r->st, &r->sh, r->sh.s->csv_path, 1) != 0) return -1;
  if (store_read(&r->st, &r->sh, r->journal, 0) != 0) return -1;
  pick_best(&r->st, r->sh.s->n_points, r->best);
  return 0;
}

/* Opens and locks the journal, and cuts off a last line left without its
 * newline by a crash, so the next append starts a line of its own. */
static int open_journal(run_state *r) {
  r->fd = open(r->journal, O_RDWR | O_CREAT | O_APPEND, 0644);
  if (r->fd < 0) {
    fprintf(stderr, "sweep: cannot open %s: %s\n", r->journal, strerror(errno));
    return -1;
  }
  struct flock lk = {.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = 0, .l_len = 0};
  if (fcntl(r->fd, F_SETLK, &lk) != 0) {
    fprintf(stderr, "sweep: another sweep is writing %s\n", r->journal);
    return -1;
  }
  off_t end = lseek(r->fd, 0, SEEK_END), keep = end;
  char buf[512];
  while (keep > 0) { /* back to just after the last newline */
    off_t at = keep > (off_t)sizeof buf ? keep - (off_t)sizeof buf : 0;
    ssize_t got = pread(r->fd, buf, (size_t)(keep - at), at);
    if (got != keep - at) {
      keep = end; /* unreadable: leave the file as it is */
      break;
    }
    char *nl = NULL;
    for (ssize_t k = got - 1; k >= 0 && !nl; k--)
      if (buf[k] == '\n') nl = buf + k;
    if (nl) {
      keep = at + (nl - buf) + 1;
      break;
    }
    keep = at;
  }
  if (keep < end && ftruncate(r->fd, keep) != 0) {
    fprintf(stderr, "sweep: cannot repair %s: %s\n", r->journal, strerror(errno));
    return -1;
  }
  return 0;
}

/* Writes the merged CSV atomically, then drops the journal. */
static int merge(run_state *r) {
  const ex_sweep *s = r->sh.s;
  FILE *f = fopen(r->tmp, "w");
  if (!f) {
    fprintf(stderr, "sweep: cannot write %s: %s\n", r->tmp, strerror(errno));
    return -1;
  }
  fprintf(f, "%s\n", s->header);
  for (size_t i = 0; i < s->n_points; i++) fprintf(f, "%s\n", r->st.r[r->best[i]].line);
  /* Lines of points not in this list are kept, one per key, as pick_best
   * would choose among them. */
  for (size_t j = 0; j < r->st.n; j++) {
    const record *a = &r->st.r[j];
    if (a->point >= 0) continue;
    int keep = 1;
    for (size_t k = 0; k < r->st.n && keep; k++) {
      const record *b = &r->st.r[k];
      if (k == j || b->point >= 0 || b->klen != a->klen || memcmp(a->line, b->line, a->klen) != 0)
        continue;
      /* another line of the same key wins if it is ok and a is not, or,
       * with the same ok-ness, if it comes later */
      if ((b->ok && !a->ok) || (b->ok == a->ok && k > j)) keep = 0;
    }
    if (keep) fprintf(f, "%s\n", a->line);
  }
  int bad = fflush(f) != 0 || fsync(fileno(f)) != 0;
  bad |= fclose(f) != 0;
  if (bad || rename(r->tmp, s->csv_path) != 0) {
    fprintf(stderr, "sweep: cannot write %s: %s\n", s->csv_path, strerror(errno));
    unlink(r->tmp);
    return -1;
  }
  unlink(r->journal);
  return 0;
}

int ex_sweep_execute(const ex_sweep *s, ex_sweep_summary *summary) {
  double t_start = now_s();
  ex_sweep_summary sum = {0};
  run_state r = {.fd = -1};
  int rc = EX_SWEEP_ERROR;
  if (!s) {
    fprintf(stderr, "sweep: invalid sweep description\n");
    return rc;
  }
  sum.total = s->n_points;
  if (prepare(s, &r) != 0 || open_journal(&r) != 0 || load_all(&r) != 0) goto out;

  size_t ntodo = 0;
  for (size_t i = 0; i < s->n_points; i++) {
    long b = r.best[i];
    if (b < 0 || (s->retry_failed && !r.st.r[b].ok))
      r.todo[ntodo++] = i;
    else
      sum.earlier++;
  }
  int jobs = s->jobs;
  if (jobs == 0) {
    long c = sysconf(_SC_NPROCESSORS_ONLN);
    jobs = c < 1 ? 1 : c > 256 ? 256 : (int)c;
  }
  if ((size_t)jobs > ntodo) jobs = ntodo ? (int)ntodo : 1;
  if (!(r.slots = calloc((size_t)jobs, sizeof *r.slots))) {
    fprintf(stderr, "sweep: out of memory\n");
    goto out;
  }
  if (!s->quiet)
    fprintf(stderr, "sweep: %zu points, %zu done earlier, %zu to run on %d worker(s); journal %s\n",
            s->n_points, sum.earlier, ntodo, jobs, r.journal);

  /* SIGINT, SIGTERM and SIGCHLD are blocked and taken with sigtimedwait, so
   * no handler runs asynchronously. A SIGINT the caller's shell set to be
   * ignored (background job) stays ignored. SIGCHLD gets a no-op handler
   * because a blocked signal whose action is "ignore" may be discarded. */
  sigset_t wait_set, old_mask;
  sigemptyset(&wait_set);
  sigaddset(&wait_set, SIGCHLD);
  sigaddset(&wait_set, SIGTERM);
  struct sigaction old_int, old_chld, noop = {0};
  sigaction(SIGINT, NULL, &old_int);
  if (old_int.sa_handler != SIG_IGN) sigaddset(&wait_set, SIGINT);
  noop.sa_handler = noop_handler;
  noop.sa_flags = SA_NOCLDSTOP;
  sigemptyset(&noop.sa_mask);
  sigprocmask(SIG_BLOCK, &wait_set, &old_mask);
  sigaction(SIGCHLD, &noop, &old_chld);

  size_t next = 0, running = 0, finished = 0, nowrite = 0;
  int stop = 0, signalled = 0;
  while (next < ntodo || running > 0) {
    for (int w = 0; w < jobs && !stop && next < ntodo; w++) {
      if (r.slots[w].pid) continue;
      size_t i = r.todo[next];
      fflush(stdout); /* or the worker would flush our buffers a second time */
      fflush(stderr);
      pid_t pid = fork();
      if (pid < 0) {
        fprintf(stderr, "sweep: cannot start a worker: %s\n", strerror(errno));
        stop = 1;
        break;
      }
      if (pid == 0) worker(s, &r.sh, i, r.fd, r.values, &old_mask, &old_chld);
      r.slots[w] = (slot){pid, i, now_s()};
      running++;
      next++;
    }
    if (running == 0) break;
    struct timespec tick = {1, 0};
    int sig = sigtimedwait(&wait_set, NULL, &tick);
    if ((sig == SIGINT || sig == SIGTERM) && !signalled) {
      stop = signalled = 1;
      if (!s->quiet)
        fprintf(stderr, "\nsweep: %s: stopping %zu worker(s)\n",
                sig == SIGINT ? "interrupt" : "terminated", running);
      for (int w = 0; w < jobs; w++)
        if (r.slots[w].pid) kill(r.slots[w].pid, SIGTERM);
    }
    for (int w = 0; w < jobs; w++) {
      int ws;
      if (!r.slots[w].pid || waitpid(r.slots[w].pid, &ws, WNOHANG) != r.slots[w].pid) continue;
      slot done = r.slots[w];
      r.slots[w].pid = 0;
      running--;
      const char *key = r.sh.keys[done.point], *what;
      char sigbuf[32];
      if (WIFEXITED(ws) && WEXITSTATUS(ws) == WORKER_OK) {
        what = "ok";
      } else if (WIFEXITED(ws) && WEXITSTATUS(ws) == WORKER_FAILED) {
        what = "failed";
        sum.failed++;
      } else if (WIFSIGNALED(ws) && signalled) {
        continue; /* stopped by us: not recorded, runs again next time */
      } else if (WIFSIGNALED(ws)) {
        /* a crash: recorded as failed, with NaN values */
        char line[EX_SWEEP_LINE_MAX];
        for (size_t k = 0; k < s->n_values; k++) r.values[k] = NAN;
        snprintf(sigbuf, sizeof sigbuf, "signal %d", WTERMSIG(ws));
        size_t len = format_line(line, s, key, r.values, sigbuf);
        if (len && write_line(r.fd, line, len) == 0) {
          what = sigbuf;
          sum.failed++;
        } else {
          what = "crashed, not recorded";
          nowrite++;
        }
      } else {
        what = "could not be recorded";
        nowrite++;
      }
      finished++;
      if (s->quiet) continue;
      double el = now_s() - t_start;
      char e[32], left[48] = "";
      hms(el, e, sizeof e);
      if (finished < ntodo) {
        char l[32];
        hms(el / (double)finished * (double)(ntodo - finished), l, sizeof l);
        snprintf(left, sizeof left, ", about %s left", l);
      }
      fprintf(stderr, "sweep: [%zu/%zu] %s %s (%.1f s) | elapsed %s%s\n", sum.earlier + finished,
              s->n_points, key, what, now_s() - done.t0, e, left);
    }
  }
  /* Signals that arrived while stopping are taken here, so restoring the
   * mask does not deliver them. */
  struct timespec zero = {0, 0};
  while (sigtimedwait(&wait_set, NULL, &zero) > 0) {
  }
  sigaction(SIGCHLD, &old_chld, NULL);
  sigprocmask(SIG_SETMASK, &old_mask, NULL);

  sum.interrupted = signalled;
  if (load_all(&r) != 0) goto out;
  sum.ran = finished - nowrite;
  sum.failed = 0;
  for (size_t i = 0; i < s->n_points; i++) {
    if (r.best[i] < 0)
      sum.missing++;
    else if (!r.st.r[r.best[i]].ok)
      sum.failed++;
  }
  if (sum.missing == 0) {
    if (merge(&r) != 0) goto out;
    rc = EX_SWEEP_DONE;
  } else {
    rc = signalled ? EX_SWEEP_INTERRUPTED : EX_SWEEP_INCOMPLETE;
  }
  if (!s->quiet) {
    char e[32];
    hms(now_s() - t_start, e, sizeof e);
    if (rc == EX_SWEEP_DONE)
      fprintf(stderr, "sweep: done in %s: %zu ran, %zu earlier, %zu failed; wrote %s\n", e, sum.ran,
              sum.earlier, sum.failed, s->csv_path);
    else
      fprintf(stderr, "sweep: %s after %s: %zu of %zu points missing; run again to resume (%s)\n",
              rc == EX_SWEEP_INTERRUPTED ? "interrupted" : "incomplete", e, sum.missing,
              s->n_points, r.journal);
  }
out:
  sum.wall_s = now_s() - t_start;
  if (summary) *summary = sum;
  run_state_free(&r);
  return rc;
}

int ex_sweep_load(const ex_sweep *s, double *values, int *status) {
  run_state r = {.fd = -1};
  int rc = -1;
  if (!s || !values || !status) return -1;
  if (prepare(s, &r) != 0) goto out;
  store_free(&r.st);
  if (access(s->csv_path, R_OK) != 0) {
    fprintf(stderr, "sweep: cannot read %s: %s\n", s->csv_path, strerror(errno));
    goto out;
  }
  if (store_read(&r.st, &r.sh, s->csv_path, 1) != 0) goto out;
  pick_best(&r.st, s->n_points, r.best);
  for (size_t i = 0; i < s->n_points; i++) {
    double *v = values + i * s->n_values;
    for (size_t k = 0; k < s->n_values; k++) v[k] = NAN;
    status[i] = -1;
    if (r.best[i] < 0 || !r.st.r) continue;
    const record *a = &r.st.r[r.best[i]];
    const char *p = a->line + a->klen + 1;
    for (size_t k = 0; k < s->n_values; k++) {
      char *e;
      v[k] = strtod(p, &e);
      p = e + 1;
    }
    status[i] = a->ok ? 0 : 1;
  }
  rc = 0;
out:
  run_state_free(&r);
  return rc;
}
