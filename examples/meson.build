# Example programs link the shared library exactly as a user's program would.
if get_option('examples')
  foreach e : ['swim', 'bench_forces', 'bench_fcm', 'bench_spectral']
    if fs.is_file(e + '.c')
      executable(e, e + '.c', dependencies : e.startswith('bench_') ? magswim_static_dep : magswim_dep, install : false)
    endif
  endforeach
endif
