/* Status strings and the run-time version, both generated from one source. */
#include "internal.h"

#include <magswim/version.h>

const char *ms_strerror(ms_status status) {
  switch (status) {
#define MS_TEXT_CASE_(name, value, text) \
  case name:                             \
    return text;
    MS_STATUS_TABLE(MS_TEXT_CASE_)
#undef MS_TEXT_CASE_
  }
  return "unknown status";
}

const char *ms_status_name(ms_status status) {
  switch (status) {
#define MS_NAME_CASE_(name, value, text) \
  case name:                             \
    return #name;
    MS_STATUS_TABLE(MS_NAME_CASE_)
#undef MS_NAME_CASE_
  }
  return "MS_UNKNOWN";
}

const char *ms_version_string(void) { return MS_VERSION_STRING; }

int ms_version_number(void) { return MS_VERSION_NUMBER; }
