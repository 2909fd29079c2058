/* suspension's option table; see suspension.h. */
#include "suspension.h"

#include <math.h>

static const ex_choice region_choices[] = {
    {"sphere", SUSP_SPHERE}, {"box", SUSP_BOX}, {NULL, 0}};
static const ex_choice on_off[] = {{"on", 1}, {"off", 0}, {NULL, 0}};

int susp_parse(int argc, char **argv, susp_options *o) {
  *o = (susp_options){.periods = 30,
                      .check_periods = 2,
                      .samples = 16,
                      .frames = 1,
                      .coupling = 1,
                      .neighbour = 1.5,
                      .snapshot_every = 10,
                      .out = "suspension",
                      .gp_dir = "docs/figures",
                      .plot = 1};
  ex_config *c = &o->c;
  ex_config_default(c);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  c->tol = tp.tol; /* the library's default */
  o->layout = (susp_layout){.n = 16, .density = 0.1, .region = SUSP_SPHERE, .gap = 2};
  int field = c->field, level = c->level, backend = c->backend, region = o->layout.region;
  int swimmers = (int)o->layout.n, seed = 1, no_plot = 0;
  double spread_deg = 10;
  const ex_opt opts[] = {
      {"field", EX_CHOICE, &field, .choices = ex_field_choices,
       .help = "applied field, eq. (23) or (26)"},
      {"swimmers", EX_INT, &swimmers, .help = "swimmers in the suspension", .min = 1,
       .max = 100000, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"density", EX_DOUBLE, &o->layout.density, .arg = "N",
       .help = "number density, swimmers per L^3 (L: filament length)", EX_POSITIVE},
      {"region", EX_CHOICE, &region, .choices = region_choices,
       .help = "where the swimmers' midpoints are drawn (uniformly)"},
      {"spread", EX_DOUBLE, &spread_deg, .arg = "DEG",
       .help = "initial axes uniform in a cone of this half-angle\n"
               "about -x (the field's axis; 180: isotropic)",
       .min = 0, .max = 180, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"gap", EX_DOUBLE, &o->layout.gap, .arg = "A",
       .help = "smallest surface gap between swimmers, in bead radii,\n"
               "along their lone motion over --check-periods",
       EX_POSITIVE},
      {"check-periods", EX_INT, &o->check_periods,
       .help = "periods of each swimmer's lone motion from the start\n"
               "that the placement keeps apart",
       .min = 1, .max = 20, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"seed", EX_INT, &seed, .help = "seed of the positions and axes", .min = 0,
       .bounds = EX_GE_MIN},
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM multipoles kept"},
      {"backend", EX_CHOICE, &backend, .choices = ex_backend_choices,
       .help = "fluid domain (periodic: the box of --region=box)"},
      {"coupling", EX_CHOICE, &o->coupling, .choices = on_off,
       .help = "magnetic forces between beads of different swimmers"},
      {"tol", EX_DOUBLE, &c->tol, .help = "adaptive step tolerance; 0: fixed steps of T/1000",
       .min = 0, .max = 1e-2, .bounds = EX_GE_MIN | EX_LT_MAX},
      {"Mn", EX_DOUBLE, &c->Mn, .help = "magnetoelastic number (24)", EX_POSITIVE},
      {"Sp", EX_DOUBLE, &c->Sp, .help = "sperm number (25)", EX_POSITIVE},
      {"h0", EX_DOUBLE, &c->h0, .help = "field ratio", .min = 0, .bounds = EX_GE_MIN},
      {"periods", EX_INT, &o->periods, .help = "field periods to run", .min = 1,
       .bounds = EX_GE_MIN},
      {"samples", EX_INT, &o->samples,
       .help = "equally spaced states per period for the mean axes\nand the beat", .min = 4,
       .max = 1000, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"neighbour", EX_DOUBLE, &o->neighbour, .arg = "R",
       .help = "neighbours for the phase locking: midpoints closer\nthan R L", EX_POSITIVE},
      {"out", EX_STRING, &o->out, .arg = "PREFIX",
       .help = "files PREFIX.csv, PREFIX_snapshots.csv, PREFIX.xyz, ..."},
      {"frames-per-period", EX_INT, &o->frames,
       .help = "trajectory frames per field period, at fixed times\n(0: no trajectory)", .min = 0,
       .max = 1000, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"trajectory", EX_STRING, &o->trajectory, .arg = "FILE",
       .help = "the trajectory: FILE.xyz extended XYZ, FILE.pvd ParaView,\n"
               "no ending both (docs/trajectory.md) [PREFIX.xyz]"},
      {"snapshot-every", EX_INT, &o->snapshot_every, .arg = "K",
       .help = "periods between snapshots (0: the start and the end)", .min = 0,
       .bounds = EX_GE_MIN},
      {"checkpoint", EX_FLAG, &o->checkpoint,
       .help = "write PREFIX.ckpt and PREFIX_isolated.ckpt every period"},
      {"resume", EX_FLAG, &o->resume,
       .help = "continue from the checkpoints (same options; the\n"
               "trajectory goes to PREFIX_from<period>.xyz)"},
      {"gp-dir", EX_STRING, &o->gp_dir, .arg = "DIR",
       .help = "where suspension_order.gp and suspension_snapshots.gp are"},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not run gnuplot"},
      {"quiet", EX_FLAG, &o->quiet, .help = "no progress on stderr"},
      EX_OPT_END};
  const ex_cli cli = {
      "suspension",
      "Runs a suspension of magnetic swimmers (the paper's swimmer, Mn = 10, Sp = 3,\n"
      "h0 = 1, N = 15, R = 6a) beside one isolated swimmer in the same field, and\n"
      "measures per field period the speeds, the orientational order, the tail beat\n"
      "against the isolated swimmer's and the phase locking of neighbours.",
      opts,
      "Units: lengths in bead radii a, times in 1/omega; the CSV scales speeds by\n"
      "L omega and distances by L (docs/suspension.md)."};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return r;
  c->field = (ms_field_kind)field;
  c->level = (ms_fcm_level)level;
  c->backend = (ms_fluid_backend)backend;
  o->layout.region = (susp_region)region;
  o->layout.n = (size_t)swimmers;
  o->layout.seed = (uint64_t)seed;
  o->layout.spread = spread_deg * M_PI / 180;
  o->layout.periodic = ex_backend_periodic(c->backend);
  o->plot = !no_plot;
  if (o->resume) o->checkpoint = 1;
  if (o->layout.periodic && o->layout.region != SUSP_BOX)
    return ex_cli_error(&cli, "--backend=periodic or ewald needs --region=box (the periodic box)");
  return EX_CLI_RUN;
}
