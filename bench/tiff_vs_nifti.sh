#!/usr/bin/env bash
# Issue 28's TIFF target: reading ch2 (mricron-data, 181 x 217 x 181 u8) as a
# multi-page TIFF, as a folder of 181 slices and as a Deflate TIFF, beside
# the same samples as an uncompressed .nii, with build/vkiso_bench_read.
# Needs /usr/bin/python3 with nibabel and tifffile (python3-nibabel,
# python3-tifffile) to write the files.
# Prints the load average before and after.
# usage: bench/tiff_vs_nifti.sh [BUILD_DIR] [SCRATCH]
set -euo pipefail
. "$(dirname "$0")/load_average.sh"
load_start
build=${1:-build} scratch=${2:-/tmp/vkiso-tiff-bench}
ch2=/usr/share/mricron/templates/ch2.nii.gz
[ -f "$ch2" ] || { echo "tiff_vs_nifti: $ch2 is missing (mricron-data)" >&2; exit 1; }
rm -rf "$scratch" && mkdir -p "$scratch/slices"
/usr/bin/python3 - "$ch2" "$scratch" <<'PY'
import sys, nibabel as nib, numpy as np, tifffile
src, out = sys.argv[1], sys.argv[2]
im = nib.load(src)
a = np.asarray(im.dataobj)
nib.save(nib.Nifti1Image(a, im.affine), out + "/ch2.nii")
zyx = np.ascontiguousarray(a.transpose(2, 1, 0))  # pages along z, rows along y
tifffile.imwrite(out + "/ch2.tif", zyx, photometric="minisblack")
tifffile.imwrite(out + "/ch2-deflate.tif", zyx, photometric="minisblack", compression="zlib")
for k in range(zyx.shape[0]):
    tifffile.imwrite(out + "/slices/ch2_%d.tif" % k, zyx[k], photometric="minisblack")
PY
"$build/vkiso_bench_read" "$scratch/ch2.nii" "$scratch/ch2.tif" "$scratch/slices" "$scratch/ch2-deflate.tif" "$scratch/ch2.nii"
load_report
