#!/usr/bin/env bash
# Installs the build and test dependencies with apt-get, only when missing.
# python3-ase and python3-vtk9: the readers the trajectory tests check files with;
# xvfb: an X server for VTK's offscreen rendering (test trajectory_render);
# Open MPI and FFTW's MPI transforms: the MPI build (libmagswim_mpi, docs/mpi.md);
# locales: the de_DE source test_number_text builds a decimal-comma locale from.
set -euo pipefail
pkgs=(meson ninja-build pkg-config gcc g++ libfftw3-dev libopenblas-dev libcmocka-dev gnuplot-nox cmake
  python3-numpy python3-pytest python3-matplotlib python3-ase python3-vtk9 xvfb locales
  openmpi-bin libopenmpi-dev libfftw3-mpi-dev)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi
