#!/usr/bin/env bash
# The CTest python_wheel (issue 32): `python3 -m build` makes a wheel of
# vkiso, which installs offline into a fresh venv (--system-site-packages:
# Debian's numpy, pytest, VTK, meshio, Open3D, mypy) and passes there, imported
# from the venv: the whole pytest suite (mypy --strict on the sample
# included), and the doctests.
# The wheel is made from a copy of the files it holds (the source tree is not
# written to) with the module of BUILD_DIR (VKISO_CMAKE_BUILD_DIR), which is
# already built: nothing is compiled again.
# Usage: wheel.sh SOURCE_DIR BUILD_DIR SCRATCH PYTHON [TEST FILES...]
# (default: every test in python/tests)
set -euo pipefail
src=$1 build=$2 scratch=$3 python=$4
shift 4
for m in build venv ensurepip pytest; do
  "$python" -c "import $m" 2>/dev/null || { echo "SKIP: $python has no $m (Debian python3-build, python3-venv, python3-pytest)"; exit 77; }
done
# The sanitized build's ctest preloads ASan for its module; setuptools, CMake
# and pip are not the module, so they run without it, and the tests with it.
preload=${LD_PRELOAD-}
unset LD_PRELOAD PYTHONPATH
rm -rf "$scratch"
mkdir -p "$scratch/src/python"
cp "$src/setup.py" "$src/pyproject.toml" "$src/README.md" "$src/CMakeLists.txt" "$scratch/src/"
cp -r "$src/python/vkiso" "$scratch/src/python/"
SECONDS=0
if ! VKISO_CMAKE_BUILD_DIR="$build" "$python" -m build --no-isolation --wheel --outdir "$scratch/dist" \
     "$scratch/src" > "$scratch/build.log" 2>&1; then
  cat "$scratch/build.log"; exit 1
fi
wheel=$(echo "$scratch"/dist/vkiso-*.whl)
"$python" - "$wheel" <<'PY'
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
for want in ("vkiso/__init__.py", "vkiso/__init__.pyi", "vkiso/py.typed", "vkiso/_interop.py"):
    assert want in names, (want, names)
assert any(n.startswith("vkiso/_vkiso.") and n.endswith(".so") for n in names), names
print("wheel:", sys.argv[1], len(names), "files")
PY
"$python" -m venv --system-site-packages "$scratch/venv"
venv_python=$scratch/venv/bin/python
"$venv_python" -m pip install --no-index --quiet "$wheel"
echo "wheel built and installed in $SECONDS s"
cd "$scratch"
[ -z "$preload" ] || export LD_PRELOAD="$preload"
"$venv_python" - "$scratch/venv" <<'PY'
import sys, vkiso
assert vkiso.__file__.startswith(sys.argv[1]), f"vkiso imported from {vkiso.__file__}, not the venv"
print("vkiso from", vkiso.__file__)
PY
"$venv_python" -m pytest -q -p no:cacheprovider --doctest-modules --pyargs vkiso
if [ $# -eq 0 ]; then set -- "$src/python/tests"; fi
"$venv_python" -m pytest -q -p no:cacheprovider "$@"
