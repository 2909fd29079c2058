/* swim's option table; see swim_options.h. */
#include "swim_options.h"

/* The trajectory's formats and fields from --output, --output-format and
 * --output-fields; the format options without --output are refused, and so
 * is a format that contradicts FILE's ending. */
static int output_choice(const ex_cli *cli, swim_options *o, int format, const int *fields,
                         size_t n_fields, int frames_given) {
  for (size_t k = 0; k < n_fields; k++) o->output_fields |= (unsigned)fields[k];
  if (!o->output) {
    if (format || n_fields || frames_given)
      return ex_cli_error(cli, "--%s needs --output=FILE",
                          format     ? "output-format"
                          : n_fields ? "output-fields"
                                     : "frames-per-period");
    return EX_CLI_RUN;
  }
  unsigned named = ex_output_formats(o->output);
  if (named == (MS_TRAJ_XYZ | MS_TRAJ_VTP)) named = 0; /* no ending: the option decides */
  if (format && named && (unsigned)format != named)
    return ex_cli_error(cli, "--output=%s names %s files, not --output-format=%s", o->output,
                        named == MS_TRAJ_XYZ ? "XYZ" : "ParaView",
                        format == MS_TRAJ_XYZ   ? "xyz"
                        : format == MS_TRAJ_VTP ? "vtp"
                                                : "both");
  o->output_formats = format ? (unsigned)format : named ? named : MS_TRAJ_XYZ | MS_TRAJ_VTP;
  return EX_CLI_RUN;
}

int swim_parse(int argc, char **argv, swim_options *o) {
  *o = (swim_options){.converge = 1e-4, .periods = 12, .min_periods = 3, .frames_per_period = 20};
  ex_config *c = &o->c;
  ex_config_default(c);
  int field = c->field, level = c->level, backend = c->backend, method = c->method;
  int tol_given = 0, frames_given = 0;
  enum { FMT_AUTO, FMT_XYZ = MS_TRAJ_XYZ, FMT_VTP = MS_TRAJ_VTP, FMT_BOTH = FMT_XYZ | FMT_VTP };
  static const ex_choice formats[] = {
      {"auto", FMT_AUTO}, {"xyz", FMT_XYZ}, {"vtp", FMT_VTP}, {"both", FMT_BOTH}, {NULL, 0}};
  static const ex_choice field_choices[] = {{"moments", MS_TRAJ_MOMENTS},
                                            {"forces", MS_TRAJ_FORCES},
                                            {"velocities", MS_TRAJ_VELOCITIES},
                                            {NULL, 0}};
  int format = FMT_AUTO, fields[3];
  size_t n_fields = 0;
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
      {"output", EX_STRING, &o->output, .arg = "FILE",
       .help = "record the run: FILE.xyz extended XYZ (OVITO, ASE), FILE.pvd\n"
               "ParaView (a .vtp per frame); see docs/swim.md"},
      {"output-format", EX_CHOICE, &format, .choices = formats,
       .help = "trajectory format; auto: from FILE's ending (.xyz: xyz,\n"
               ".pvd or .vtp: vtp, otherwise both)"},
      {"frames-per-period", EX_INT, &o->frames_per_period, .given = &frames_given,
       .help = "trajectory frames per field period, at fixed times", .min = 1, .max = 10000,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"output-fields", EX_CHOICES, fields, .choices = field_choices, .count = &n_fields,
       .max_count = 3, .distinct = 1,
       .help = "optional per-particle data in every frame", .deflt = "none"},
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
  return output_choice(&cli, o, format, fields, n_fields, frames_given);
}
