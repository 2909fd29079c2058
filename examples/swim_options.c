/* swim's option table; see swim_options.h. */
#include "swim_options.h"

int swim_parse(int argc, char **argv, swim_options *o) {
  *o = (swim_options){.converge = 1e-4, .periods = 12, .min_periods = 3};
  ex_config *c = &o->c;
  ex_config_default(c);
  int field = c->field, level = c->level, backend = c->backend, method = c->method;
  int tol_given = 0;
  const ex_opt opts[] = {
      {"field", EX_CHOICE, &field, .choices = ex_field_choices,
       .help = "applied field, eq. (23) or (26)"},
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM multipoles kept"},
      {"backend", EX_CHOICE, &backend, .choices = ex_backend_choices, .help = "fluid domain"},
      {"stepper", EX_CHOICE, &method, .choices = ex_method_choices, .help = "time integration"},
      {"Mn", EX_DOUBLE, &c->Mn, .help = "magnetoelastic number (24)", EX_POSITIVE},
      {"Sp", EX_DOUBLE, &c->Sp, .help = "sperm number (25)", EX_POSITIVE},
      {"h0", EX_DOUBLE, &c->h0, .help = "field ratio", .min = 0, .bounds = EX_GE_MIN},
      {"N", EX_INT, &c->N, .help = "beads in the filament", .min = 1, .max = MS_MAX_BEADS,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"R", EX_DOUBLE, &c->R, .help = "tethered sphere radius in bead radii", EX_POSITIVE},
      {"tol", EX_DOUBLE, &c->tol, .given = &tol_given,
       .help = "adaptive step tolerance (implicit); 0: fixed steps",
       .deflt = "3e-5; 0 with --dt or explicit", .min = 0, .max = 1e-2,
       .bounds = EX_GE_MIN | EX_LT_MAX},
      {"dt", EX_DOUBLE, &c->dt,
       .help = "time step in 1/omega: fixed steps of dt (the first\n"
               "step with --tol); required by the explicit stepper",
       .deflt = "none: adaptive", EX_POSITIVE},
      {"penalty", EX_DOUBLE, &c->penalty_scale,
       .help = "link tension penalty, multiple of the default", EX_POSITIVE},
      {"periods", EX_INT, &o->periods, .help = "largest number of field periods", .min = 1,
       .bounds = EX_GE_MIN},
      {"min-periods", EX_INT, &o->min_periods, .help = "periods before convergence is judged",
       .min = 2, .bounds = EX_GE_MIN},
      {"converge", EX_DOUBLE, &o->converge, .help = "stop when U changes by less than X relative",
       EX_POSITIVE},
      {"box", EX_DOUBLE, &c->box, .help = "periodic box side in bead radii", .deflt = "8 L",
       EX_POSITIVE},
      {"grid-tol", EX_DOUBLE, &c->grid_tol, .help = "periodic grid tolerance", EX_POSITIVE},
      {"output", EX_STRING, &o->output,
       .help = "trajectory as XYZ frames with extra columns (see docs/swim.md)"},
      {"output-every", EX_INT, &o->output_every,
       .help = "accepted steps between trajectory frames (adaptive steps:\n"
               "frames at uneven times)",
       .deflt = "T / (20 first dt)", .min = 1, .bounds = EX_GE_MIN},
      {"quiet", EX_FLAG, &o->quiet, .help = "no progress on stderr"},
      EX_OPT_END};
  const ex_cli cli = {"swim",
                      "Simulates one magnetic swimmer until its speed per field period "
                      "converges.",
                      opts, NULL};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return r;
  c->field = (ms_field_kind)field;
  c->level = (ms_fcm_level)level;
  c->backend = (ms_fluid_backend)backend;
  c->method = (ms_method)method;
  /* adaptive by default: 3e-5 keeps U within 0.04 % of its converged value at
   * every level and field (docs/choosing.md), with about 350 steps per period */
  if (!tol_given) c->tol = (c->method == MS_METHOD_IMPLICIT && c->dt == 0) ? SWIM_DEFAULT_TOL : 0.0;
  if (c->method == MS_METHOD_EXPLICIT && c->tol > 0)
    return ex_cli_error(&cli, "--tol needs the implicit stepper");
  if (c->method == MS_METHOD_EXPLICIT && c->dt == 0)
    return ex_cli_error(&cli,
                        "--stepper=explicit needs --dt (stable below about 3e-7 at the "
                        "defaults)");
  return EX_CLI_RUN;
}
