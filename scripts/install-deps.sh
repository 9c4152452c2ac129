#!/usr/bin/env bash
# Installs the Debian 12 packages offdyn builds with (run as root).
# python3-matplotlib: `offdyn plot`, `offdyn report` and the plot of `offdyn rao` (docs/results.md).
# libopenmpi-dev, openmpi-bin: `mpirun -n K offdyn sweep` (optional; docs/studies.md).
# libvtk9-dev, libhdf5-dev: the ParaView series (--vtk) and results.h5 (--format hdf5), optional in
# the build; python3-h5py: reading results.h5 in Python (docs/results.md, tests/test_results.cpp);
# chromium: the test that opens the report in a headless browser (tests/test_post.cpp).
# pybind11-dev, python3-dev: the Python module (python/, docs/python.md); python3-pandas, python3-pytest: its
# DataFrames and its tests (ctest's python.pytest).
# clang, libclang-rt-14-dev: libFuzzer for scripts/fuzz.sh (fuzz/, docs/robustness.md).
# python3-sklearn: `offdyn surrogate train` trains its networks with scikit-learn (scripts/train_surrogate.py,
# docs/surrogate.md; tests/test_surrogate.cpp's training test).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends \
  cmake make g++ libeigen3-dev libsuitesparse-dev libsundials-dev \
  nlohmann-json3-dev libmuparser-dev libcli11-dev libgtest-dev libgmock-dev \
  libbenchmark-dev python3 python3-matplotlib python3-numpy \
  libopenmpi-dev openmpi-bin libvtk9-dev libhdf5-dev python3-h5py chromium \
  pybind11-dev python3-dev python3-pandas python3-pytest clang libclang-rt-14-dev \
  python3-sklearn >/dev/null
