/* The distributed periodic solver (include/magswim/mpi_fluid.h) against the
 * serial one, run by mpiexec on 1, 2 and 3 ranks (tests/meson.build).
 *
 * Every rank builds the same scenes, solves them serially with
 * ms_fluid_solve() and distributed with its share of the particles, and
 * compares its particles' results bit for bit: the distributed solve adds
 * the same terms in the same order as the serial one (lib/mpi_solve.c), so
 * any difference, even of one ulp, is a failure. The scenes make stencils
 * cross slab boundaries and the periodic wrap, slabs thinner than a
 * stencil, a rank without particles, mixed radii and positions outside the
 * box. Then the errors: bad input on one rank fails the call on every rank
 * with the same status and message, and a later good call still works; an
 * alarm ends a rank that would wait for ever (the test then fails).
 * Exit status 0 when every check passed on every rank. */
#include <magswim/fluid.h>
#include <magswim/mpi_fluid.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mpi_check.h"

static double uniform(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

typedef struct scene {
  const char *name;
  ms_fcm_level level;
  size_t n;
  double box[3];
  double grid_tol;
  int torque; /* 0: none; 1: every rank's; 2: only even ranks pass theirs */
  int empty;  /* the last rank owns no particle */
  unsigned long long seed;
} scene;

/* This rank's share [lo, hi) of n particles: uneven on purpose (rank r gets
 * about (r + 1) parts), the last rank none when the scene says so. */
static void share(const scene *sc, size_t *lo, size_t *hi) {
  int parts = sc->empty && nranks > 1 ? nranks - 1 : nranks;
  size_t w = (size_t)parts * (size_t)(parts + 1) / 2, acc = 0;
  *lo = *hi = sc->n;
  for (int r = 0; r < parts; r++) {
    size_t len = r == parts - 1 ? sc->n - acc : sc->n * (size_t)(r + 1) / w;
    if (r == rank) {
      *lo = acc;
      *hi = acc + len;
    }
    acc += len;
  }
}

static void run_scene(const scene *sc) {
  size_t n = sc->n;
  double *a = malloc(n * sizeof(double)), *x = malloc(3 * n * sizeof(double));
  double *F = malloc(3 * n * sizeof(double)), *T = malloc(3 * n * sizeof(double));
  double *V = malloc(3 * n * sizeof(double)), *W = malloc(3 * n * sizeof(double));
  double *v = malloc(3 * n * sizeof(double)), *w = malloc(3 * n * sizeof(double));
  unsigned long long s = sc->seed;
  size_t lo, hi;
  share(sc, &lo, &hi);
  for (size_t i = 0; i < n; i++) {
    a[i] = i % 3 == 0 ? 1.0 : 0.7;
    for (int d = 0; d < 3; d++) {
      /* some outside the box: the solvers wrap them */
      x[3 * i + d] = (1.6 * uniform(&s) - 0.3) * sc->box[d];
      F[3 * i + d] = uniform(&s) - 0.5;
      T[3 * i + d] = uniform(&s) - 0.5;
    }
  }
  /* the scene's torques as the ranks pass them (zeros where a rank passes NULL) */
  int mine_t = sc->torque == 1 || (sc->torque == 2 && rank % 2 == 0);
  if (sc->torque == 2)
    for (size_t i = 0; i < n; i++) {
      size_t plo = 0, phi = 0;
      int save = rank;
      for (int r = 0; r < nranks; r++) {
        rank = r;
        share(sc, &plo, &phi);
        if (i >= plo && i < phi && r % 2 != 0) T[3 * i] = T[3 * i + 1] = T[3 * i + 2] = 0;
      }
      rank = save;
    }

  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = MS_FLUID_PERIODIC;
  p.level = sc->level;
  p.grid_tol = sc->grid_tol;
  memcpy(p.box, sc->box, sizeof p.box);
  ms_fluid *ser = NULL;
  ms_status st = ms_fluid_create(&p, n, a, &ser);
  CHECK(st == MS_OK, "%s: serial create: %s", sc->name, ms_strerror(st));
  st = ms_fluid_solve(ser, x, F, sc->torque ? T : NULL, V, W);
  CHECK(st == MS_OK, "%s: serial solve: %s", sc->name, ms_strerror(st));

  ms_mpi_fluid *f = NULL;
  char msg[256];
  st = ms_mpi_fluid_create(MPI_COMM_WORLD, &p, hi - lo, a + lo, &f, msg, sizeof msg);
  CHECK(st == MS_OK, "%s: create: %s", sc->name, msg);
  if (st != MS_OK) goto out;
  CHECK(ms_mpi_fluid_n_particles(f) == n && ms_mpi_fluid_first(f) == lo &&
            ms_mpi_fluid_n_local(f) == hi - lo,
        "%s: counts", sc->name);
  ms_fluid_params ps, pm;
  ms_fluid_get_params(ser, &ps);
  ms_mpi_fluid_get_params(f, &pm);
  CHECK(ps.grid[0] == pm.grid[0] && ps.grid[1] == pm.grid[1] && ps.grid[2] == pm.grid[2] &&
            ps.support == pm.support,
        "%s: grid %d %d %d / %d, serial %d %d %d / %d", sc->name, pm.grid[0], pm.grid[1],
        pm.grid[2], pm.support, ps.grid[0], ps.grid[1], ps.grid[2], ps.support);
  int x0, nx;
  ms_mpi_fluid_slab(f, &x0, &nx);
  int thin = nx > 0 && nx < pm.support, any_thin = 0;
  MPI_Allreduce(&thin, &any_thin, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  st = ms_mpi_fluid_solve(f, x + 3 * lo, F + 3 * lo, mine_t ? T + 3 * lo : NULL, v + 3 * lo,
                          w + 3 * lo);
  CHECK(st == MS_OK, "%s: solve: %s", sc->name, ms_mpi_fluid_last_error(f));
  double dv = 0, scale = 0;
  unsigned long nd = 0;
  for (size_t k = 3 * lo; k < 3 * hi; k++) {
    scale = fmax(scale, fmax(fabs(V[k]), fabs(W[k])));
    if (memcmp(&v[k], &V[k], sizeof(double)) != 0 || memcmp(&w[k], &W[k], sizeof(double)) != 0) {
      nd++;
      dv = fmax(dv, fmax(fabs(v[k] - V[k]), fabs(w[k] - W[k])));
    }
  }
  CHECK(nd == 0, "%s: %lu of %zu components differ from the serial solve, by up to %.3g of %.3g",
        sc->name, nd, 6 * (hi - lo), dv, scale);
  size_t nd_all = 0;
  MPI_Allreduce(&nd, &nd_all, 1, MPI_UNSIGNED_LONG, MPI_SUM, MPI_COMM_WORLD);
  if (rank == 0)
    printf("# %s: %zu particles, grid %d x %d x %d, support %d, %d ranks%s: %s\n", sc->name, n,
           pm.grid[0], pm.grid[1], pm.grid[2], pm.support, nranks,
           any_thin ? " (slabs thinner than a stencil)" : "",
           nd_all == 0 ? "bit for bit" : "DIFFERENT");
out:
  ms_mpi_fluid_destroy(f);
  ms_fluid_destroy(ser);
  free(a);
  free(x);
  free(F);
  free(T);
  free(V);
  free(W);
  free(v);
  free(w);
}

/* Every rank got st and the same message. */
static void check_agreed(ms_status st, ms_status want, const char *msg, const char *what) {
  CHECK(st == want, "%s: got %s, want %s (%s)", what, ms_status_name(st), ms_status_name(want),
        msg);
  int codes[2] = {(int)st, -(int)st}, red[2];
  MPI_Allreduce(codes, red, 2, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  CHECK(red[0] == -red[1], "%s: ranks returned different statuses", what);
  char root[256];
  snprintf(root, sizeof root, "%s", msg);
  MPI_Bcast(root, sizeof root, MPI_CHAR, 0, MPI_COMM_WORLD);
  CHECK(strcmp(root, msg) == 0, "%s: message \"%s\" differs from rank 0's \"%s\"", what, msg, root);
}

static void run_errors(void) {
  const size_t nl = 5, n = nl * (size_t)nranks;
  const int bad = nranks - 1; /* the rank that gets the bad input */
  double a[5] = {1, 1, 0.8, 1, 0.8};
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = MS_FLUID_PERIODIC;
  p.level = MS_FCM_TORQUES;
  p.box[0] = p.box[1] = p.box[2] = 12;
  char msg[256], want[64];
  snprintf(want, sizeof want, "rank %d: ", bad);
  ms_mpi_fluid *f = NULL;

  /* create: a bad radius, different parameters, an unsupported level */
  double ab[5];
  memcpy(ab, a, sizeof ab);
  if (rank == bad) ab[3] = -1;
  ms_status st = ms_mpi_fluid_create(MPI_COMM_WORLD, &p, nl, ab, &f, msg, sizeof msg);
  check_agreed(st, MS_ERR_INVALID, msg, "negative radius");
  CHECK(f == NULL && strncmp(msg, want, strlen(want)) == 0 && strstr(msg, "radius 3"),
        "negative radius: message \"%s\"", msg);
  ms_fluid_params q = p;
  if (rank == bad && nranks > 1) q.viscosity = 2;
  if (nranks > 1) {
    st = ms_mpi_fluid_create(MPI_COMM_WORLD, &q, nl, a, &f, msg, sizeof msg);
    check_agreed(st, MS_ERR_INVALID, msg, "different viscosity");
    CHECK(strstr(msg, "viscosity") != NULL, "different viscosity: message \"%s\"", msg);
  }
  q = p;
  q.level = MS_FCM_FULL;
  st = ms_mpi_fluid_create(MPI_COMM_WORLD, &q, nl, a, &f, msg, sizeof msg);
  check_agreed(st, MS_ERR_INVALID, msg, "full level");
  /* a box side shorter than a stencil, on every rank: the grid rule's own
   * error, found by every rank alike */
  q = p;
  q.box[1] = 1;
  st = ms_mpi_fluid_create(MPI_COMM_WORLD, &q, nl, a, &f, msg, sizeof msg);
  check_agreed(st, MS_ERR_BOX, msg, "short box");

  st = ms_mpi_fluid_create(MPI_COMM_WORLD, &p, nl, a, &f, msg, sizeof msg);
  check_agreed(st, MS_OK, msg, "good create");
  if (st != MS_OK) return;

  /* solve: a NaN position, a NULL force, on one rank; outputs untouched */
  double x[15], F[15], T[15], v[15], w[15];
  unsigned long long s = 7 + (unsigned long long)rank;
  for (int k = 0; k < 15; k++) {
    x[k] = 12 * uniform(&s);
    F[k] = uniform(&s) - 0.5;
    T[k] = uniform(&s) - 0.5;
    v[k] = w[k] = 42;
  }
  double keep = x[7];
  if (rank == bad) x[7] = NAN;
  st = ms_mpi_fluid_solve(f, x, F, T, v, w);
  snprintf(msg, sizeof msg, "%s", ms_mpi_fluid_last_error(f));
  check_agreed(st, MS_ERR_NONFINITE, msg, "NaN position");
  CHECK(strncmp(msg, want, strlen(want)) == 0 && strstr(msg, "position of particle 2"),
        "NaN position: message \"%s\"", msg);
  int untouched = 1;
  for (int k = 0; k < 15; k++) untouched &= v[k] == 42 && w[k] == 42;
  CHECK(untouched, "NaN position: outputs written");
  x[7] = keep;
  st = ms_mpi_fluid_solve(f, x, rank == bad ? NULL : F, T, v, w);
  snprintf(msg, sizeof msg, "%s", ms_mpi_fluid_last_error(f));
  check_agreed(st, MS_ERR_NULL, msg, "NULL force");
  CHECK(strstr(msg, "force is NULL") != NULL, "NULL force: message \"%s\"", msg);

  /* and the next good solve agrees with the serial one: no rank fell out of step */
  st = ms_mpi_fluid_solve(f, x, F, T, v, w);
  check_agreed(st, MS_OK, ms_mpi_fluid_last_error(f), "good solve after errors");
  double *X = malloc(3 * n * sizeof(double)), *FF = malloc(3 * n * sizeof(double));
  double *TT = malloc(3 * n * sizeof(double)), *V = malloc(3 * n * sizeof(double));
  double *W = malloc(3 * n * sizeof(double)), *A = malloc(n * sizeof(double));
  MPI_Allgather(x, 15, MPI_DOUBLE, X, 15, MPI_DOUBLE, MPI_COMM_WORLD);
  MPI_Allgather(F, 15, MPI_DOUBLE, FF, 15, MPI_DOUBLE, MPI_COMM_WORLD);
  MPI_Allgather(T, 15, MPI_DOUBLE, TT, 15, MPI_DOUBLE, MPI_COMM_WORLD);
  for (size_t i = 0; i < n; i++) A[i] = a[i % nl];
  ms_fluid *ser = NULL;
  st = ms_fluid_create(&p, n, A, &ser);
  if (st == MS_OK) st = ms_fluid_solve(ser, X, FF, TT, V, W);
  CHECK(st == MS_OK, "serial reference: %s", ms_strerror(st));
  CHECK(memcmp(v, V + 15 * rank, sizeof v) == 0 && memcmp(w, W + 15 * rank, sizeof w) == 0,
        "good solve after errors differs from the serial solve");
  ms_fluid_destroy(ser);
  free(X);
  free(FF);
  free(TT);
  free(V);
  free(W);
  free(A);
  ms_mpi_fluid_destroy(f);
  CHECK(ms_mpi_fluid_solve(NULL, x, F, T, v, w) == MS_ERR_NULL, "NULL handle");
  if (rank == 0) printf("# errors: agreed on every rank, %d ranks\n", nranks);
}

static void on_alarm(int sig) {
  (void)sig;
  static const char m[] = "test_mpi_fluid: a rank waited 90 s (a collective call hung)\n";
  ssize_t r = write(2, m, sizeof m - 1);
  (void)r;
  _exit(3);
}

int main(int argc, char **argv) {
  signal(SIGALRM, on_alarm);
  alarm(90);
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &nranks);
  const scene scenes[] = {
      /* a non-cubic box, both radii, torques: the rotlets spread */
      {"torques", MS_FCM_TORQUES, 40, {9, 11, 8}, 1e-4, 1, 0, 1},
      /* monopoles, self rotlets from the torques of the even ranks only */
      {"forces, some torques", MS_FCM_FORCES, 33, {10, 8, 9}, 1e-5, 2, 0, 2},
      /* no torques, the last rank owns nothing, a tight tolerance (wide stencils) */
      {"forces, an empty rank", MS_FCM_FORCES, 20, {7, 7, 7}, 1e-8, 0, 1, 3},
  };
  for (size_t k = 0; k < sizeof scenes / sizeof scenes[0]; k++) run_scene(&scenes[k]);
  run_errors();
  int total = 0;
  MPI_Allreduce(&failures, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (rank == 0) printf("%s: %d failed checks on %d ranks\n", total ? "FAIL" : "ok", total, nranks);
  MPI_Finalize();
  return total ? 1 : 0;
}
