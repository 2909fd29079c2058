# CMake package configuration beside magswim.pc: libdir/cmake/magswim holds
# magswimConfig.cmake (the imported target magswim::magswim) and
# magswimConfigVersion.cmake; with MPI, libdir/cmake/magswim_mpi the MPI
# library's (magswim::magswim_mpi). Paths are relative to the installed
# file, so a copied prefix keeps working.
cmake = import('cmake')
ms_cmake_packages = ['magswim']
if ms_have_mpi
  ms_cmake_packages += ['magswim_mpi']
endif
foreach name : ms_cmake_packages
  conf = configuration_data()
  conf.set('MS_VERSION', meson.project_version())
  # Directories inside the prefix are written relative to it, others as given.
  foreach d : ['includedir', 'libdir']
    v = get_option(d)
    conf.set('MS_' + d.to_upper(), fs.is_absolute(v) ? v : '${PACKAGE_PREFIX_DIR}/' + v)
  endforeach
  conf.set('MS_SHARED_FILE', 'lib' + name + '.so.' + meson.project_version())
  conf.set('MS_SONAME', 'lib' + name + '.so.' + ms_soversion)
  cmake.configure_package_config_file(name : name,
    input : name + 'Config.cmake.in', configuration : conf)
  cmake.write_basic_package_version_file(name : name, version : meson.project_version(),
    compatibility : 'SameMajorVersion')
endforeach
