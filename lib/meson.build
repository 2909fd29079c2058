# One compilation unit per concern.
ms_sources = files(
  'status.c', 'internal.c', 'workspace.c', 'field.c', 'swimmer.c',
  # forces and the far field
  'magnetics.c', 'elastica.c', 'farfield.c',
  # the fluid: kernels, the unbounded backend, the handle, the stepper's mobility
  'fcm_kernels.c', 'fcm_unbounded.c', 'fcm_wall.c', 'fluid.c',
  'mobility_create.c', 'mobility_dense.c', 'mobility_split.c', 'mobility_solve.c', 'mobility_image.c',
  # the far field between groups of particles (many swimmers)
  'harmonic.c', 'group_tree.c', 'fcm_far.c', 'mag_far.c', 'near_pairs.c',
  # the stepper
  'jacobian.c', 'newton.c', 'newton_matrix.c',
  'stepper_scene.c', 'stepper_state.c', 'stepper_rhs.c',
  'stepper_handle.c', 'stepper_explicit.c', 'stepper_implicit.c', 'checkpoint.c', 'stiffness.c',
  # the path of a scene: dense, or clusters coupled by far fields
  'swarm.c', 'stepper_path.c',
  # the trajectory writer (include/magswim/trajectory.h)
  'trajectory.c', 'trajectory_xyz.c', 'trajectory_vtk.c', 'trajectory_text.c',
  'number_text.c')

ms_c_args = ['-DMS_BUILDING_LIBRARY']
# The periodic backend is built when FFTW is found (meson option periodic).
if ms_have_spectral
  ms_sources += files('spectral_grid.c', 'spectral_spread.c', 'fcm_spectral.c',
                      'ewald_kernel.c', 'ewald_real.c', 'ewald_grid.c', 'fcm_ewald.c',
                      'stresslet_cg.c')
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

# The distributed solvers (include/magswim/mpi_fluid.h, mpi_stepper.h):
# libmagswim_mpi, linked by MPI programs beside libmagswim. The shared
# library carries a private copy of the serial library's units (the
# stepper's internals are hidden in libmagswim.so): its version script
# exports ms_mpi_* only and binds the rest inside it. The static archive
# leaves them to libmagswim.a, which an MPI program links anyway.
if ms_have_mpi
  ms_mpi_sources = files('mpi_fluid.c', 'mpi_solve.c', 'mpi_stepper.c')
  ms_mpi_deps = ms_deps + [mpi_dep, fftw_mpi_dep]
  ms_mpi_map = meson.current_source_dir() / 'mpi.map'
  libmagswim_mpi = shared_library('magswim_mpi', ms_mpi_sources, version_h,
    objects : libmagswim.get_shared_lib().extract_all_objects(recursive : true),
    include_directories : ms_inc,
    dependencies : ms_mpi_deps,
    c_args : ms_c_args,
    link_args : ['-Wl,--version-script=' + ms_mpi_map],
    link_depends : files('mpi.map'),
    gnu_symbol_visibility : 'hidden',
    version : meson.project_version(),
    soversion : ms_soversion,
    install : true)
  libmagswim_mpi_static = static_library('magswim_mpi', ms_mpi_sources, version_h,
    include_directories : ms_inc,
    dependencies : ms_mpi_deps,
    c_args : ms_c_args,
    gnu_symbol_visibility : 'hidden',
    install : get_option('default_library') != 'shared')
  magswim_mpi_dep = declare_dependency(link_with : [libmagswim_mpi, libmagswim.get_shared_lib()],
    include_directories : ms_inc, sources : version_h, dependencies : ms_mpi_deps)
  # the benchmark's: both archives, internal headers (phase timings)
  magswim_mpi_static_dep = declare_dependency(
    link_with : [libmagswim_mpi_static, libmagswim.get_static_lib()],
    include_directories : [ms_inc, include_directories('.')], sources : version_h,
    dependencies : ms_mpi_deps)
endif
