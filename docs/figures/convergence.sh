#!/bin/bash
# The isolated swimmer's U under refinement: time step, tension penalty and
# the convergence criterion, at the forces + torques and full levels, for
# both fields (the table of docs/figures/README.md). About 5 minutes.
# Usage: bash docs/figures/convergence.sh [build-dir]
set -euo pipefail
B=${1:-build}/examples/swim
run() { "$B" --quiet --tol=0 "$@" | awk '/^(U|periods|max_length_error) /{printf "%s=%s ", $1, $3}'; echo; }
for field in planar rotating; do
  for level in torques full; do
    for spp in 500 1000 2000 4000; do
      dt=$(awk -v n="$spp" 'BEGIN { printf "%.17g", 2 * atan2(0, -1) / n }')
      echo -n "$field $level T/$spp penalty=1 converge=1e-4: "; run --field=$field --level=$level --dt=$dt
    done
    for pen in 2 4; do
      echo -n "$field $level T/1000 penalty=$pen converge=1e-4: "; run --field=$field --level=$level --penalty=$pen
    done
    echo -n "$field $level T/1000 penalty=1 converge=1e-6: "
    run --field=$field --level=$level --converge=1e-6 --periods=20
  done
done
