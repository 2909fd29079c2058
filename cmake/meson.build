# CMake package configuration beside magswim.pc: libdir/cmake/magswim holds
# magswimConfig.cmake (the imported target magswim::magswim) and
# magswimConfigVersion.cmake. Paths are relative to the installed file, so a
# copied prefix keeps working.
cmake = import('cmake')
ms_cmake_conf = configuration_data()
ms_cmake_conf.set('MS_VERSION', meson.project_version())
# Directories inside the prefix are written relative to it, others as given.
foreach d : ['includedir', 'libdir']
  v = get_option(d)
  ms_cmake_conf.set('MS_' + d.to_upper(), fs.is_absolute(v) ? v : '${PACKAGE_PREFIX_DIR}/' + v)
endforeach
ms_cmake_conf.set('MS_SHARED_FILE', 'libmagswim.so.' + meson.project_version())
ms_cmake_conf.set('MS_SONAME', 'libmagswim.so.' + ms_soversion)
cmake.configure_package_config_file(name : 'magswim',
  input : 'magswimConfig.cmake.in', configuration : ms_cmake_conf)
cmake.write_basic_package_version_file(name : 'magswim', version : meson.project_version(),
  compatibility : 'SameMajorVersion')
# The MPI library's (libdir/cmake/magswim_mpi): magswim::magswim_mpi.
if ms_have_mpi
  ms_cmake_mpi = configuration_data()
  ms_cmake_mpi.set('MS_VERSION', meson.project_version())
  foreach d : ['includedir', 'libdir']
    v = get_option(d)
    ms_cmake_mpi.set('MS_' + d.to_upper(), fs.is_absolute(v) ? v : '${PACKAGE_PREFIX_DIR}/' + v)
  endforeach
  ms_cmake_mpi.set('MS_SHARED_FILE', 'libmagswim_mpi.so.' + meson.project_version())
  ms_cmake_mpi.set('MS_SONAME', 'libmagswim_mpi.so.' + ms_soversion)
  cmake.configure_package_config_file(name : 'magswim_mpi',
    input : 'magswim_mpiConfig.cmake.in', configuration : ms_cmake_mpi)
  cmake.write_basic_package_version_file(name : 'magswim_mpi', version : meson.project_version(),
    compatibility : 'SameMajorVersion')
endif
