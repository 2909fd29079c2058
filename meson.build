project('libmagswim', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0.0',
  default_options : ['c_std=c11', 'warning_level=2', 'buildtype=debugoptimized',
                     'default_library=both'])

# The release number (project version) and the ABI number move separately:
# bump soversion whenever a public struct layout or signature changes.
ms_soversion = '0'

cc = meson.get_compiler('c')
fs = import('fs')

m_dep = cc.find_library('m', required : true)
blas_dep = dependency('openblas')
ms_deps = [m_dep, blas_dep]
# The periodic (spectral FCM) backend needs FFTW: built when it is found.
fftw_dep = dependency('fftw3', required : get_option('periodic'))
ms_have_spectral = fftw_dep.found()
if ms_have_spectral
  ms_deps += fftw_dep
endif

# OpenMP kernels; FFTW's OpenMP build (libfftw3_omp) shares the same thread
# pool, where libfftw3_threads would start a second one.
omp_dep = dependency('openmp', required : get_option('openmp'))
ms_have_openmp = omp_dep.found()
ms_have_fftw_omp = false
if ms_have_openmp
  ms_deps += omp_dep
  # Debian's libfftw3_omp is built against gcc's libgomp: with another
  # compiler's runtime (clang: libomp) the process would load two.
  fftw_omp_dep = cc.find_library('fftw3_omp', required : false)
  if (ms_have_spectral and cc.get_id() == 'gcc' and fftw_omp_dep.found() and
      cc.has_function('fftw_planner_nthreads', dependencies : [fftw_omp_dep, fftw_dep, omp_dep],
                      prefix : '#include <fftw3.h>'))
    ms_deps += fftw_omp_dep
    ms_have_fftw_omp = true
  endif
endif

# The distributed periodic solver (include/magswim/mpi_fluid.h), a library of its
# own (magswim_mpi) so that a program without MPI never links it: MPI and
# FFTW's MPI transforms (libfftw3_mpi), over the periodic backend.
mpi_opt = get_option('mpi').require(ms_have_spectral,
  error_message : 'the MPI build distributes the periodic backend, which needs FFTW')
mpi_dep = dependency('mpi', language : 'c', required : mpi_opt)
ms_have_mpi = false
if mpi_dep.found()
  fftw_mpi_dep = cc.find_library('fftw3_mpi', required : mpi_opt)
  if fftw_mpi_dep.found() and cc.has_header('fftw3-mpi.h', dependencies : [mpi_dep, fftw_dep],
                                            required : mpi_opt)
    ms_have_mpi = true
  endif
endif

add_project_arguments('-D_POSIX_C_SOURCE=200809L', language : 'c')
# Every rounding as written: a compiler may otherwise fuse a * b + c into one
# FMA (clang folds constants that way even on targets without FMA), and the
# default swimmer's R = 6 came out 2 ulp short under clang.
add_project_arguments(cc.get_supported_arguments('-ffp-contract=off'), language : 'c')

subdir('include/magswim')
subdir('lib')
subdir('pkgconfig')
if get_option('default_library') != 'static'
  subdir('cmake')
endif
subdir('python')
subdir('docs')
subdir('tests/support')
subdir('examples')
if get_option('tests')
  subdir('tests')
endif
