pkg = import('pkgconfig')
pkg.generate(libmagswim,
  name : 'magswim',
  filebase : 'magswim',
  description : 'Simulation of artificial magnetic microswimmers (dipoles, elastic links, FCM)',
  url : 'https://example.invalid/libmagswim',
  libraries_private : ['-lm'])

# MPI programs: libmagswim_mpi over libmagswim, MPI's own flags (mpi.h).
if ms_have_mpi
  pkg.generate(libmagswim_mpi,
    name : 'magswim-mpi',
    filebase : 'magswim-mpi',
    description : 'libmagswim\'s periodic fluid solver and clustered stepper distributed over MPI ranks',
    url : 'https://example.invalid/libmagswim',
    requires : ['magswim', mpi_dep],
    libraries_private : ['-lfftw3_mpi'])
endif
