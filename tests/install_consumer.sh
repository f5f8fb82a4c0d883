#!/usr/bin/env bash
# install_consumer: vkiso installs as a package another project can use.
# Installs the build tree into a scratch prefix, then, from outside the source
# and build trees, builds and runs examples/host_sphere two ways: with CMake
# (find_package(vkiso CONFIG REQUIRED), vkiso::vkiso) and with one compiler
# command from `pkg-config --cflags --libs vkiso`. Each program must name the
# device it ran on and print a sphere with vertices and triangles. Then
# examples/draw_offscreen (its own device, vkiso recording into its command
# buffer, an indirect draw) builds the same way and must write a PNG that is
# not blank. Fails on the first missing file, build path in the package, or
# bad output.
#
# usage: install_consumer.sh BUILD_DIR SOURCE_DIR SCRATCH_DIR LIBDIR CMAKE GENERATOR MAKE_PROGRAM CXX BUILD_TYPE PKG_CONFIG
set -euo pipefail
[ $# -eq 10 ] || { echo "usage: $0 BUILD SOURCE SCRATCH LIBDIR CMAKE GENERATOR MAKE_PROGRAM CXX BUILD_TYPE PKG_CONFIG" >&2; exit 2; }
build=$1 source=$2 scratch=$3 libdir=$4 cmake=$5 generator=$6 make_program=$7 cxx=$8 build_type=$9 pkg_config=${10}
fail() { echo "install_consumer: $*" >&2; exit 1; }
if [ -z "$pkg_config" ] || [ ! -x "$pkg_config" ]; then fail "pkg-config not found (scripts/install-deps.sh installs it)"; fi

rm -rf "$scratch"
mkdir -p "$scratch"
prefix=$scratch/prefix

# 1. The installed tree: every file a user needs, and no path into this checkout.
"$cmake" --install "$build" --prefix "$prefix" >"$scratch/install.log" || { cat "$scratch/install.log" >&2; fail "cmake --install failed"; }
for f in "$libdir/libvkiso.a" "$libdir/libvkiso_post.a" include/vkiso/post.hpp "$libdir/cmake/vkiso/vkisoPostTargets.cmake" include/vkiso/vkiso.hpp include/vkiso/gpu.hpp include/vkiso/methods.hpp bin/vkiso \
         "$libdir/cmake/vkiso/vkisoConfig.cmake" "$libdir/cmake/vkiso/vkisoConfigVersion.cmake" \
         "$libdir/cmake/vkiso/vkisoTargets.cmake" "$libdir/pkgconfig/vkiso.pc"; do
  [ -f "$prefix/$f" ] || fail "not installed: $f"
done
for tree in "$build" "$source"; do
  if grep -rlF "$tree" "$prefix/$libdir/cmake" "$prefix/$libdir/pkgconfig" "$prefix/include"; then
    fail "the installed files above name $tree: the package is not relocatable"
  fi
done

# Checks a program's output: a device named, vertices and triangles counted.
check_output() {  # name, output file
  cat "$2"
  grep -Eq '^device [^ ]+' "$2" || fail "$1 names no device"
  grep -Eq '^vertices [1-9][0-9]*$' "$2" || fail "$1 made no vertices"
  grep -Eq '^triangles [1-9][0-9]*$' "$2" || fail "$1 made no triangles"
}

# 2. CMake: the example configures against the prefix only (no package
# registry, so it cannot find the build tree), builds and runs.
"$cmake" -S "$source/examples/host_sphere" -B "$scratch/cmake-build" -G "$generator" -DCMAKE_MAKE_PROGRAM="$make_program" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE="$build_type" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$scratch/configure.log" || { cat "$scratch/configure.log" >&2; fail "find_package(vkiso) failed"; }
found=$(sed -n 's/^vkiso_DIR:PATH=//p' "$scratch/cmake-build/CMakeCache.txt")
[ "$found" = "$prefix/$libdir/cmake/vkiso" ] || fail "find_package(vkiso) found $found, not the installed package"
"$cmake" --build "$scratch/cmake-build" >"$scratch/build.log" || { cat "$scratch/build.log" >&2; fail "host_sphere (CMake) did not build"; }
"$scratch/cmake-build/host_sphere" >"$scratch/cmake.out" || { cat "$scratch/cmake.out"; fail "host_sphere (CMake) failed"; }
check_output "host_sphere (CMake)" "$scratch/cmake.out"

# 3. pkg-config: the same program from one compiler command.
export PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig
[ "$("$pkg_config" --modversion vkiso)" = "$(sed -n 's/^Version: //p' "$prefix/$libdir/pkgconfig/vkiso.pc")" ] || fail "pkg-config does not find vkiso.pc"
flags=$("$pkg_config" --cflags --libs vkiso) || fail "pkg-config --cflags --libs vkiso failed"
echo "pkg-config --cflags --libs vkiso: $flags"
case " $flags " in *" -I$prefix/"*) ;; *) fail "vkiso.pc does not point into $prefix" ;; esac
# shellcheck disable=SC2086  # the flags are words
"$cxx" -std=c++20 -O1 "$source/examples/host_sphere/main.cpp" -o "$scratch/host_sphere_pc" $flags \
  || fail "host_sphere does not build with pkg-config's flags"
"$scratch/host_sphere_pc" >"$scratch/pkg-config.out" || { cat "$scratch/pkg-config.out"; fail "host_sphere (pkg-config) failed"; }
check_output "host_sphere (pkg-config)" "$scratch/pkg-config.out"

# 4. examples/draw_offscreen: the application's own device and its own
# shaders (glslangValidator), drawing vkiso's buffers with an indirect draw.
"$cmake" -S "$source/examples/draw_offscreen" -B "$scratch/draw-build" -G "$generator" -DCMAKE_MAKE_PROGRAM="$make_program" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE="$build_type" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$scratch/draw-configure.log" || { cat "$scratch/draw-configure.log" >&2; fail "draw_offscreen did not configure"; }
"$cmake" --build "$scratch/draw-build" >"$scratch/draw-build.log" || { cat "$scratch/draw-build.log" >&2; fail "draw_offscreen did not build"; }
png=$scratch/draw_offscreen.png
"$scratch/draw-build/draw_offscreen" "$png" >"$scratch/draw.out" || { cat "$scratch/draw.out"; fail "draw_offscreen failed"; }
cat "$scratch/draw.out"
grep -Eq '^device [^ ]+' "$scratch/draw.out" || fail "draw_offscreen names no device"
grep -Eq '^triangles [1-9][0-9]*$' "$scratch/draw.out" || fail "draw_offscreen drew no triangles"
# The PNG itself, read with zlib alone (the example writes unfiltered rows):
# RGB, and between 5 % and 60 % of its pixels not the white background.
python3 - "$png" <<'PY' || fail "draw_offscreen's PNG is blank or unreadable"
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
pos, idat, width, height = 8, b"", 0, 0
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        width, height, depth, colour = struct.unpack(">IIBB", body[:10])
        assert (depth, colour) == (8, 2), "not 8-bit RGB"
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
raw = zlib.decompress(idat)
stride = 1 + 3 * width
assert len(raw) == stride * height, "wrong size"
covered = 0
for y in range(height):
    row = raw[y * stride:(y + 1) * stride]
    assert row[0] == 0, "a filtered row"
    covered += sum(1 for x in range(width) if row[1 + 3 * x:4 + 3 * x] != b"\xff\xff\xff")
share = covered / (width * height)
print(f"draw_offscreen.png: {width}x{height}, {share:.1%} covered")
assert 0.05 < share < 0.6, "blank, or nothing but surface"
PY
# 5. examples/post_sphere: vkiso::post (components, smoothing, decimation,
# render-ready order), which brings meshoptimizer along.
"$cmake" -S "$source/examples/post_sphere" -B "$scratch/post-build" -G "$generator" -DCMAKE_MAKE_PROGRAM="$make_program" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE="$build_type" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$scratch/post-configure.log" || { cat "$scratch/post-configure.log" >&2; fail "post_sphere did not configure"; }
"$cmake" --build "$scratch/post-build" >"$scratch/post-build.log" || { cat "$scratch/post-build.log" >&2; fail "post_sphere did not build"; }
"$scratch/post-build/post_sphere" >"$scratch/post.out" || { cat "$scratch/post.out"; fail "post_sphere failed"; }
check_output "post_sphere" "$scratch/post.out"
echo "install_consumer: ok"
