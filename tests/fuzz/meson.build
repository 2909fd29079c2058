# Fuzz targets (see tests/fuzz/run.sh).
# - replay_<target>: every committed input (corpus/<target>, regressions/<target>)
#   fed to the target by replay.c; ordinary executables and unit tests, so the
#   corpus is a regression suite in every build, sanitizers and valgrind too.
# - fuzz_<target>: the libFuzzer binaries, only with clang and never built by
#   default; run.sh builds and runs them for a bounded time.
fuzz_targets = {
  'checkpoint' : files('fuzz_checkpoint.c'),
  'params' : files('fuzz_params.c'),
}
# The options target links the examples' support library
# (examples/meson.build), so it needs the examples.
if get_option('examples')
  fuzz_targets += {'options' : files('fuzz_options.c')}
endif
fuzz_deps = {'options' : get_option('examples') ? [ex_support_dep] : []}
fuzz_env = environment({'OPENBLAS_NUM_THREADS' : '1'})
libfuzzer_ok = cc.get_id() == 'clang' and cc.links('''
    #include <stddef.h>
    #include <stdint.h>
    int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }''',
  args : ['-fsanitize=fuzzer'], name : 'libFuzzer')
foreach t, src : fuzz_targets
  inputs = []
  foreach d : ['corpus', 'regressions']
    if fs.is_dir(d / t)
      inputs += meson.current_source_dir() / d / t
    endif
  endforeach
  deps = [magswim_static_dep] + fuzz_deps.get(t, [])
  exe = executable('replay_' + t, src, 'replay.c', dependencies : deps)
  if inputs.length() > 0
    test('fuzz_replay_' + t, exe, args : inputs, suite : ['unit', 'fuzz-replay'],
         env : fuzz_env, timeout : 300)
  endif
  if libfuzzer_ok
    executable('fuzz_' + t, src, dependencies : deps,
               c_args : ['-fsanitize=fuzzer'], link_args : ['-fsanitize=fuzzer'],
               build_by_default : false)
  endif
endforeach
