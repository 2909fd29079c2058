# The magswim Python package (ctypes over the shared library, NumPy arrays).
# Installed into the Python module directory of the interpreter meson runs
# on, with _config.py naming the installed library; <build>/python holds a
# copy whose _config.py names the build tree's library, for the tests.
pymod = import('python')
py = pymod.find_installation(required : get_option('python'))
ms_have_python = py.found() and get_option('default_library') != 'static'
if ms_have_python
  ms_py_sources = ['__init__.py', '_arrays.py', '_handle.py', '_library.py', '_params.py', 'errors.py',
                   'farfield.py', 'field.py', 'fluid.py', 'stepper.py', 'swimmer.py', 'trajectory.py',
                   'threads.py']
  ms_py_dir = py.get_install_dir() / 'magswim'
  ms_py_files = []
  foreach f : ms_py_sources
    ms_py_files += files('magswim' / f)
  endforeach
  py.install_sources(ms_py_files, subdir : 'magswim')
  configure_file(input : 'magswim/_config.py.in', output : '_config.py',
    configuration : {'LIBRARY' : get_option('prefix') / get_option('libdir')
                                 / 'libmagswim.so.' + ms_soversion,
                     'VERSION' : meson.project_version()},
    install : true, install_dir : ms_py_dir)
  subdir('magswim')
endif
