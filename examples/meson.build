# Example programs link the shared library exactly as a user's program
# would; benchmarks link the static one to reach internal timers.
if get_option('examples')
  ex_support = static_library('ex_support', ['support.c', 'sweep.c', 'pair.c'], dependencies : magswim_dep)
  ex_support_dep = declare_dependency(link_with : ex_support, dependencies : magswim_dep)
  foreach e : ['swim', 'fig1_speed_vs_sp', 'fig9_planar_dipole', 'fig10_rotating_dipole',
               'bench_stepper', 'bench_units', 'stability_map', 'accuracy_chart', 'fig2_side_planar', 'fig3_side_rotating_snapshots', 'fig4_side_rotating', 'fig6_consecutive_snapshots', 'fig7_consecutive', 'fig8_no_magnetic']
    if fs.is_file(e + '.c')
      executable(e, e + '.c', dependencies : ex_support_dep, install : false)
    endif
  endforeach
  foreach e : ['bench_forces', 'bench_fcm', 'bench_spectral', 'bench_parallel']
    if fs.is_file(e + '.c')
      executable(e, e + '.c', dependencies : magswim_static_dep, install : false)
    endif
  endforeach
  # C++ use of the C API (RAII wrappers), built when a C++ compiler is available.
  if fs.is_file('cxx_scene.cpp') and add_languages('cpp', required : false)
    executable('cxx_scene', 'cxx_scene.cpp', dependencies : magswim_dep,
               override_options : ['cpp_std=c++17'], install : false)
  endif
endif
