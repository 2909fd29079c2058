# One compilation unit per concern. Units still under construction are picked
# up when their file exists, so parallel work can land one unit at a time.
ms_sources = files('status.c', 'internal.c', 'field.c', 'swimmer.c')
foreach u : ['magnetics', 'elastica', 'fcm_kernels', 'fcm_unbounded', 'fcm_spectral',
             'fluid', 'farfield', 'stepper', 'stepper_explicit', 'stepper_implicit',
             'checkpoint', 'stiffness']
  if fs.is_file(u + '.c')
    ms_sources += files(u + '.c')
  endif
endforeach
ms_sources += files('fcm_wall.c')

ms_c_args = ['-DMS_BUILDING_LIBRARY']
if fs.is_file('fcm_spectral.c')
  ms_c_args += ['-DMS_HAVE_SPECTRAL']
endif
if ms_have_openmp
  ms_c_args += ['-DMS_HAVE_OPENMP']
endif
if ms_have_fftw_omp
  ms_c_args += ['-DMS_HAVE_FFTW_OMP']
endif

# The objects are compiled once and shared by both libraries; the tests link
# the static archive so they can reach internal (hidden) functions.
libmagswim = both_libraries('magswim', ms_sources, version_h,
  include_directories : ms_inc,
  dependencies : ms_deps,
  c_args : ms_c_args,
  gnu_symbol_visibility : 'hidden',
  version : meson.project_version(),
  soversion : ms_soversion,
  install : true)

magswim_dep = declare_dependency(link_with : libmagswim.get_shared_lib(),
  include_directories : ms_inc, sources : version_h, dependencies : ms_deps)
magswim_static_dep = declare_dependency(link_with : libmagswim.get_static_lib(),
  include_directories : [ms_inc, include_directories('.')], sources : version_h,
  dependencies : ms_deps)
