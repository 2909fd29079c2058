#!/usr/bin/env bash
# Regenerates every figure program's output under docs/figures: Fig. 1
# (fig1_speed_vs_sp), Figs. 9 and 10 (fig9_planar_dipole,
# fig10_rotating_dipole), the explicit scheme's stability map, the
# speed-accuracy chart, and the two-swimmer Figs. 2 to 8 (fig2_side_planar,
# fig3_side_rotating_snapshots, fig4_side_rotating (also Fig. 5),
# fig6_consecutive_snapshots, fig7_consecutive, fig8_no_magnetic; Fig. 8 reads
# fig2.csv and fig7.csv, so it runs after them). Builds first if needed.
#
#   docs/figures/gallery.sh [--fresh] [--jobs=J] [--build=DIR] [--out-dir=DIR]
#                           [--only=NAME[,NAME...]]
#
# The sweeps (fig1, fig2, fig4, fig7, fig8) are resumable: without --fresh a
# complete CSV is kept and only replotted, an interrupted one is completed.
# --fresh discards their CSVs and journals and recomputes every point.
# --jobs is the number of worker processes of a sweep (default 2; the
# single-run programs use one process). --only runs the named programs
# (e.g. --only=fig2_side_planar,fig8_no_magnetic). --out-dir writes
# everything elsewhere (default docs/figures; the gnuplot scripts are copied
# there, since some programs look for them beside their CSVs; --build defaults
# to build). Ends with the wall time of
# each program and of the whole gallery. Each program's stdout (key = value
# lines) goes to <build>/gallery-logs/<program>.txt, its stderr to <program>.err.
set -euo pipefail
cd "$(dirname "$0")/../.."

fresh=0
jobs=2
build=build
only=""
out=docs/figures
for a in "$@"; do
  case "$a" in
    --fresh) fresh=1 ;;
    --jobs=*) jobs=${a#--jobs=} ;;
    --build=*) build=${a#--build=} ;;
    --only=*) only=${a#--only=} ;;
    --out-dir=*) out=${a#--out-dir=} ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "gallery.sh: unknown argument '$a' (see --help)" >&2; exit 2 ;;
  esac
done
case "$jobs" in ''|*[!0-9]*) echo "gallery.sh: --jobs needs a number" >&2; exit 2 ;; esac

export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
t_start=$(date +%s.%N)

# Build (configure first if the directory is new).
if [ ! -f "$build/build.ninja" ]; then
  meson setup "$build" -Dwerror=true
fi
ninja -C "$build" -j 2

mkdir -p "$out"
if [ "$(cd "$out" && pwd)" != "$(cd docs/figures && pwd)" ]; then
  cp docs/figures/*.gp "$out"/
fi

command -v gnuplot >/dev/null || echo "gallery.sh: gnuplot not found: the CSVs are written, the PNGs not" >&2

logs="$build/gallery-logs"
mkdir -p "$logs"
# program, whether it is a sweep (takes --jobs and --fresh)
programs=(
  "fig1_speed_vs_sp sweep"
  "fig9_planar_dipole single"
  "fig10_rotating_dipole single"
  "stability_map single"
  "accuracy_chart single"
  "fig2_side_planar sweep"
  "fig3_side_rotating_snapshots single"
  "fig4_side_rotating sweep"
  "fig6_consecutive_snapshots single"
  "fig7_consecutive sweep"
  "fig8_no_magnetic sweep"
)

summary=()
status=0
for entry in "${programs[@]}"; do
  read -r prog kind <<<"$entry"
  if [ -n "$only" ] && [[ ",$only," != *",$prog,"* ]]; then continue; fi
  exe="$build/examples/$prog"
  if [ ! -x "$exe" ]; then
    echo "gallery.sh: $exe not built; skipped" >&2
    summary+=("$prog: not built")
    status=1
    continue
  fi
  args=("--out-dir=$out")
  if [ "$kind" = sweep ]; then
    args+=("--jobs=$jobs")
    [ "$fresh" = 1 ] && args+=("--fresh")
  fi
  echo "== $prog ${args[*]}" >&2
  t0=$(date +%s.%N)
  rc=0
  "$exe" "${args[@]}" >"$logs/$prog.txt" 2>"$logs/$prog.err" || rc=$?
  t1=$(date +%s.%N)
  wall=$(awk "BEGIN { print $t1 - $t0 }")
  if [ "$rc" -ne 0 ]; then
    echo "gallery.sh: $prog exited with $rc (see $logs/$prog.err)" >&2
    status=1
  fi
  summary+=("$(printf '%-30s %8.1f s  exit %d' "$prog" "$wall" "$rc")")
done

t_end=$(date +%s.%N)
echo "gallery.sh: wall time per program" >&2
for line in "${summary[@]}"; do echo "  $line" >&2; done
printf 'gallery.sh: total wall time %.1f s\n' "$(awk "BEGIN { print $t_end - $t_start }")" >&2
exit "$status"
