#!/usr/bin/env bash
# Hardening checks, beyond .ci/run's unit tests under ASan + UBSan:
#   docs        the Doxygen API reference (fails on any doc warning)
#   build       a -Werror gcc build of everything, the C++ example included
#   valgrind    memcheck (--leak-check=full) on the fast unit test programs
#   swim        memcheck on one period of examples/swim
#   cxx         the C++ example (RAII over the C API) runs and checks itself
#   cppcheck    lib/ clean at warning, performance and portability level
#   clang-tidy  lib/ clean under the curated .clang-tidy
#   tsan        the thread test under ThreadSanitizer
#   fuzz        each libFuzzer target for a few seconds (tests/fuzz/run.sh)
#   clang-sanitize  unit tests under clang's ASan + UBSan (the fuzz build)
# Works on a fresh Debian 12 machine as root (installs what is missing).
# Logs go to build-hardening-logs/. Ends with one line:
#   hardening: N passed, M failed
# and exits non-zero when a check failed. `.ci/hardening.sh NAME...` runs
# only the named checks. About 5 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=1
logs=build-hardening-logs
bdir=build-hardening
fuzz_seconds=${HARDENING_FUZZ_SECONDS:-5}

# Unit tests cheap enough for valgrind (each under ~15 s there; the whole
# suite takes 6 to 7 minutes under memcheck). stepper is kept although it
# is slower: it is the path a long-running embedding exercises.
valgrind_tests=(status field swimmer magnetics elastica fcm_kernels fcm_levels fcm_unbounded
  farfield misuse stepper fuzz_replay_checkpoint fuzz_replay_options)

# clang-tidy findings reviewed and judged false positives, as "file check".
# Without line numbers, so they survive edits; each says why it is wrong.
tidy_baseline=(
  # va_start(ap, fmt) precedes vsnprintf; the analyzer loses it through the
  # format attribute
  "lib/internal.c clang-analyzer-valist.Uninitialized"
  "lib/trajectory_text.c clang-analyzer-valist.Uninitialized"
  # Ps/Pc are filled for every n that reads them: switch_x is increasing,
  # so x < switch_x[n] implies x < switch_x[nmax - 1] (need_series) and vice versa
  "lib/fcm_kernels.c clang-analyzer-core.uninitialized.Assign"
  # buf[0..cnt) are all written: each candidate is stored at buf[cnt] before
  # cnt counts it (the branch-free gather of the real-space sum)
  "lib/ewald_real.c clang-analyzer-core.uninitialized.ArraySubscript"
  # keys[0..nm) are all written: nm counts the same chi > 0 the fill loop tests
  "lib/magnetics.c clang-analyzer-core.uninitialized.Assign"
  # radii[0..n) are all written: n sums the same ms_swimmer_n_particles()
  "lib/fluid.c clang-analyzer-core.CallAndMessage"
  # the X-macro's enum entry `name = value` cannot take parentheses
  "include/magswim/status.h bugprone-macro-parentheses"
  # `malloc(n * sizeof *p)` for p = s->swimmers (ms_swimmer **): sizeof of a
  # pointer is intended; clang-tidy 14 has no option to spare this idiom
  "lib/stepper_scene.c bugprone-sizeof-expression"
  # the same idiom for rhs->mag_solo (ms__mag **) in the workspace table
  "lib/stepper_handle.c bugprone-sizeof-expression"
)

# cppcheck false positives, by id and file; each argued.
cppcheck_suppress=(
  # Ps/Pc: the same reasoning as the clang-tidy entry above
  "uninitvar:lib/fcm_kernels.c"
  # assemble_full() reads xu/yu only when M is NULL; its one NULL caller passes M
  "nullPointer:lib/fcm_unbounded.c"
)

install_tools() {
  bash .ci/deps.sh
  local pkgs=(valgrind cppcheck clang clang-tidy libclang-rt-14-dev doxygen g++)
  local missing=()
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "installing: ${missing[*]}" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
}

# The hardening builds are serial (-Dopenmp=disabled): valgrind counts
# libgomp's idle thread pool as "possibly lost" and libgomp is not built
# with ThreadSanitizer (its barriers would be false races); clang-tidy
# would not find gcc's omp.h, and the clang fuzz build would load clang's
# libomp. The OpenMP code is built with -Werror and run under ASan + UBSan
# by .ci/run, and tests/test_parallel.c checks it against the serial path.
setup_main() {
  [ -f "$bdir/build.ninja" ] || meson setup "$bdir" -Dwerror=true -Dopenmp=disabled >/dev/null
}

check_docs() {
  setup_main
  ninja -C "$bdir" docs
}

check_build() {
  setup_main
  ninja -C "$bdir" -j2
}

# The named tests that build dir $1 has (a build without FFTW lacks some),
# one a line.
tests_present() {
  local dir=$1 have t
  shift
  have=$(meson test -C "$dir" --list 2>/dev/null | sed 's/.* \/ //')
  for t in "$@"; do
    if grep -qx "$t" <<<"$have"; then echo "$t"; fi
  done
}

check_valgrind() {
  setup_main
  ninja -C "$bdir" -j2
  local names=()
  mapfile -t names < <(tests_present "$bdir" "${valgrind_tests[@]}")
  [ ${#names[@]} -gt 0 ]
  echo "memcheck on: ${names[*]}"
  meson test -C "$bdir" --print-errorlogs --num-processes 2 --timeout-multiplier 20 \
    --wrap='valgrind --leak-check=full --error-exitcode=1 -q' "${names[@]}"
}

check_swim() {
  setup_main
  ninja -C "$bdir" examples/swim
  local tmp rc=0
  tmp=$(mktemp -d)
  # One period never converges (it needs two to compare): exit status 3 is
  # the expected outcome; 1 is a valgrind error or a failed run.
  valgrind --leak-check=full --error-exitcode=1 -q "$bdir/examples/swim" --periods=1 \
    --min-periods=2 --quiet --output="$tmp/traj" --frames-per-period=4 \
    --output-fields=moments,forces,velocities || rc=$?
  # both formats: the XYZ and five frames (t = 0, T/4, ..., T) in the index
  [ -s "$tmp/traj.xyz" ] && [ -s "$tmp/traj_000004.vtp" ] || rc=1
  [ "$(grep -c '<DataSet ' "$tmp/traj.pvd")" -eq 5 ] || rc=1
  rm -rf "$tmp"
  echo "swim exit status $rc (3: not converged after one period, expected)"
  [ "$rc" -eq 3 ] || [ "$rc" -eq 0 ]
}

check_cxx() {
  setup_main
  ninja -C "$bdir" examples/cxx_scene
  valgrind --leak-check=full --error-exitcode=1 -q "$bdir/examples/cxx_scene"
}

check_cppcheck() {
  setup_main
  local args=(--std=c11 --inline-suppr --quiet -D__GNUC__ -DMS_BUILDING_LIBRARY
    -DMS_HAVE_SPECTRAL -Iinclude -I"$bdir/include" -Ilib --suppress=missingIncludeSystem)
  for s in "${cppcheck_suppress[@]}"; do args+=(--suppress="$s"); done
  cppcheck "${args[@]}" --enable=warning,performance,portability --error-exitcode=1 lib/*.c
  # style findings are reported, not gated (const-ness, variable scope)
  local nstyle
  nstyle=$(cppcheck "${args[@]}" --enable=style --template='{id}' lib/*.c 2>&1 | grep -c . || true)
  echo "cppcheck style findings (informational): $nstyle"
}

check_clang_tidy() {
  setup_main
  ninja -C "$bdir" lib/libmagswim.a >/dev/null # generated headers
  local out found=()
  # the sources this build compiles (lib/mpi_*.c only when MPI is found),
  # each with its flags from the compile database (MPI's include path)
  local srcs=()
  for f in lib/*.c; do
    if grep -q "/$f\"" "$bdir/compile_commands.json"; then srcs+=("$f"); fi
  done
  out=$(clang-tidy -p "$bdir" --quiet "${srcs[@]}" 2>/dev/null || true)
  while IFS= read -r line; do
    found+=("$line")
  done < <(sed -nE 's#^(.*/)?((lib|include)/[^:]*):[0-9]+:[0-9]+: (warning|error): .*\[([^],]*).*#\2 \5#p' \
    <<<"$out" | sort -u)
  local bad=0
  for f in "${found[@]}"; do
    local known=0
    for b in "${tidy_baseline[@]}"; do [ "$f" = "$b" ] && known=1; done
    if [ $known -eq 0 ]; then
      echo "new clang-tidy finding: $f"
      bad=1
    else
      echo "baseline (reviewed false positive): $f"
    fi
  done
  if [ $bad -ne 0 ]; then
    echo "$out"
    return 1
  fi
}

check_tsan() {
  local t=build-hardening-tsan
  [ -f "$t/build.ninja" ] ||
    meson setup "$t" -Dwerror=true -Db_sanitize=thread -Db_lundef=false -Dexamples=false \
      -Dopenmp=disabled >/dev/null
  ninja -C "$t" -j2 tests/test_threads
  TSAN_OPTIONS=halt_on_error=1 "$t/tests/test_threads"
}

fuzz_dir=build-hardening-fuzz
setup_fuzz() {
  # run.sh's own setup, serial (see setup_main); it reuses a configured dir
  [ -f "$fuzz_dir/build.ninja" ] || CC=clang meson setup "$fuzz_dir" -Dwerror=true \
    -Db_sanitize=address,undefined -Db_lundef=false -Dbuildtype=debugoptimized \
    -Dc_args=-fsanitize=fuzzer-no-link -Dopenmp=disabled >/dev/null
}

check_fuzz() {
  setup_fuzz
  FUZZ_BUILD_DIR=$fuzz_dir bash tests/fuzz/run.sh "$fuzz_seconds"
}

# clang's UBSan instruments what gcc's leaves out at -O2 (pointer arithmetic
# that wraps, as a periodic stencil indexed below its row once did): the
# unit tests that reach the grid and stepping code, in the fuzz build.
clang_tests=(status field swimmer magnetics elastica fcm_kernels fcm_levels fcm_unbounded
  fcm_spectral fcm_wall farfield misuse stepper reliability mobility near_pairs mag_far fcm_far trajectory
  number_text no_alloc)

check_clang_sanitize() {
  setup_fuzz
  ninja -C "$fuzz_dir" -j2 >/dev/null
  local names=()
  mapfile -t names < <(tests_present "$fuzz_dir" "${clang_tests[@]}")
  [ ${#names[@]} -gt 0 ]
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 meson test -C "$fuzz_dir" --print-errorlogs \
    --num-processes 2 --timeout-multiplier 4 "${names[@]}"
}

all_checks=(docs build valgrind swim cxx cppcheck clang_tidy tsan fuzz clang_sanitize)

if [ "${1:-}" = "--one" ]; then
  # A check runs in its own shell, so `set -e` stops it at its first failure.
  "check_$2"
  exit 0
fi

checks=("$@")
[ ${#checks[@]} -gt 0 ] || checks=("${all_checks[@]}")
mkdir -p "$logs"
install_tools >"$logs/install.log" 2>&1 || {
  cat "$logs/install.log"
  echo "hardening: 0 passed, 1 failed"
  exit 1
}
passed=0
failed=0
t_all=$(date +%s)
for c in "${checks[@]}"; do
  c=${c//-/_}
  t0=$(date +%s)
  if bash "$0" --one "$c" >"$logs/$c.log" 2>&1; then
    passed=$((passed + 1))
    echo "hardening: $c ok ($(($(date +%s) - t0)) s)"
  else
    failed=$((failed + 1))
    echo "hardening: $c FAILED ($(($(date +%s) - t0)) s); last lines of $logs/$c.log:"
    tail -40 "$logs/$c.log"
  fi
  # one-line summaries worth keeping in the CI log
  case $c in
    fuzz) grep -E '^fuzz [a-z]+:' "$logs/$c.log" || true ;;
    valgrind) grep -E '^(Ok|Fail): ' "$logs/$c.log" || true ;;
  esac
done
echo "hardening: total $(($(date +%s) - t_all)) s"
echo "hardening: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
