pkg = import('pkgconfig')
pkg.generate(libmagswim,
  name : 'magswim',
  filebase : 'magswim',
  description : 'Simulation of artificial magnetic microswimmers (dipoles, elastic links, FCM)',
  url : 'https://example.invalid/libmagswim',
  libraries_private : ['-lm'])
