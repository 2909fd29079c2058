// A C++ program driving a small scene through the C API: one swimmer of five
// beads with a tethered sphere of radius 2 in the planar field (eq. 23), FCM
// forces + torques in an unbounded fluid, implicit steps of T/200.
//
// It shows how to hold libmagswim handles in C++: each one lives in a
// std::unique_ptr whose deleter is the matching ms_*_destroy, so handles are
// freed on every path, exceptions included; members of Scene are declared in
// creation order, so C++ destroys them in the reverse order, which is the
// order the borrowing rules ask for (the stepper before what it borrows).
// Every status is checked, and a failure becomes an exception carrying the
// status name and the handle's message.
//
// Run: build/examples/cxx_scene [periods]   (default 1)
#include <magswim/magswim.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

// A failed libmagswim call.
class Error : public std::runtime_error {
 public:
  Error(const std::string &what, ms_status st, const char *detail)
      : std::runtime_error(what + ": " + ms_status_name(st) + " (" + ms_strerror(st) + ")" +
                           (detail && *detail ? std::string(": ") + detail : std::string())),
        status(st) {}
  ms_status status;
};

void check(ms_status st, const char *what, const char *detail = nullptr) {
  if (st != MS_OK) throw Error(what, st, detail);
}

// One deleter type per handle, so unique_ptr stays the size of a pointer.
struct FieldDeleter {
  void operator()(ms_field *f) const { ms_field_destroy(f); }
};
struct SwimmerDeleter {
  void operator()(ms_swimmer *s) const { ms_swimmer_destroy(s); }
};
struct FluidDeleter {
  void operator()(ms_fluid *f) const { ms_fluid_destroy(f); }
};
struct StepperDeleter {
  void operator()(ms_stepper *s) const { ms_stepper_destroy(s); }
};
using Field = std::unique_ptr<ms_field, FieldDeleter>;
using Swimmer = std::unique_ptr<ms_swimmer, SwimmerDeleter>;
using Fluid = std::unique_ptr<ms_fluid, FluidDeleter>;
using Stepper = std::unique_ptr<ms_stepper, StepperDeleter>;

class Scene {
 public:
  explicit Scene(int n_beads) {
    ms_dimensionless d;
    check(ms_dimensionless_default(&d), "dimensionless defaults");
    d.n_beads = n_beads;
    ms_field_params fp;
    check(ms_field_params_default(&fp), "field defaults");
    ms_swimmer_params sp;
    check(ms_dimensionless_to_params(&d, &sp, &fp), "Mn, Sp to parameters");
    // R/L of the paper would make the sphere smaller than a bead for N = 5
    sp.sphere_radius = 2.0;

    ms_field *f = nullptr;
    check(ms_field_create(&fp, &f), "field");
    field_.reset(f);

    // creation says why it failed; the parameter check also names the field
    ms_swimmer *s = nullptr;
    ms_status st = ms_swimmer_create(&sp, &s);
    if (st != MS_OK) {
      char msg[256] = "";
      ms_swimmer_params_check(&sp, msg, sizeof msg);
      throw Error("swimmer", st, msg);
    }
    swimmer_.reset(s);
    const double centre[3] = {0, 0, 0}, frame[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    check(ms_swimmer_place(swimmer_.get(), centre, frame), "place");

    ms_fluid_params qp;
    check(ms_fluid_params_default(&qp), "fluid defaults");
    qp.level = MS_FCM_TORQUES;
    ms_swimmer *list[1] = {swimmer_.get()};
    ms_fluid *q = nullptr;
    check(ms_fluid_create_for_swimmers(&qp, list, 1, &q), "fluid");
    fluid_.reset(q);

    ms_stepper_params tp;
    check(ms_stepper_params_default(&tp), "stepper defaults");
    period_ = ms_field_period(field_.get());
    tp.dt = period_ / 200;
    tp.tol = 0;  // fixed steps of dt
    ms_stepper *t = nullptr;
    st = ms_stepper_create(&tp, list, 1, field_.get(), fluid_.get(), &t);
    if (st != MS_OK) {
      char msg[256] = "";
      ms_stepper_params_check(&tp, msg, sizeof msg);
      throw Error("stepper", st, msg);
    }
    stepper_.reset(t);
    sp_ = sp;
  }

  // Advances one field period; the scaled speed U = -dx / (T L omega) of the
  // sphere's centre over it (positive: swimming towards -x, free end first).
  double period_speed() {
    double c0[3], c1[3];
    check(ms_swimmer_sphere_centre(swimmer_.get(), c0), "sphere centre");
    double t_end = ms_stepper_time(stepper_.get()) + period_;
    ms_status st = ms_stepper_advance(stepper_.get(), t_end);
    if (st != MS_OK) throw Error("advance", st, ms_stepper_last_error(stepper_.get()));
    check(ms_swimmer_sphere_centre(swimmer_.get(), c1), "sphere centre");
    double L = 0;
    check(ms_swimmer_params_derived(&sp_, &L, nullptr), "filament length");
    ms_field_params fp;
    check(ms_field_get_params(field_.get(), &fp), "field parameters");
    return -(c1[0] - c0[0]) / (period_ * L * fp.omega);
  }

  // The complete integrator state, as bytes owned by a vector.
  std::vector<unsigned char> save() const {
    std::vector<unsigned char> b(ms_stepper_state_size(stepper_.get()));
    check(ms_stepper_save(stepper_.get(), b.data(), b.size()), "save");
    return b;
  }

  void restore(const std::vector<unsigned char> &b) {
    ms_status st = ms_stepper_restore(stepper_.get(), b.data(), b.size());
    if (st != MS_OK) throw Error("restore", st, ms_stepper_last_error(stepper_.get()));
  }

  std::vector<double> positions() const {
    std::vector<double> p(3 * ms_swimmer_n_particles(swimmer_.get()));
    check(ms_swimmer_get_positions(swimmer_.get(), p.data(), p.size()), "positions");
    return p;
  }

  const ms_stepper *stepper() const { return stepper_.get(); }

 private:
  // Declaration order is creation order: destruction runs bottom-up, the
  // stepper first, then what it borrowed.
  Field field_;
  Swimmer swimmer_;
  Fluid fluid_;
  Stepper stepper_;
  ms_swimmer_params sp_{};
  double period_ = 0;
};

}  // namespace

int main(int argc, char **argv) {
  int periods = 1;
  if (argc > 1) {
    char *end = nullptr;
    long v = std::strtol(argv[1], &end, 10);
    if (end == argv[1] || *end != '\0' || v < 1 || v > 1000) {
      std::fprintf(stderr, "usage: cxx_scene [periods, 1..1000]\n");
      return 2;
    }
    periods = static_cast<int>(v);
  }
  std::printf("libmagswim %s (compiled against %s)\n", ms_version_string(), MS_VERSION_STRING);
  try {
    Scene scene(5);
    double U = 0;
    for (int p = 1; p <= periods; p++) {
      U = scene.period_speed();
      std::printf("period %d: U = %.7f\n", p, U);
    }
    // Checkpoint round trip: one more period from a saved state, twice,
    // gives the same positions bit for bit.
    std::vector<unsigned char> ck = scene.save();
    scene.period_speed();
    std::vector<double> first = scene.positions();
    scene.restore(ck);
    scene.period_speed();
    std::vector<double> second = scene.positions();
    bool same = first == second;
    std::printf("steps = %llu\nmax_length_error = %.3g\nrestart bit-for-bit = %s\n",
                static_cast<unsigned long long>(ms_stepper_steps(scene.stepper())),
                ms_stepper_max_length_error(scene.stepper()), same ? "yes" : "no");
    // Errors arrive as exceptions, and the handles are still freed.
    try {
      std::vector<unsigned char> bad(ck.begin(), ck.begin() + ck.size() / 2);
      scene.restore(bad);
      std::printf("a truncated checkpoint was accepted\n");
      return 1;
    } catch (const Error &e) {
      std::printf("refused as expected: %s\n", e.what());
    }
    if (!same || !std::isfinite(U) || !(U > 0)) return 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "cxx_scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
