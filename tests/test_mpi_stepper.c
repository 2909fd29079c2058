/* The distributed clustered stepper (include/magswim/mpi_stepper.h) against
 * the serial clustered path, run by mpiexec on 1, 2 and 3 ranks
 * (tests/meson.build).
 *
 * Rank 0 steps the scene (8 paper swimmers 1.5 L apart: 8 clusters)
 * serially; the ranks then step it together and compare every position bit
 * for bit: a cluster is advanced by the same code from the same inputs on
 * whichever rank owns it and the exchanges only copy values
 * (lib/mpi_stepper.c), so one ulp of difference is a failure. Rank 0's
 * checkpoint must be the serial stepper's state byte for byte. Then:
 * - a failure inside one rank's clusters (its field refuses past a time)
 *   fails the call on every rank with one message, puts the scene back at
 *   the interval's start on every rank, and the run then goes on exactly
 *   as the serial one that never failed;
 * - a checkpoint written on size - 1 ranks (2 of 3) and read on all of
 *   them continues bit for bit as the serial run;
 * - bad input on one rank (a moved swimmer, a NULL field, another t_end, a
 *   missing or truncated checkpoint) fails the call on every rank with the
 *   same status and message, and a later call works.
 * An alarm ends a rank that waits for more than 120 s (the test fails).
 * Exit status 0 when every check passed on every rank. */
#include <magswim/magswim.h>
#include <magswim/mpi_stepper.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { S = 8, NP = 16 }; /* swimmers, particles each (paper swimmer) */

#include "mpi_check.h"

/* The planar field of ms_dimensionless_default (H0 = 1, h0 = 1, omega =
 * 1), refusing past *limit: the failure put into one rank's clusters. */
static ms_status planar_until(double t, double H[3], void *user) {
  const double *limit = user;
  if (t > *limit) return MS_ERR_CALLBACK;
  H[0] = 1.0;
  H[1] = sin(t);
  H[2] = 0.0;
  return MS_OK;
}

typedef struct scene {
  ms_swimmer *sw[S];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper_params p;
  ms_path_params pp;
  double T, L, limit;
} scene;

/* The swimmers of test_swarm's lattice (side by side 1.5 L apart, head to
 * tail a length more, jittered by 0.1 L and turned by up to 0.2 rad). */
static void scene_make(scene *sc) {
  memset(sc, 0, sizeof *sc);
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  ms_swimmer_params swp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  ms_dimensionless_to_params(&d, &swp, &fp);
  sc->limit = INFINITY;
  fp.kind = MS_FIELD_CALLBACK;
  fp.callback = planar_until;
  fp.user = &sc->limit;
  CHECK(ms_field_create(&fp, &sc->field) == MS_OK, "field");
  sc->T = ms_field_period(sc->field);
  ms_swimmer_params_derived(&swp, &sc->L, NULL);
  unsigned long long seed = 20261218;
  for (int k = 0; k < S; k++) {
    CHECK(ms_swimmer_create(&swp, &sc->sw[k]) == MS_OK, "swimmer");
    double c[3] = {(double)(k / 2) * 2.5 * sc->L, (double)(k % 2) * 1.5 * sc->L, 0.0};
    for (int e = 0; e < 3; e++) {
      seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
      c[e] += ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * 0.2 * sc->L;
    }
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    double a = ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * 0.4;
    double frame[9] = {cos(a), sin(a), 0, -sin(a), cos(a), 0, 0, 0, 1};
    CHECK(ms_swimmer_place(sc->sw[k], c, frame) == MS_OK, "place");
  }
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.viscosity = d.viscosity;
  qp.level = MS_FCM_TORQUES;
  CHECK(ms_fluid_create_for_swimmers(&qp, sc->sw, S, &sc->fluid) == MS_OK, "fluid");
  ms_stepper_params_default(&sc->p);
  ms_path_params_default(&sc->pp);
  sc->pp.path = MS_PATH_CLUSTERS;
}

static void scene_free(scene *sc) {
  ms_fluid_destroy(sc->fluid);
  for (int k = 0; k < S; k++) ms_swimmer_destroy(sc->sw[k]);
  ms_field_destroy(sc->field);
}

static void positions(const scene *sc, double *x) {
  for (int k = 0; k < S; k++) ms_swimmer_get_positions(sc->sw[k], x + 3 * NP * k, 3 * NP);
}

/* The same status and message on every rank (rank 0's broadcast). */
static void check_agreed(ms_status st, const char *msg, ms_status want, const char *part,
                         const char *what) {
  char root[256] = "";
  int code = (int)st;
  if (rank == 0) snprintf(root, sizeof root, "%s", msg);
  MPI_Bcast(root, (int)sizeof root, MPI_CHAR, 0, MPI_COMM_WORLD);
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  CHECK(st == want, "%s: status %d, want %d (%s)", what, (int)st, (int)want, msg);
  CHECK(code == (int)st && strcmp(root, msg) == 0, "%s: '%s' here, '%s' on rank 0", what, msg,
        root);
  CHECK(strstr(msg, part) != NULL, "%s: '%s' does not name '%s'", what, msg, part);
}

/* Every position of the distributed stepper against a serial run's. */
static void check_positions(const ms_mpi_stepper *m, const double *want, const char *what) {
  double got[3 * NP * S];
  CHECK(ms_mpi_stepper_get_positions(m, got, sizeof got / sizeof got[0]) == MS_OK, "positions");
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < 3 * NP * S; i++)
    if (memcmp(got + i, want + i, sizeof(double)) != 0 && bad++ == 0) first = i;
  CHECK(bad == 0, "%s: %zu coordinates differ from the serial run, first %zu: %.17g vs %.17g", what,
        bad, first, got[first], want[first]);
}

static ms_mpi_stepper *make(MPI_Comm comm, scene *sc) {
  ms_mpi_stepper *m = NULL;
  char msg[256];
  ms_status st = ms_mpi_stepper_create(comm, &sc->p, &sc->pp, sc->sw, S, sc->field, sc->fluid, &m,
                                       msg, sizeof msg);
  CHECK(st == MS_OK && m, "create: %s", msg);
  return m;
}

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &nranks);
  alarm(120);
  const int last = nranks - 1;

  /* the serial reference on rank 0: positions at t1 and t2, state at t1 */
  scene ref;
  scene_make(&ref);
  const double t1 = ref.T / 64, t2 = ref.T / 32;
  double pos1[3 * NP * S], pos2[3 * NP * S];
  unsigned long long len1 = 0;
  unsigned char *state1 = NULL;
  if (rank == 0) {
    ms_stepper *s = NULL;
    char msg[256];
    CHECK(ms_stepper_create_path(&ref.p, &ref.pp, ref.sw, S, ref.field, ref.fluid, &s, msg,
                                 sizeof msg) == MS_OK,
          "serial create: %s", msg);
    CHECK(ms_stepper_n_clusters(s) == S, "%zu clusters, want one per swimmer",
          ms_stepper_n_clusters(s));
    CHECK(ms_stepper_advance(s, t1) == MS_OK, "serial: %s", ms_stepper_last_error(s));
    positions(&ref, pos1);
    len1 = ms_stepper_state_size(s);
    state1 = malloc(len1);
    ms_stepper_save(s, state1, len1);
    CHECK(ms_stepper_advance(s, t2) == MS_OK, "serial: %s", ms_stepper_last_error(s));
    positions(&ref, pos2);
    ms_stepper_destroy(s);
  }
  MPI_Bcast(pos1, 3 * NP * S, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  MPI_Bcast(pos2, 3 * NP * S, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  scene_free(&ref);
  char path[2][128];
  int pid = (int)getpid();
  MPI_Bcast(&pid, 1, MPI_INT, 0, MPI_COMM_WORLD);
  for (int k = 0; k < 2; k++)
    snprintf(path[k], sizeof path[k], "%s/mpi_stepper_%d_%d.ckpt",
             getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", pid, k);

  /* 1. all ranks: positions and checkpoint against the serial run */
  scene a;
  scene_make(&a);
  ms_mpi_stepper *m = make(MPI_COMM_WORLD, &a);
  if (m) {
    size_t c0, nc, npart;
    ms_mpi_stepper_clusters(m, &c0, &nc, &npart);
    CHECK(ms_mpi_stepper_n_clusters(m) == S && npart == nc * NP, "clusters");
    /* balanced by particles: of 8 equal clusters the busiest rank holds
     * ceil(8 / P), the least contiguous ranges allow */
    unsigned long long mine = npart, most = 0;
    MPI_Allreduce(&mine, &most, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
    CHECK(most == (unsigned long long)(NP * ((S + nranks - 1) / nranks)),
          "the busiest rank holds %llu particles", most);
    ms_status st = ms_mpi_stepper_advance(m, t1);
    CHECK(st == MS_OK, "advance: %s", ms_mpi_stepper_last_error(m));
    CHECK(ms_mpi_stepper_time(m) == t1, "time %.17g, want %.17g", ms_mpi_stepper_time(m), t1);
    check_positions(m, pos1, "all ranks at t1");
    st = ms_mpi_stepper_checkpoint_write(m, path[0]);
    CHECK(st == MS_OK, "checkpoint write: %s", ms_mpi_stepper_last_error(m));
    if (rank == 0) {
      FILE *f = fopen(path[0], "rb");
      unsigned char *b = malloc(len1 + 1);
      size_t got = f && b ? fread(b, 1, len1 + 1, f) : 0;
      if (f) fclose(f);
      CHECK(got == len1 && memcmp(b, state1, len1) == 0,
            "checkpoint (%zu bytes) is not the serial state (%llu bytes)", got, len1);
      free(b);
    }

    /* 2. a failure in the last rank's clusters: every rank fails, back at t1 */
    a.limit = rank == last ? t1 + 1e-9 * a.T : INFINITY;
    st = ms_mpi_stepper_advance(m, t2);
    char want[32];
    snprintf(want, sizeof want, "rank %d: cluster", last);
    check_agreed(st, ms_mpi_stepper_last_error(m), MS_ERR_CALLBACK, want, "failing rank");
    if (rank == 0) printf("failing rank's message: %s\n", ms_mpi_stepper_last_error(m));
    CHECK(ms_mpi_stepper_time(m) == t1, "time %.17g after the failure, want %.17g",
          ms_mpi_stepper_time(m), t1);
    check_positions(m, pos1, "after the failure");
    a.limit = INFINITY;
    st = ms_mpi_stepper_advance(m, t2);
    CHECK(st == MS_OK, "advance after the failure: %s", ms_mpi_stepper_last_error(m));
    check_positions(m, pos2, "all ranks at t2, after a failure");

    /* 3. bad input on one rank */
    if (nranks > 1) {
      st = ms_mpi_stepper_advance(m, rank == last ? t2 * 2 : t2 * 3);
      check_agreed(st, ms_mpi_stepper_last_error(m), MS_ERR_INVALID, "t_end", "another t_end");
    }
    st = ms_mpi_stepper_checkpoint_read(m, "/nonexistent/dir/ckpt");
    check_agreed(st, ms_mpi_stepper_last_error(m), MS_ERR_IO, "rank 0: cannot open",
                 "missing checkpoint");
    if (rank == 0) { /* a truncated copy of the checkpoint */
      FILE *f = fopen(path[1], "wb");
      if (f) {
        fwrite(state1, 1, len1 / 2, f);
        fclose(f);
      }
    }
    st = ms_mpi_stepper_checkpoint_read(m, path[1]);
    check_agreed(st, ms_mpi_stepper_last_error(m), MS_ERR_FORMAT, "rank 0", "truncated checkpoint");
    check_positions(m, pos2, "after the refused reads");
    ms_mpi_stepper_destroy(m);
  }
  scene_free(&a);
  {
    scene b;
    scene_make(&b);
    if (rank == last) { /* one swimmer moved by 1e-9 L on the last rank */
      double x[3 * NP];
      ms_swimmer_get_positions(b.sw[3], x, 3 * NP);
      for (int i = 0; i < 3 * NP; i += 3) x[i] += nranks > 1 ? 1e-9 * b.L : 0;
      ms_swimmer_set_positions(b.sw[3], x, 3 * NP);
    }
    char msg[256];
    ms_mpi_stepper *z = NULL;
    ms_status st = ms_mpi_stepper_create(MPI_COMM_WORLD, &b.p, &b.pp, b.sw, S, b.field, b.fluid, &z,
                                         msg, sizeof msg);
    if (nranks > 1) {
      check_agreed(st, msg, MS_ERR_INVALID, "swimmer 3, particle 0", "moved swimmer");
      CHECK(z == NULL, "a handle on failure");
    }
    ms_mpi_stepper_destroy(z);
    z = NULL;
    st = ms_mpi_stepper_create(MPI_COMM_WORLD, &b.p, &b.pp, b.sw, S, rank == last ? NULL : b.field,
                               b.fluid, &z, msg, sizeof msg);
    char want[32];
    snprintf(want, sizeof want, "rank %d: field", last);
    check_agreed(st, msg, MS_ERR_NULL, want, "NULL field");
    ms_mpi_stepper_destroy(z);
    scene_free(&b);
  }

  /* 4. a checkpoint of size - 1 ranks (1 on one rank) read on all */
  MPI_Comm sub;
  const int writers = nranks > 1 ? nranks - 1 : 1;
  MPI_Comm_split(MPI_COMM_WORLD, rank < writers ? 0 : MPI_UNDEFINED, rank, &sub);
  if (sub != MPI_COMM_NULL) {
    scene c;
    scene_make(&c);
    ms_mpi_stepper *w = make(sub, &c);
    if (w) {
      CHECK(ms_mpi_stepper_advance(w, t1) == MS_OK, "writers: %s", ms_mpi_stepper_last_error(w));
      CHECK(ms_mpi_stepper_checkpoint_write(w, path[0]) == MS_OK, "write: %s",
            ms_mpi_stepper_last_error(w));
    }
    ms_mpi_stepper_destroy(w);
    scene_free(&c);
    MPI_Comm_free(&sub);
  }
  scene r;
  scene_make(&r);
  m = make(MPI_COMM_WORLD, &r);
  if (m) {
    ms_status st = ms_mpi_stepper_checkpoint_read(m, path[0]);
    CHECK(st == MS_OK, "read on %d ranks: %s", nranks, ms_mpi_stepper_last_error(m));
    CHECK(ms_mpi_stepper_time(m) == t1, "time %.17g after the read", ms_mpi_stepper_time(m));
    check_positions(m, pos1, "read back at t1");
    st = ms_mpi_stepper_advance(m, t2);
    CHECK(st == MS_OK, "advance after the read: %s", ms_mpi_stepper_last_error(m));
    check_positions(m, pos2, "written on fewer ranks, at t2");
    ms_mpi_stepper_destroy(m);
  }
  scene_free(&r);
  CHECK(ms_mpi_stepper_advance(NULL, t1) == MS_ERR_NULL, "NULL handle");
  if (rank == 0) {
    remove(path[0]);
    remove(path[1]);
  }
  free(state1);

  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (rank == 0) printf("%s: %d failure(s) on %d rank(s)\n", all ? "FAIL" : "ok", all, nranks);
  MPI_Finalize();
  return all ? 1 : 0;
}
