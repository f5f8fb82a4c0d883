"""The extension of `pip install .` and `python3 -m build` (issue 32): a
setuptools build_ext that builds vkiso._vkiso with the project's own CMake
build (the target _vkiso of python/CMakeLists.txt, Ninja where found), so
the wheel's module is the one `cmake --build` makes. pyproject.toml holds
the rest. The shaders are compiled into the module (cmake/embed_shaders.cmake):
the wheel needs no file beside it.

Environment:
  VKISO_CMAKE_BUILD_DIR=DIR  take the module from the configured CMake build
      DIR (brought up to date there first) instead of configuring a new one
      under build/setuptools; the CTest python_wheel does, so nothing is
      compiled twice. It must be built for this interpreter.
  VKISO_CMAKE_ARGS           more arguments for a new configure, e.g.
      "-DCMAKE_CXX_COMPILER_LAUNCHER=ccache".
  CMAKE_BUILD_PARALLEL_LEVEL jobs (default: every core).
"""

import glob
import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


def version():
    text = open(os.path.join(ROOT, "CMakeLists.txt")).read()
    return re.search(r"project\(vkiso VERSION ([0-9.]+)", text).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        cmake = shutil.which("cmake")
        if cmake is None:
            raise RuntimeError("vkiso: building the module needs CMake (Debian: apt-get install cmake ninja-build)")
        build_dir = os.environ.get("VKISO_CMAKE_BUILD_DIR")
        if build_dir:
            build_dir = os.path.abspath(build_dir)
            if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
                raise RuntimeError(f"VKISO_CMAKE_BUILD_DIR={build_dir}: no CMakeCache.txt there (not a configured "
                                   "CMake build)")
        else:
            build_dir = os.path.join(os.path.abspath(self.build_temp), "cmake")
            if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
                args = [cmake, "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release", "-DVKISO_TESTS=OFF",
                        "-DVKISO_PYTHON=ON", f"-DPython_EXECUTABLE={sys.executable}"]
                if shutil.which("ninja"):
                    args += ["-G", "Ninja"]
                args += shlex.split(os.environ.get("VKISO_CMAKE_ARGS", ""))
                subprocess.run(args, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(self.parallel or os.cpu_count() or 1)
        subprocess.run([cmake, "--build", build_dir, "--target", "_vkiso", "--parallel", jobs], check=True)
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        built = os.path.join(build_dir, "python", "vkiso", "_vkiso" + suffix)
        if not os.path.exists(built):
            found = glob.glob(os.path.join(build_dir, "python", "vkiso", "_vkiso*"))
            raise RuntimeError(f"vkiso: {build_dir} has no {os.path.basename(built)} for {sys.executable}"
                               + (f" (it has {', '.join(map(os.path.basename, found))}: built for another "
                                  "interpreter)" if found else
                                  " (CMake found no numpy or pybind11 for it: see its output above; Debian: "
                                  "apt-get install python3-numpy pybind11-dev python3-dev)"))
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built, target)


# Beside a CMake build in build/, not over it; egg_info wants its folder made.
os.makedirs(os.path.join("build", "setuptools"), exist_ok=True)
setup(
    version=version(),
    package_dir={"": "python"},
    packages=["vkiso"],
    package_data={"vkiso": ["py.typed", "*.pyi"]},
    include_package_data=False,
    ext_modules=[Extension("vkiso._vkiso", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build/setuptools"}, "egg_info": {"egg_base": "build/setuptools"}},
)
