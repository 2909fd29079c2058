/* ms_fluid_create_ex says why a create failed, for failures that only the
 * backend can see (the periodic box against the particles' support, a user
 * grid against the tolerance) as well as plain parameter errors. */
#include "ms_test.h"

#include <magswim/magswim.h>

#include <string.h>

static void test_periodic_refusals_explained(void **state) {
  (void)state;
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = MS_FLUID_PERIODIC;
  p.box[0] = p.box[1] = p.box[2] = 6.0;
  const double radii[2] = {1.0, 2.385};
  ms_fluid *f = (ms_fluid *)&p;
  char msg[256];
  /* a box shorter than the wider particle's Gaussian support */
  assert_status(ms_fluid_create_ex(&p, 2, radii, &f, msg, sizeof msg), MS_ERR_BOX);
  assert_null(f);
  assert_non_null(strstr(msg, "support"));
  /* a user grid too coarse for the tolerance */
  p.box[0] = p.box[1] = p.box[2] = 40.0;
  p.grid[0] = p.grid[1] = p.grid[2] = 8;
  assert_status(ms_fluid_create_ex(&p, 2, radii, &f, msg, sizeof msg), MS_ERR_GRID);
  assert_non_null(strstr(msg, "grid"));
  /* a parameter error, and success clears the message */
  p.grid[0] = p.grid[1] = p.grid[2] = 0;
  p.viscosity = -1;
  assert_status(ms_fluid_create_ex(&p, 2, radii, &f, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "viscosity"));
  ms_fluid_params_default(&p);
  assert_status(ms_fluid_create_ex(&p, 2, radii, &f, msg, sizeof msg), MS_OK);
  assert_string_equal(msg, "");
  ms_fluid_destroy(f);
  /* a tiny buffer gets a truncated, terminated message; NULL gets none */
  char tiny[8];
  p.viscosity = 0;
  assert_status(ms_fluid_create_ex(&p, 2, radii, &f, tiny, sizeof tiny), MS_ERR_INVALID);
  assert_int_equal(strlen(tiny), sizeof tiny - 1);
  assert_status(ms_fluid_create_ex(&p, 2, radii, &f, NULL, 0), MS_ERR_INVALID);
  assert_status(ms_fluid_create_ex(&p, 2, NULL, &f, msg, sizeof msg), MS_ERR_NULL);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_periodic_refusals_explained),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
