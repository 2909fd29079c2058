# The example programs are thin mains over one support library: the option
# parser (options.c), the plot launcher (plot.c) and the clocks (clock.c),
# which the benchmarks link too (ex_common); the one-swimmer simulation
# (support.c), swim's command line, the sweeps (sweep.c), the force-dipole
# figures (dipole.c) and the two-swimmer measurement (pair_*.c).
# The support library is compiled against the headers only: the programs
# link the shared library exactly as a user's program would, the benchmarks
# and the tests link the static one (internal timers and entry points).
if get_option('examples')
  ex_headers_dep = magswim_dep.partial_dependency(compile_args : true, includes : true,
                                                  sources : true)
  ex_common = static_library('ex_common', ['options.c', 'plot.c', 'clock.c', 'lattice.c'],
                              dependencies : ex_headers_dep)
  ex_support = static_library('ex_support',
    ['support.c', 'swim_options.c', 'sweep.c', 'dipole.c', 'pair_isolated.c', 'pair_track.c',
     'pair_run.c', 'pair_sweep.c', 'pair_fig.c', 'suspension_analysis.c', 'suspension_scene.c',
     'suspension_run.c', 'suspension_options.c', 'suspension_paths.c', 'swarm_compare.c'],
    link_with : ex_common, dependencies : ex_headers_dep)
  ex_support_dep = declare_dependency(link_with : [ex_support, ex_common],
                                      include_directories : include_directories('.'))
  # name -> program, for the command-line and documentation checks (tests/)
  ex_programs = {}
  foreach e : ['swim', 'fig1_speed_vs_sp', 'fig9_planar_dipole', 'fig10_rotating_dipole',
               'bench_stepper', 'bench_units', 'stability_map', 'accuracy_chart', 'fig2_side_planar',
               'fig3_side_rotating_snapshots', 'fig4_side_rotating', 'fig6_consecutive_snapshots',
               'fig7_consecutive', 'fig8_no_magnetic', 'fig1_wall', 'bench_wall',
               'bench_trajectory', 'suspension', 'bench_swarm', 'bench_periodic_step',
               'swarm_accuracy', 'swarm_pairs']
    ex_programs += {e : executable(e, e + '.c', dependencies : [ex_support_dep, magswim_dep],
                                   install : false)}
  endforeach
  foreach e : ['bench_forces', 'bench_fcm', 'bench_parallel']
    ex_programs += {e : executable(e, e + '.c', link_with : ex_common,
                                   dependencies : magswim_static_dep, install : false)}
  endforeach
  if ms_have_spectral
    ex_programs += {'bench_spectral' : executable('bench_spectral', ['bench_spectral.c', 'periodic_scenes.c'],
      link_with : ex_common, dependencies : [magswim_static_dep, ms_test_support_dep],
      install : false)}
    ex_programs += {'bench_ewald' : executable('bench_ewald', ['bench_ewald.c', 'periodic_scenes.c'],
      link_with : ex_common, dependencies : [magswim_static_dep, ms_test_support_dep],
      install : false)}
  endif
  # The distributed solve's timing (docs/mpi.md), launched by mpiexec: not
  # among the programs the command-line checks run bare.
  if ms_have_mpi
    executable('bench_mpi_fluid', 'bench_mpi_fluid.c', link_with : ex_common,
               dependencies : magswim_mpi_static_dep, install : false)
    executable('bench_mpi_stepper', 'bench_mpi_stepper.c', link_with : ex_common,
               dependencies : magswim_mpi_static_dep, install : false)
  endif
  # The main job installed as the command magswim-swim (docs/swim.md); its
  # rpath finds the library in the same prefix.
  executable('magswim-swim', 'swim.c', dependencies : [ex_support_dep, magswim_dep],
             install : true, install_rpath : get_option('prefix') / get_option('libdir'))
  # C++ use of the C API (RAII wrappers), built when a C++ compiler is available.
  if add_languages('cpp', required : false)
    executable('cxx_scene', 'cxx_scene.cpp', dependencies : magswim_dep,
               override_options : ['cpp_std=c++17'], install : false)
  endif
endif
# The examples' sources, as documentation: <datadir>/doc/magswim/examples.
install_subdir('.', install_dir : get_option('datadir') / 'doc' / 'magswim' / 'examples',
               strip_directory : true, exclude_files : ['meson.build'])
