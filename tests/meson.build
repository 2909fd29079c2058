cmocka_dep = dependency('cmocka')
# meson runs two tests at a time on the two cores: one thread each, and
# waiting threads that sleep, so that no test's barrier spins against
# another test (tests that want threads, test_parallel, set them).
test_env = environment({'CMOCKA_MESSAGE_OUTPUT' : 'TAP', 'OPENBLAS_NUM_THREADS' : '1',
                        'OMP_NUM_THREADS' : '1', 'OMP_WAIT_POLICY' : 'passive'})

# Unit test programs (default suite), one source each; they link the
# static library and the tests' support library (tests/support).
test_deps = [magswim_static_dep, ms_test_support_dep, cmocka_dep]
unit_tests = ['status', 'field', 'swimmer', 'magnetics', 'elastica', 'fcm_kernels', 'misuse',
              'fcm_unbounded', 'fcm_levels', 'farfield', 'stepper', 'farfield_swimmer',
              'fluid_messages', 'pair', 'parallel', 'units', 'reliability', 'fcm_wall',
              'fcm_far', 'mag_far', 'near_pairs', 'mobility', 'jacobian', 'newton', 'swarm']
unit_tests += ['trajectory', 'number_text']
slow_tests = []
if ms_have_spectral
  unit_tests += ['fcm_spectral', 'fcm_ewald', 'periodic_step']
  slow_tests += ['fcm_spectral_slow', 'fcm_ewald_slow']
endif
foreach t : unit_tests
  exe = executable('test_' + t, 'test_' + t + '.c', dependencies : test_deps)
  test(t, exe, suite : ['unit'], protocol : 'tap', env : test_env, timeout : 300)
endforeach

# Long validations: `meson test --suite slow`; excluded from the default run.
foreach t : slow_tests
  exe = executable('test_' + t, 'test_' + t + '.c', dependencies : test_deps)
  test(t, exe, suite : ['slow'], protocol : 'tap', env : test_env, timeout : 3600)
endforeach

add_test_setup('default', exclude_suites : ['slow'], is_default : true)

# stepper.h's promise that stepping does not allocate: the library's own
# malloc, calloc and realloc calls wrapped by the linker and counted.
exe = executable('test_no_alloc', 'test_no_alloc.c', dependencies : test_deps,
                 link_args : ['-Wl,--wrap=malloc', '-Wl,--wrap=calloc', '-Wl,--wrap=realloc'])
test('no_alloc', exe, suite : ['unit'], protocol : 'tap', env : test_env, timeout : 300)

# Threads: concurrent scenes against sequential ones (needs pthreads).
exe = executable('test_threads', 'test_threads.c', dependencies : test_deps + dependency('threads'))
test('threads', exe, suite : ['unit'], protocol : 'tap', env : test_env, timeout : 300)

# The examples' support library: its sweeps and option parser, linked, and
# the programs' command lines run for real.
if get_option('examples')
  foreach t : ['sweep', 'options', 'suspension', 'swarm_accuracy']
    exe = executable('test_' + t, 'test_' + t + '.c',
                     dependencies : [ex_support_dep] + test_deps)
    test(t, exe, suite : ['unit'], protocol : 'tap', env : test_env, timeout : 300)
  endforeach
  # the clustered path against the dense one on random scenes: reduced
  # (default) and eight swimmers over a period (slow)
  exe = executable('test_swarm_accuracy_slow', 'test_swarm_accuracy.c',
                   c_args : ['-DMS_SWARM_SLOW'], dependencies : [ex_support_dep] + test_deps)
  test('swarm_accuracy_slow', exe, suite : ['slow'], protocol : 'tap', env : test_env,
       timeout : 3600)
  python = find_program('python3')
  progs = []
  foreach name, exe : ex_programs
    progs += exe
  endforeach
  test('cli', python, args : [files('cli_check.py')] + progs,
       suite : ['unit'], env : test_env, timeout : 300)
  # the numbers the pages show beside commands, run and compared (about 30 s)
  test('doc_check', python, args : [files('doc_check.py'), meson.project_source_root()] + progs,
       suite : ['unit', 'doc'], env : test_env, timeout : 1800)
endif
subdir('fuzz')

# The distributed periodic solver against the serial one, under mpiexec on
# 1, 2 and 3 ranks (more ranks than cores: --oversubscribe; CI runs as root,
# which Open MPI refuses unless told). Waiting ranks yield the core. The
# program's own alarm ends a hung rank before meson's timeout would.
if ms_have_mpi
  mpiexec = find_program('mpiexec', 'mpirun', required : false)
  if mpiexec.found()
    mpi_env = test_env
    mpi_env.set('OMPI_ALLOW_RUN_AS_ROOT', '1')
    mpi_env.set('OMPI_ALLOW_RUN_AS_ROOT_CONFIRM', '1')
    mpi_env.set('OMPI_MCA_mpi_yield_when_idle', '1')
    # Under the sanitizers: Open MPI's allocations that live until the
    # process ends are not the library's leaks. Its plugins stay loaded and
    # the stacks are unwound in full, so that the suppressions can name them.
    mpi_env.set('OMPI_MCA_mca_base_component_disable_dlclose', '1')
    mpi_env.set('LSAN_OPTIONS', 'suppressions=' + (meson.current_source_dir() / 'lsan_mpi.supp') +
                ':print_suppressions=0:fast_unwind_on_malloc=0')
    exe = executable('test_mpi_fluid', 'test_mpi_fluid.c', dependencies : magswim_mpi_dep)
    foreach np : [1, 2, 3]
      test('mpi_fluid_np@0@'.format(np), mpiexec,
           args : ['--oversubscribe', '-n', np.to_string(), exe],
           suite : ['unit', 'mpi'], env : mpi_env, timeout : 180, is_parallel : false)
    endforeach
    # more ranks than the machine has cores twice over: `meson test --suite slow`
    foreach np : [4, 5]
      test('mpi_fluid_np@0@'.format(np), mpiexec,
           args : ['--oversubscribe', '-n', np.to_string(), exe],
           suite : ['slow', 'mpi'], env : mpi_env, timeout : 300, is_parallel : false)
    endforeach
    # The distributed clustered stepper against the serial path, its
    # checkpoints across rank counts and its failures (test_mpi_stepper.c).
    exe_st = executable('test_mpi_stepper', 'test_mpi_stepper.c', dependencies : magswim_mpi_dep)
    foreach np : [1, 2, 3]
      test('mpi_stepper_np@0@'.format(np), mpiexec,
           args : ['--oversubscribe', '-n', np.to_string(), exe_st],
           suite : ['unit', 'mpi'], env : mpi_env, timeout : 180, is_parallel : false)
    endforeach
    foreach np : [4, 5]
      test('mpi_stepper_np@0@'.format(np), mpiexec,
           args : ['--oversubscribe', '-n', np.to_string(), exe_st],
           suite : ['slow', 'mpi'], env : mpi_env, timeout : 300, is_parallel : false)
    endforeach
  endif
endif

# Docs cite only the repository, and every relative link and #anchor in docs/ resolves.
test('docs_links', find_program('python3'),
     args : [files('check_docs.py'), meson.project_source_root()], suite : ['docs'])
# docs/suspension.md's numbers from long runs against the CSV files they wrote.
test('suspension_page', find_program('python3'),
     args : [files('suspension_page.py'), meson.project_source_root()], suite : ['docs'])
# docs/swarm_accuracy.md's tables from long runs against the CSV files they wrote.
test('swarm_accuracy_page', find_program('python3'),
     args : [files('swarm_accuracy_page.py'), meson.project_source_root()], suite : ['docs'])
subdir('python')

# Not a test: prints the trajectories of a set of scenes in hexadecimal, so
# that two builds of the library can be compared bit for bit (run it against
# each through LD_LIBRARY_PATH and diff the outputs; see the file's head).
executable('trajectory_dump', 'trajectory_dump.c', dependencies : magswim_dep)

# Trajectory files read back by independent readers: a C program writes them
# with the state in memory beside them, ASE and VTK's Python reader (Debian's
# python3-ase, python3-vtk9; .ci/deps.sh) read them. The python3 first on the
# PATH may be one without Debian's modules: take the first that imports both.
traj_writer = executable('test_trajectory_write', 'test_trajectory_write.c',
  dependencies : magswim_dep)
traj_python = find_program('python3')
foreach cand : ['python3', '/usr/bin/python3']
  p = find_program(cand, required : false)
  if p.found() and run_command(p, '-c', 'import ase.io, vtkmodules.vtkIOXML',
                                   check : false).returncode() == 0
    traj_python = p
    break
  endif
endforeach
test('trajectory_readers', traj_python,
  args : [files('test_trajectory_read.py'), traj_writer,
          ms_have_spectral ? 'periodic' : 'no-periodic'],
  suite : ['unit'], env : test_env, timeout : 300)

# The example programs' trajectories read back by the same readers: swim
# --output (one period, thrice), a snapshot figure's --trajectory.
if get_option('examples')
  test('example_trajectories', traj_python,
    args : [files('test_example_trajectories.py'), ex_programs['swim'],
            ex_programs['fig3_side_rotating_snapshots']],
    suite : ['unit'], env : test_env, timeout : 600)
  # docs/figures/trajectory_render.py on a short swim run: VTK's offscreen
  # rendering, which Debian's build draws through X (xvfb-run, .ci/deps.sh)
  xvfb_run = find_program('xvfb-run', required : false)
  if xvfb_run.found()
    test('trajectory_render', traj_python,
      args : [files('test_trajectory_render.py'), ex_programs['swim'],
              meson.project_source_root() / 'docs' / 'figures' / 'trajectory_render.py',
              xvfb_run.full_path()],
      suite : ['unit'], env : test_env, timeout : 300)
  endif
endif
