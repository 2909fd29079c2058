/* A parameter sweep on several worker processes that survives interruption.
 *
 * A sweep is a list of independent points. Point i is identified by a key
 * (its leading CSV columns, e.g. "3.25,full") and computes n_values doubles
 * and a status. Each point runs in its own forked worker; at most `jobs` run
 * at once. The worker appends the finished point as one CSV line
 *     key,value_1,...,value_n,status
 * to the journal `<csv_path>.part` with a single write() and fsyncs it, so a
 * point is saved the moment it finishes, even if the parent dies. Lines of
 * concurrent writers never mix: POSIX makes each write() on an O_APPEND
 * descriptor move to the end and write with no file modification in
 * between, which covers writers that opened the file on their own (workers
 * orphaned by a killed parent); workers of one sweep also
 * share one open file description, whose writes Linux serialises. One file
 * (rather than a file per point, merged later) keeps the journal readable
 * with tail -f and needs no directory scan.
 *
 * When every point of the list has a line, the journal is merged into
 * csv_path (header first, the points in index order, then any lines of
 * points from earlier runs that are not in this list), written atomically
 * (temporary file, fsync, rename), and the journal is removed.
 *
 * Resuming: a run finds the points already done by their key, in csv_path
 * and in the journal, and runs only the others. Points recorded as failed
 * are kept (a deterministic failure would only repeat) unless retry_failed
 * is set. A last line left without its newline (a power cut, a full disk)
 * is cut off, and a line with the wrong number of fields or a value that
 * is not a number is ignored, so their points run again. The journal is
 * locked (fcntl) while a sweep runs: a second sweep on it is refused.
 *
 * Signals: SIGINT (Ctrl-C) and SIGTERM stop the sweep. Workers still running
 * are sent SIGTERM and reaped; their points are not recorded and run again
 * on the next call. Workers killed by anything else (a crash, the OOM
 * killer) are recorded as failed with status "signal <n>". A SIGINT the
 * caller ignores (a background job) stays ignored. During the call these
 * signals are blocked and SIGCHLD has a no-op handler; both are restored.
 *
 * The caller's functions run in the worker (run) or in the parent (key);
 * run may print to stderr but must not write the results itself. Workers
 * are the parallelism: a point should run single-threaded (ex_sim_create
 * sets one BLAS thread unless OPENBLAS_NUM_THREADS says otherwise). Uses
 * POSIX fork, waitpid, sigtimedwait and fcntl locks; no global state. */
#ifndef EXAMPLES_SWEEP_H
#define EXAMPLES_SWEEP_H

#include <stddef.h>

/* Longest key and longest CSV line, in bytes. */
#define EX_SWEEP_KEY_MAX 256
#define EX_SWEEP_LINE_MAX 2048

/* Computes point `index`: fills values[0..n_values-1] (NaN where unknown)
 * and returns 0 on success or a nonzero status code of the caller's choice. */
typedef int (*ex_sweep_run_fn)(size_t index, double *values, void *user);

/* Writes point `index`'s key into buf (len bytes): its leading CSV columns,
 * without a trailing comma or newline, unique within the sweep. */
typedef void (*ex_sweep_key_fn)(size_t index, char *buf, size_t len, void *user);

/* A short name of a nonzero status code for the status column (no commas). */
typedef const char *(*ex_sweep_status_fn)(int status);

typedef struct ex_sweep {
  size_t n_points;                /* >= 1 */
  size_t n_values;                /* doubles per point, 1..64 */
  const char *header;             /* the CSV header: key columns, value columns, then
                                     "status" (e.g. "Sp,level,U,periods,status") */
  const char *csv_path;           /* final CSV; the journal is csv_path + ".part" */
  ex_sweep_key_fn key;            /* required */
  ex_sweep_run_fn run;            /* required */
  ex_sweep_status_fn status_name; /* optional: names of nonzero statuses */
  void *user;                     /* passed to key and run */
  int jobs;                       /* workers; 0: the number of online CPUs */
  int retry_failed;               /* 1: points recorded as failed run again */
  int quiet;                      /* 1: no progress lines on stderr */
} ex_sweep;

typedef struct ex_sweep_summary {
  size_t total;    /* points in the list */
  size_t earlier;  /* found done (ok or failed) in earlier runs */
  size_t ran;      /* recorded by workers of this run (ok or failed); a worker
                      stopped by a signal right after its write is not
                      counted, though its line is kept */
  size_t failed;   /* of all recorded points, those whose status is not ok */
  size_t missing;  /* points without a line at the end (interrupted) */
  int interrupted; /* a signal stopped the sweep */
  double wall_s;   /* wall time of this call */
} ex_sweep_summary;

/* Return codes of ex_sweep_execute. */
enum {
  EX_SWEEP_DONE = 0,        /* every point has a line; csv_path written */
  EX_SWEEP_INTERRUPTED = 1, /* stopped by a signal; rerun to resume */
  EX_SWEEP_INCOMPLETE = 2,  /* a worker could not record its point */
  EX_SWEEP_ERROR = 3        /* bad arguments, files, or another sweep holds the journal */
};

/* Runs the sweep (see the top of this file); the summary may be NULL. The
 * status of each point is in the CSV; a failed point does not make this
 * call fail. Messages on stderr name the problem. */
int ex_sweep_execute(const ex_sweep *s, ex_sweep_summary *summary);

/* Reads csv_path back: for each point of the list, its values and status
 * (0 ok, 1 failed, -1 no line). values has n_points * n_values doubles,
 * status n_points ints. Returns 0, or -1 if the file cannot be read or its
 * header differs. */
int ex_sweep_load(const ex_sweep *s, double *values, int *status);

#endif
