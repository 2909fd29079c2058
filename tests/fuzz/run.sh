#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, the library compiled with
# coverage too) and runs each for a bounded time. Not part of `meson test`;
# the committed corpus is replayed by the unit tests fuzz_replay_* instead.
#
#   tests/fuzz/run.sh [SECONDS] [--merge]
#     SECONDS  per target (default 60)
#     --merge  fold what the run found into tests/fuzz/corpus/<target>
#              (minimised with -merge=1) for committing
# A crash, leak, timeout or broken invariant is copied to
# tests/fuzz/regressions/<target>/ (commit it with the fix: the replay test
# then keeps it fixed) and the script exits 1. Ends with one line per target:
#   fuzz <target>: <runs> runs, <exec/s> exec/s, corpus <n> files, <status>
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=60
merge=0
for a in "$@"; do
  case $a in
    --merge) merge=1 ;;
    *) secs=$a ;;
  esac
done
bdir=${FUZZ_BUILD_DIR:-build-fuzz}
if [ ! -f "$bdir/build.ninja" ]; then
  CC=clang meson setup "$bdir" -Dwerror=true -Db_sanitize=address,undefined -Db_lundef=false \
    -Dbuildtype=debugoptimized -Dc_args=-fsanitize=fuzzer-no-link >/dev/null
else
  meson configure "$bdir" -Dexamples=true >/dev/null # the options target needs them
fi
targets=(checkpoint params options)
ninja -C "$bdir" -j2 "${targets[@]/#/tests/fuzz/fuzz_}" >/dev/null
export OPENBLAS_NUM_THREADS=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
summary=()
for t in "${targets[@]}"; do
  mkdir -p "$work/$t" "$work/$t-art"
  seeds=(tests/fuzz/corpus/$t)
  [ -d tests/fuzz/regressions/$t ] && seeds+=(tests/fuzz/regressions/$t)
  log=$work/$t.log
  rc=0
  "$bdir/tests/fuzz/fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix="$work/$t-art/" -print_final_stats=1 "$work/$t" "${seeds[@]}" >"$log" 2>&1 ||
    rc=$?
  runs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
  eps=$(grep -E '^stat::average_exec_per_sec' "$log" | awk '{print $2}' || true)
  result=ok
  if [ "$rc" -ne 0 ]; then
    result="FAILED (exit $rc)"
    status=1
    mkdir -p tests/fuzz/regressions/$t
    for f in "$work/$t-art"/*; do
      [ -e "$f" ] || continue
      cp "$f" "tests/fuzz/regressions/$t/$(basename "$f")"
      echo "fuzz $t: new regression input tests/fuzz/regressions/$t/$(basename "$f")" >&2
    done
    grep -E 'ERROR|invariant|runtime error|SUMMARY' "$log" | head -20 >&2 || true
  fi
  if [ "$merge" -eq 1 ]; then
    "$bdir/tests/fuzz/fuzz_$t" -merge=1 "tests/fuzz/corpus/$t" "$work/$t" >/dev/null 2>&1 || true
  fi
  n=$(find "tests/fuzz/corpus/$t" "$work/$t" -type f | wc -l)
  summary+=("fuzz $t: ${runs:-0} runs, ${eps:-0} exec/s, corpus $n files, $result")
done
printf '%s\n' "${summary[@]}"
exit $status
