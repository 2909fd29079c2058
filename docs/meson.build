# The API reference: `ninja -C <build> docs` runs doxygen on the public
# headers when doxygen is installed. Any doxygen warning (an undocumented
# public symbol, a wrong @param) fails the target: see docs/Doxyfile.in.
doxygen = find_program('doxygen', required : false)
if doxygen.found()
  doxy_conf = configuration_data()
  doxy_conf.set('VERSION', meson.project_version())
  doxy_conf.set('SRCDIR', meson.project_source_root())
  doxy_conf.set('BUILDDIR', meson.project_build_root())
  doxy_conf.set('OUTDIR', meson.current_build_dir())
  doxyfile = configure_file(input : 'Doxyfile.in', output : 'Doxyfile',
                            configuration : doxy_conf)
  # doxygen writes the warnings to a log; show them and fail on any.
  run_target('docs', command : [find_program('sh'), '-c',
    '"$1" "$2"; rc=$?; [ -s "$3" ] && cat "$3" >&2; exit $rc', 'sh',
    doxygen, doxyfile, meson.current_build_dir() / 'doxygen-warnings.log'])
endif
