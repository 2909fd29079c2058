# The tests' support library, linked (never included) by the tests and by
# the benchmark that shares their reference: the exact periodic FCM by
# lattice sums (lattice_sums.c, with the periodic backend) and the scene
# fixture (fixture.c: swimmers, field, fluid and stepper in one call), and
# a decimal-comma locale (comma_locale.c).
ms_test_support_sources = files('fixture.c', 'comma_locale.c')
if ms_have_spectral
  ms_test_support_sources += files('lattice_sums.c')
endif
ms_test_support = static_library('ms_test_support', ms_test_support_sources,
                                 dependencies : magswim_static_dep)
ms_test_support_dep = declare_dependency(link_with : ms_test_support,
                                         include_directories : include_directories('.'))
