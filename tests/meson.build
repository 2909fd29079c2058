cmocka_dep = dependency('cmocka')
# meson runs two tests at a time on the two cores: one thread each, and
# waiting threads that sleep, so that no test's barrier spins against
# another test (tests that want threads, test_parallel, set them).
test_env = environment({'CMOCKA_MESSAGE_OUTPUT' : 'TAP', 'OPENBLAS_NUM_THREADS' : '1',
                        'OMP_NUM_THREADS' : '1', 'OMP_WAIT_POLICY' : 'passive'})

# Unit test programs (default suite). A unit's test is built once its file exists.
foreach t : ['status', 'field', 'swimmer', 'magnetics', 'elastica', 'fcm_kernels', 'misuse',
             'fcm_unbounded', 'fcm_levels', 'fcm_spectral', 'farfield', 'stepper',
             'checkpoint', 'swim_short', 'farfield_swimmer', 'sweep', 'fluid_messages', 'pair',
             'parallel', 'units']
  src = 'test_' + t + '.c'
  if fs.is_file(src)
    exe = executable('test_' + t, src, dependencies : [magswim_static_dep, cmocka_dep])
    test(t, exe, suite : ['unit'], protocol : 'tap', env : test_env, timeout : 300)
  endif
endforeach

# Long validations: `meson test --suite slow`; excluded from the default run.
foreach t : ['fcm_spectral_slow', 'stepper_slow', 'swim_slow']
  src = 'test_' + t + '.c'
  if fs.is_file(src)
    exe = executable('test_' + t, src, dependencies : [magswim_static_dep, cmocka_dep])
    test(t, exe, suite : ['slow'], protocol : 'tap', env : test_env, timeout : 3600)
  endif
endforeach

add_test_setup('default', exclude_suites : ['slow'], is_default : true)

# Threads: concurrent scenes against sequential ones (needs pthreads).
if fs.is_file('test_threads.c')
  exe = executable('test_threads', 'test_threads.c',
    dependencies : [magswim_static_dep, cmocka_dep, dependency('threads')])
  test('threads', exe, suite : ['unit'], protocol : 'tap', env : test_env, timeout : 300)
endif
subdir('fuzz')
