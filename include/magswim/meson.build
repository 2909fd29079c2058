ver = meson.project_version().split('.')
version_conf = configuration_data()
version_conf.set('MS_VERSION_MAJOR', ver[0])
version_conf.set('MS_VERSION_MINOR', ver[1])
version_conf.set('MS_VERSION_PATCH', ver[2])
version_conf.set_quoted('MS_VERSION_STRING', meson.project_version())
version_h = configure_file(input : 'version.h.in', output : 'version.h',
                           configuration : version_conf)

ms_public_headers = files('magswim.h', 'export.h', 'status.h', 'field.h', 'swimmer.h', 'fluid.h',
                          'stepper.h', 'farfield.h', 'trajectory.h')
install_headers(ms_public_headers, version_h, subdir : 'magswim')
ms_inc = include_directories('..', '.')
if ms_have_mpi
  install_headers('mpi_fluid.h', 'mpi_stepper.h', subdir : 'magswim')
endif
