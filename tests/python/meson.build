# The Python package's tests: pytest on the build tree's copy of the package
# (<build>/python), one meson test per file. Skipped under sanitizers (the
# instrumented library cannot be loaded into an uninstrumented Python) and
# when NumPy or pytest is missing (.ci/deps.sh installs them).
if ms_have_python and get_option('b_sanitize') == 'none'
  py_test = pymod.find_installation(modules : ['numpy', 'pytest'], required : false)
  if py_test.found()
    py_test_env = environment({
      'PYTHONPATH' : meson.project_build_root() / 'python',
      'PYTHONDONTWRITEBYTECODE' : '1',
      'MAGSWIM_LIBRARY' : '',  # the build tree's _config.py names the library
      'MAGSWIM_BUILD_ROOT' : meson.project_build_root(),
      'OPENBLAS_NUM_THREADS' : '1', 'OMP_NUM_THREADS' : '1', 'OMP_WAIT_POLICY' : 'passive',
      'MPLBACKEND' : 'Agg'})
    py_test_deps = [libmagswim.get_shared_lib(), ms_py_build]
    foreach t : ['layout', 'params', 'errors', 'swimmer', 'field', 'fluid', 'stepper', 'farfield', 'trajectory',
                 'docs']
      test('python_' + t, py_test,
        args : ['-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                meson.current_source_dir() / 'test_' + t + '.py'],
        env : py_test_env, suite : ['python'], depends : py_test_deps, timeout : 300)
    endforeach
  endif
endif
