#!/usr/bin/env bash
# Installs everything vkiso needs to build, test and draw its figures on a
# fresh (even minimal) Debian 12, as root. Safe to run again.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends \
  build-essential cmake ninja-build pkg-config ca-certificates \
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools spirv-tools vulkan-tools \
  libglm-dev libcli11-dev nlohmann-json3-dev zlib1g-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  python3 python3-matplotlib
# Volume I/O (issue 5): a real MRI scan for the tests (mricron-data's ch2),
# clang and its libFuzzer runtime for scripts/fuzz.sh, node for the glTF
# validator. nodejs/npm only when npm is missing (a NodeSource node ships its own).
$SUDO apt-get install -y --no-install-recommends mricron-data clang libclang-rt-14-dev
command -v npm >/dev/null || $SUDO apt-get install -y --no-install-recommends nodejs npm
# bench/compare_vtk.py (issue 9) puts vkiso beside VTK's Flying Edges: Debian's
# VTK 9 Python bindings and numpy, for /usr/bin/python3.
$SUDO apt-get install -y --no-install-recommends python3-vtk9 python3-numpy
# GNU time's peak RSS (%M) for bench/scaling.py and bench/stream_vs_read.sh (issue 31).
$SUDO apt-get install -y --no-install-recommends time
# The library issue (10): PNG encoding for `vkiso render`. The Python module
# (11): pybind11, numpy's headers, pytest, scikit-image to compare against.
# MPI (12): Open MPI for vkiso-mpi.
$SUDO apt-get install -y --no-install-recommends libpng-dev pybind11-dev python3-dev python3-pytest python3-skimage \
  libopenmpi-dev openmpi-bin
# TIFF stacks (issue 28): libtiff; tifffile writes the stacks tests/mpi_extract.sh
# and bench/tiff_vs_nifti.sh read. World frames (issue 28): nibabel writes the
# headers python/tests/test_frames.py and tests/mpi_extract.sh check against.
$SUDO apt-get install -y --no-install-recommends libtiff-dev python3-tifffile python3-nibabel
# DICOM series (issue 28): GDCM to read them; its gdcmconv and pydicom to
# write the tests' series (tests/write_dicom.py).
$SUDO apt-get install -y --no-install-recommends libgdcm-dev libgdcm-tools python3-pydicom
# Decimation and render-ready order (issue 30): meshoptimizer 0.18.
$SUDO apt-get install -y --no-install-recommends libmeshoptimizer-dev
# Dask (issue 32): vkiso.dask extracts chunked arrays on Dask's workers
# (python3-distributed's LocalCluster in the tests), zarr arrays read lazily.
$SUDO apt-get install -y --no-install-recommends python3-dask python3-distributed python3-zarr
# The Python package (issue 32): setuptools, wheel and python3-build for `pip
# install .` and `python3 -m build` offline, venv and pip for the wheel's
# fresh venv, mypy for the stubs, the hand-offs' receivers (VTK above,
# meshio, Open3D) and tqdm for progress=.
$SUDO apt-get install -y --no-install-recommends python3-setuptools python3-wheel python3-build python3-venv \
  python3-pip mypy python3-meshio python3-open3d python3-tqdm
# The Khronos glTF validator, pinned in tests/node/package.json; the tests find it there.
npm install --prefix "$(dirname "$0")/../tests/node" --no-audit --no-fund
