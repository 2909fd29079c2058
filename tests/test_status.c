/* Status table and version: every code has a distinct name and message. */
#include "ms_test.h"

#include <magswim/magswim.h>

#include <string.h>

static const ms_status all_codes[] = {
#define MS_LIST_(name, value, text) name,
    MS_STATUS_TABLE(MS_LIST_)
#undef MS_LIST_
};
#define N_CODES (sizeof all_codes / sizeof all_codes[0])

static void test_codes_pinned(void **state) {
  (void)state;
  /* values are part of the ABI: pin the first and a late one */
  assert_int_equal(MS_OK, 0);
  assert_int_equal(MS_ERR_NULL, 1);
  assert_int_equal(MS_ERR_OVERLAP, 7);
  assert_int_equal(MS_ERR_BOX, 17);
  for (size_t i = 0; i < N_CODES; i++) assert_int_equal((int)all_codes[i], (int)i);
}

static void test_strings_distinct(void **state) {
  (void)state;
  for (size_t i = 0; i < N_CODES; i++) {
    const char *m = ms_strerror(all_codes[i]);
    const char *n = ms_status_name(all_codes[i]);
    assert_non_null(m);
    assert_non_null(n);
    assert_true(strlen(m) > 3);
    assert_true(strncmp(n, "MS_", 3) == 0);
    for (size_t j = 0; j < i; j++) {
      assert_true(strcmp(m, ms_strerror(all_codes[j])) != 0);
      assert_true(strcmp(n, ms_status_name(all_codes[j])) != 0);
    }
  }
  assert_string_equal(ms_status_name(MS_ERR_OVERLAP), "MS_ERR_OVERLAP");
}

static void test_unknown_code(void **state) {
  (void)state;
  assert_string_equal(ms_strerror((ms_status)9999), "unknown status");
  assert_string_equal(ms_status_name((ms_status)-3), "MS_UNKNOWN");
}

static void test_version(void **state) {
  (void)state;
  assert_string_equal(ms_version_string(), MS_VERSION_STRING);
  assert_int_equal(ms_version_number(), MS_VERSION_NUMBER);
  char buf[32];
  snprintf(buf, sizeof buf, "%d.%d.%d", MS_VERSION_MAJOR, MS_VERSION_MINOR, MS_VERSION_PATCH);
  assert_string_equal(buf, ms_version_string());
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_codes_pinned),
      cmocka_unit_test(test_strings_distinct),
      cmocka_unit_test(test_unknown_code),
      cmocka_unit_test(test_version),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
