# The build tree's copy of the package (<build>/python/magswim), loading the
# library just built: PYTHONPATH=<build>/python.
ms_py_build = []
foreach f : ms_py_sources
  ms_py_build += fs.copyfile(f)
endforeach
configure_file(input : '_config.py.in', output : '_config.py',
  configuration : {'LIBRARY' : libmagswim.get_shared_lib().full_path(),
                   'VERSION' : meson.project_version()})
