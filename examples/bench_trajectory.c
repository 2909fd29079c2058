/* Benchmark of the trajectory writer (not a test): the paper's swimmer
 * (planar field, Mn = 10, Sp = 3, h0 = 1, N = 15, R = 6a, full FCM,
 * unbounded, the implicit stepper at the library's default tolerance or
 * --tol) run for P periods four ways, each from the same straight start:
 *   plain   ms_stepper_advance to the period's end, no output
 *   stops   ms_stepper_advance to each frame time, nothing written (the
 *           cost of landing on the frame times)
 *   files   ms_trajectory_advance, extended XYZ + VTP/PVD, 20 frames a period
 *   fields  the same with moments, forces and velocities in every frame
 * alternated round by round (in order, then the reverse), and
 * prints each variant's fastest round in CPU seconds and its ratio to the
 * fastest plain round. Inside the recorded runs it also times the writer's
 * own share directly: the wall time of ms_trajectory_advance minus the
 * stepper's own (ms_profile.total), over the wall time of the run. Then it
 * times single frames (CPU seconds of ms_trajectory_write, C frames each
 * after a step; both formats, XYZ alone, VTP alone, and with every field)
 * and prints the share that the frames of a period would take of the
 * fastest plain period.
 *
 *   bench_trajectory [--periods=P] [--rounds=R] [--frames=F] [--cost-frames=C] [--dir=DIR]
 *
 * The files go to DIR (default: a fresh directory under TMPDIR or /tmp,
 * removed at the end). */
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct result {
  double cpu;         /* CPU seconds of the run */
  double wall;        /* wall seconds of the run */
  double writer_wall; /* wall seconds outside the stepper's own steps */
  uint64_t steps, frames;
} result;

enum { PLAIN, STOPS, FILES, FIELDS, NVAR };
static const char *const var_name[NVAR] = {"plain", "stops", "files", "fields"};

/* the stepper's tolerance: the library's default unless --tol is given */
static double step_tol = -1;

static void config(ex_config *c) {
  ex_config_default(c);
  ms_stepper_params sp;
  ms_stepper_params_default(&sp);
  c->tol = step_tol >= 0 ? step_tol : sp.tol;
}

/* the variants that record */
static int w_of(int var) {
  return var == FILES || var == FIELDS;
}

static int run(int var, int periods, int frames, const char *dir, result *r) {
  ex_config c;
  config(&c);
  ex_sim s;
  if (ex_sim_create(&c, &s) != MS_OK) return 1;
  ms_trajectory *w = NULL;
  char path[600];
  /* fresh names for every run, as a new run writes them: replacing the
   * files of an earlier round costs the file system more */
  static int serial = 0;
  snprintf(path, sizeof path, "%s/%s_%d", dir, var_name[var], serial++);
  double c0 = ex_cpu(), w0 = ex_now();
  ms_status st = MS_OK;
  if (var == FILES || var == FIELDS) {
    ms_trajectory_params p;
    ms_trajectory_params_default(&p);
    p.interval = s.T / frames;
    if (var == FIELDS) p.fields = MS_TRAJ_MOMENTS | MS_TRAJ_FORCES | MS_TRAJ_VELOCITIES;
    char msg[256];
    st = ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg);
    if (st != MS_OK) {
      fprintf(stderr, "bench_trajectory: %s\n", msg);
      ex_sim_destroy(&s);
      return 1;
    }
  }
  if (var == STOPS) /* the stepper lands on the frame times, nothing is written */
    for (int j = 1; j <= periods * frames && st == MS_OK; j++)
      st = ms_stepper_advance(s.st, j * (s.T / frames));
  else
    for (int k = 1; k <= periods && st == MS_OK; k++)
      st = w ? ms_trajectory_advance(w, k * s.T) : ms_stepper_advance(s.st, k * s.T);
  r->cpu = ex_cpu() - c0;
  r->wall = ex_now() - w0;
  if (st != MS_OK) {
    fprintf(stderr, "bench_trajectory: %s: %s\n", var_name[var],
            w ? ms_trajectory_last_error(w) : ms_stepper_last_error(s.st));
    ms_trajectory_destroy(w);
    ex_sim_destroy(&s);
    return 1;
  }
  ms_profile prof;
  ms_stepper_get_profile(s.st, &prof);
  r->writer_wall = w ? r->wall - prof.total : 0.0;
  r->steps = ms_stepper_steps(s.st);
  r->frames = ms_trajectory_frames(w);
  ms_trajectory_destroy(w);
  ex_sim_destroy(&s);
  return 0;
}

/* CPU seconds of one ms_trajectory_write, the mean over n frames, each
 * after one step of the stepper (the steps are not timed): the writer's
 * cost per frame, files and system calls included, without the scatter of
 * whole runs. */
static int frame_cost(int var, unsigned formats, int n, const char *dir, double *per_frame) {
  ex_config c;
  config(&c);
  ex_sim s;
  if (ex_sim_create(&c, &s) != MS_OK) return 1;
  char path[600];
  static int serial = 0;
  snprintf(path, sizeof path, "%s/cost_%s_%u_%d", dir, var_name[var], formats, serial++);
  ms_trajectory_params p;
  ms_trajectory_params_default(&p);
  p.formats = formats;
  p.interval = s.T; /* the schedule is not used: frames are written by hand */
  if (var == FIELDS) p.fields = MS_TRAJ_MOMENTS | MS_TRAJ_FORCES | MS_TRAJ_VELOCITIES;
  char msg[256];
  ms_trajectory *w = NULL;
  if (ms_trajectory_create(&p, s.st, path, &w, msg, sizeof msg) != MS_OK) {
    fprintf(stderr, "bench_trajectory: %s\n", msg);
    ex_sim_destroy(&s);
    return 1;
  }
  double cpu = 0.0;
  ms_status st = MS_OK;
  for (int k = 0; k < n && st == MS_OK; k++) {
    st = ms_stepper_step(s.st);
    if (st != MS_OK) break;
    double c0 = ex_cpu();
    st = ms_trajectory_write(w);
    cpu += ex_cpu() - c0;
  }
  if (st != MS_OK)
    fprintf(stderr, "bench_trajectory: frame cost: %s\n", ms_trajectory_last_error(w));
  ms_trajectory_destroy(w);
  ex_sim_destroy(&s);
  *per_frame = cpu / n;
  return st != MS_OK;
}

int main(int argc, char **argv) {
  int periods = 1, rounds = 3, frames = 20, cost_frames = 200;
  const char *dir = NULL;
  const ex_opt opts[] = {
      {"periods", EX_INT, &periods, .help = "field periods per run", .min = 1, .bounds = EX_GE_MIN},
      {"rounds", EX_INT, &rounds, .help = "rounds of the three variants", .min = 1,
       .bounds = EX_GE_MIN},
      {"frames", EX_INT, &frames, .help = "frames per field period", .min = 1, .bounds = EX_GE_MIN},
      {"tol", EX_DOUBLE, &step_tol, .help = "adaptive step tolerance; 0: fixed steps of T/1000",
       .min = 0, .bounds = EX_GE_MIN, .deflt = "the library's default"},
      {"cost-frames", EX_INT, &cost_frames, .help = "frames written per round to time a frame",
       .min = 1, .bounds = EX_GE_MIN},
      {"dir", EX_STRING, &dir, .arg = "DIR", .help = "directory for the files",
       .deflt = "a fresh one under TMPDIR, removed"},
      EX_OPT_END};
  const ex_cli cli = {"bench_trajectory", "Cost of recording a trajectory at fixed output times.",
                      opts, NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  char tmpl[512];
  int own_dir = dir == NULL;
  if (own_dir) {
    const char *base = getenv("TMPDIR");
    snprintf(tmpl, sizeof tmpl, "%s/bench_trajectory_XXXXXX", base && *base ? base : "/tmp");
    dir = mkdtemp(tmpl);
    if (!dir) {
      perror("bench_trajectory: mkdtemp");
      return 1;
    }
  }
  ex_config shown;
  config(&shown);
  printf("scene = paper's swimmer, planar, full FCM, unbounded, implicit stepper\n");
  printf("tol = %g%s\n", shown.tol, shown.tol > 0 ? "" : " (fixed steps)");
  printf("periods = %d\nrounds = %d\nframes_per_period = %d\n", periods, rounds, frames);
  result best[NVAR];
  double share[NVAR] = {0, 0, 0, 0};
  for (int v = 0; v < NVAR; v++) best[v].cpu = INFINITY;
  for (int k = 0; k < rounds; k++) {
    for (int j = 0; j < NVAR; j++) {
      int v = k % 2 ? NVAR - 1 - j : j;
      result r;
      if (run(v, periods, frames, dir, &r)) return 1;
      printf("round %d %s: cpu = %.3f s wall = %.3f s steps = %llu frames = %llu", k, var_name[v],
             r.cpu, r.wall, (unsigned long long)r.steps, (unsigned long long)r.frames);
      if (w_of(v)) {
        printf(" writer_share = %.3f %%", 100 * r.writer_wall / r.wall);
        /* the largest share over the rounds: a bound, not a best case */
        if (r.writer_wall / r.wall > share[v]) share[v] = r.writer_wall / r.wall;
      }
      printf("\n");
      fflush(stdout);
      if (r.cpu < best[v].cpu) best[v] = r;
    }
  }
  /* the writer's cost per frame, alternated like the runs; the share is
   * that of the frames of one period (frames + 1 with frame 0) in the
   * fastest plain period */
  double cost[NVAR] = {0, 0, INFINITY, INFINITY}, cost_xyz = INFINITY, cost_vtp = INFINITY,
         cost_ascii = INFINITY;
  const unsigned ascii = MS_TRAJ_VTP | MS_TRAJ_VTP_ASCII;
  for (int k = 0; k < rounds; k++) {
    for (int j = 0; j < 5; j++) {
      const int c = (j + k) % 5, v = c == 1 ? FIELDS : FILES;
      const unsigned f = c == 2   ? MS_TRAJ_XYZ
                         : c == 3 ? MS_TRAJ_VTP
                         : c == 4 ? ascii
                                  : MS_TRAJ_XYZ | MS_TRAJ_VTP;
      double pf;
      if (frame_cost(v, f, cost_frames, dir, &pf)) return 1;
      double *best_pf = c == 2 ? &cost_xyz : c == 3 ? &cost_vtp : c == 4 ? &cost_ascii : &cost[v];
      if (pf < *best_pf) *best_pf = pf;
    }
  }
  printf("frame_cpu: xyz alone = %.1f us vtp alone = %.1f us vtp ascii alone = %.1f us\n",
         1e6 * cost_xyz, 1e6 * cost_vtp, 1e6 * cost_ascii);
  for (int v = 0; v < NVAR; v++) {
    printf("%s: best_cpu = %.3f s ratio = %.4f", var_name[v], best[v].cpu,
           best[v].cpu / best[PLAIN].cpu);
    if (w_of(v))
      printf(" max_writer_share = %.3f %% frame_cpu = %.1f us frames_share = %.3f %%",
             100 * share[v], 1e6 * cost[v],
             100 * cost[v] * (frames * periods + 1) / best[PLAIN].cpu);
    printf("\n");
  }
  if (own_dir) {
    char cmd[700];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "bench_trajectory: could not remove %s\n", dir);
  }
  return 0;
}
