#!/usr/bin/env bash
# `cmake --install` into a scratch prefix, then the interpreter imports the
# installed package (not the build tree's) from another directory and
# extracts with it. The default prefix /usr/local works the same way because
# Debian's python3 reads <prefix>/lib/python3.X/dist-packages there.
# Usage: install.sh CMAKE BUILD_DIR PREFIX PYTHON_INSTALL_DIR PYTHON
set -euo pipefail
cmake=$1 build=$2 prefix=$3 pydir=$4 python=$5
rm -rf "$prefix"
"$cmake" --install "$build" --prefix "$prefix" > /dev/null
cd /
unset PYTHONPATH
PYTHONPATH="$prefix/$pydir" "$python" - "$prefix" <<'PY'
import sys
import numpy as np
import vkiso
assert vkiso.__file__.startswith(sys.argv[1]), vkiso.__file__
z, y, x = np.mgrid[:32, :32, :32]
field = np.sqrt((x - 15.5) ** 2 + (y - 15.5) ** 2 + (z - 15.5) ** 2).astype(np.float32)
mesh = vkiso.extract(field, 10.0, device="cpu")
assert mesh.triangle_count > 1000 and vkiso.measure(mesh)["closed"]
print("installed vkiso:", vkiso.__file__, mesh)
PY
