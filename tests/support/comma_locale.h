/* A locale whose decimal point is not '.', for the tests that check the
 * library's text does not follow LC_NUMERIC: an installed one, else de_DE
 * built by localedef into a temporary directory (named by LOCPATH). */
#ifndef MS_TEST_COMMA_LOCALE_H
#define MS_TEST_COMMA_LOCALE_H

/* Makes LC_NUMERIC such a locale and returns 1, with dir the temporary
 * directory ("" if none was made); returns 0 when none is to be had (no
 * locale installed, localedef missing or failing), LC_NUMERIC back at "C". */
int tf_comma_locale(char dir[64]);

/* LC_NUMERIC back to "C" and dir (if any) removed. */
void tf_comma_locale_end(const char *dir);

#endif
