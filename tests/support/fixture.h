/* The scene most tests start from, in one call: swimmers built from the
 * dimensionless groups and placed straight (sphere at its centre, chain
 * along +x behind it), the field, the fluid and the stepper. A test fills
 * a spec from tf_spec_default(), changes what it is about, and makes the
 * scene; what it does with it stays in the test. */
#ifndef MS_TEST_FIXTURE_H
#define MS_TEST_FIXTURE_H

#include <magswim/magswim.h>

#include <stddef.h>
#include <stdint.h>

typedef struct tf_spec {
  ms_dimensionless d;        /* the swimmer and the units [ms_dimensionless_default] */
  double sphere_radius;      /* > 0: the tethered sphere's radius, replacing d.R_over_L
                                (the paper's R/L makes it smaller than a bead when N is
                                small) [2] */
  ms_field_params field;     /* kind and phase; H0 and omega come from d [default, planar] */
  size_t n_swimmers;         /* 1 or 2 [1] */
  double centre[2][3];       /* each sphere's centre [the origin] */
  ms_fluid_params fluid;     /* level, backend, box...; the viscosity comes from d [default] */
  ms_stepper_params stepper; /* [default] */
  int steps_per_period;      /* > 0: stepper.dt = the field's period / steps_per_period [0] */
  double t_pre;              /* > 0: the swimmers are first run to t_pre with fixed implicit
                                steps of t_pre / 300 (past the straight start's fast
                                initial layer) and the stepper starts there [0] */
} tf_spec;

typedef struct tf_scene {
  ms_swimmer *sw[2];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  ms_swimmer_params sp;
  ms_field_params fp;
  size_t np; /* particles of one swimmer */
  double L;  /* filament length */
  double T;  /* field period */
} tf_scene;

void tf_spec_default(tf_spec *s);

/* The soft scene for the explicit method: Mn = 1, Sp = 6, whose link rates
 * are about 160 times lower than at Mn = 10, Sp = 3 (kappa goes as Sp^-4,
 * the magnetic tension as Mn kappa), so explicit steps of 5e-4 are stable. */
void tf_spec_soft(tf_spec *s);

/* Makes the scene. On failure destroys what it made, writes what failed
 * into msg (len bytes, may be NULL) and returns the status. */
ms_status tf_scene_make(const tf_spec *spec, tf_scene *s, char *msg, size_t len);

/* Destroys the scene (a zeroed or partly made one too). */
void tf_scene_free(tf_scene *s);

/* The stepper's saved state (ms_stepper_save) in a new buffer of *len
 * bytes, for comparing states to the bit; NULL if it cannot be made. */
unsigned char *tf_state_bytes(const ms_stepper *st, size_t *len);

/* FNV-1a over n bytes, the checkpoint checksum (lib/checkpoint.c), so that
 * a test can forge a checkpoint whose checksum is right. */
uint64_t tf_fnv1a(const unsigned char *p, size_t n);

#endif
