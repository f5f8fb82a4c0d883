#!/usr/bin/env bash
# mpi_extract: `mpirun -np N vkiso-mpi extract` writes the very file `vkiso
# extract` writes on one machine, for N = 1..4, on objects at odd sizes and
# every method, on random raw fields at odd sizes (one with fewer planes than
# ranks), on the ch2 scan and on lavapipe; and a rank that fails ends the
# whole run with its message and no output file. As root in CI:
# --allow-run-as-root --oversubscribe (2 cores, up to 4 ranks).
#
# usage: mpi_extract.sh VKISO VKISO_MPI MPIEXEC SCRATCH
set -euo pipefail
[ $# -eq 4 ] || { echo "usage: $0 VKISO VKISO_MPI MPIEXEC SCRATCH" >&2; exit 2; }
vkiso=$1 vkiso_mpi=$2 mpiexec=$3 scratch=$4
fail() { echo "mpi_extract: $*" >&2; exit 1; }
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
mpi() { local n=$1; shift; "$mpiexec" --allow-run-as-root --oversubscribe -np "$n" "$vkiso_mpi" "$@"; }

# Every rank count gives one.ply's bytes. Args: a name, then vkiso extract's
# arguments; the rank counts are $RANKS (1 to 4 where unset: the cases of
# few planes; the others take fewer, as each run costs an MPI start).
same_file() {
  local name=$1; shift
  "$vkiso" extract "$@" -q -o "$name-one.ply" >/dev/null || fail "$name: vkiso extract failed"
  for n in ${RANKS:-1 2 3 4}; do
    mpi "$n" extract "$@" -o "$name-$n.ply" --json >"$name-$n.json" || fail "$name: vkiso-mpi -np $n failed"
    cmp -s "$name-one.ply" "$name-$n.ply" || fail "$name: -np $n wrote a different file than vkiso extract"
  done
  echo "ok  $name (np ${RANKS:-1 2 3 4})"
}

same_file torus-mc --object torus:c=12,a=5 --grid 37,35,31 --method mc --device cpu
for m in mt5 mt6 ccl mc33; do
  RANKS="3" same_file "torus-$m" --object torus:c=12,a=5 --grid 37,35,31 --method $m --device cpu
done
RANKS="2" same_file noisedsph-mt5 --object noisedsph:r=9 --grid 25,23,27 --method mt5 --device cpu
RANKS="3" same_file sphere-reference --object sphere:r=8 --grid 21,19,23 --method mt5 --device reference

# Random u8 fields, raw files at odd sizes; the second has 3 planes for 4 ranks.
head -c $((23 * 19 * 17)) /dev/urandom >random.raw
head -c $((31 * 9 * 3)) /dev/urandom >thin.raw
for m in mc mc33 ccl; do
  ranks="2 4"; [ $m = mc ] && ranks="1 2 3 4"
  RANKS="$ranks" same_file "random-$m" random.raw --raw-dims 23,19,17 --raw-type u8 --iso 127.5 --method $m --device cpu
  RANKS="$ranks" same_file "thin-$m" thin.raw --raw-dims 31,9,3 --raw-type u8 --iso 127.5 --method $m --device cpu
done
# A 16-bit big-endian raw file with a spacing, read by offset.
head -c $((2 * 17 * 15 * 13)) /dev/urandom >random16.raw
RANKS="4" same_file random16-mt6 random16.raw --raw-dims 17,15,13 --raw-type u16 --raw-big-endian --spacing 0.5,1,2 --iso 30000 --method mt6 --device cpu

# Uncompressed headers are read by offset, each rank its planes only, with
# the samples as stored and the whole frame applied, as on one machine.
reads_by_offset() { grep -q '"reading":"by offset' "$1-4.json" || fail "$1: not read by offset: $(cat "$1-4.json")"; }
{ printf 'NRRD0004\ntype: ushort\ndimension: 3\nsizes: 17 15 13\nendian: big\nencoding: raw\n'
  printf 'space directions: (0.5,0,0) (0,-1,0) (0,0,-2)\nspace origin: (1,2,3)\n\n'; cat random16.raw; } >flipped.nrrd
"$vkiso" info flipped.nrrd | grep -q "RPI, axis-aligned" || fail "flipped.nrrd: $("$vkiso" info flipped.nrrd)"
RANKS="4" same_file nrrd-flipped flipped.nrrd --iso 30000 --method mc --device cpu && reads_by_offset nrrd-flipped
printf 'ObjectType = Image\nNDims = 3\nTransformMatrix = -1 0 0 0 1 0 0 0 -1\nOffset = 0 0 0\nElementSpacing = 1 1 1.5\nDimSize = 23 19 17\nElementType = MET_UCHAR\nHeaderSize = 5\nElementDataFile = random.dat\n' >flipped.mhd
{ printf 'skip!'; cat random.raw; } >random.dat
RANKS="4" same_file mhd-flipped flipped.mhd --iso 127.5 --method mt5 --device cpu && reads_by_offset mhd-flipped

# TIFF stacks (issue 28), written with tifffile: a Deflate multi-page file and
# a folder of slices, each rank decoding only its own pages or files.
if /usr/bin/python3 -c "import numpy, tifffile" 2>/dev/null; then
  /usr/bin/python3 - <<'PY'
import os, numpy as np, tifffile
a = np.fromfile("random.raw", np.uint8).reshape(17, 19, 23)  # z, y, x
tifffile.imwrite("random.tif", a, photometric="minisblack", compression="zlib")
os.makedirs("slices", exist_ok=True)
for k in range(a.shape[0]):
    tifffile.imwrite("slices/r%d.tif" % k, a[k], photometric="minisblack")
PY
  RANKS="4" same_file tiff-mc random.tif --iso 127.5 --method mc --device cpu && reads_by_offset tiff-mc
  RANKS="4" same_file tiff-folder-mt5 slices --spacing 1,1,2 --iso 127.5 --method mt5 --device cpu && reads_by_offset tiff-folder-mt5
else
  echo "skip TIFF: /usr/bin/python3 has no tifffile (python3-tifffile)"
fi

# A time series (issue 28): a 4-D NIfTI with an oblique frame, volume 1 of 3
# by offset, each rank its planes of that volume only; --series picks a DICOM
# series as vkiso extract's does.
if /usr/bin/python3 -c "import numpy, nibabel" 2>/dev/null; then
  /usr/bin/python3 - <<'PY'
import numpy as np, nibabel as nib
a = np.fromfile("random.raw", np.uint8).reshape(17, 19, 23).transpose(2, 1, 0)  # x, y, z
series = np.stack([a, 255 - a, a // 2], axis=3)
c, s = np.cos(0.4), np.sin(0.4)
affine = np.array([[c, -s, 0, 10], [0, 0, 1.5, -20], [s, c, 0, 30], [0, 0, 0, 1.0]])
nib.save(nib.Nifti1Image(series, affine), "series.nii")
PY
  RANKS="4" same_file time-volume1-mt6 series.nii --volume 1 --iso 127.5 --method mt6 --device cpu && reads_by_offset time-volume1-mt6
  if mpi 2 extract series.nii --iso 127.5 -o series.ply >/dev/null 2>err.txt; then fail "a time series without --volume ran"; fi
  grep -q "time series of 3 volumes" err.txt || { cat err.txt; fail "a time series without --volume is not named"; }
else
  echo "skip time series: /usr/bin/python3 has no nibabel (python3-nibabel)"
fi

ch2=/usr/share/mricron/templates/ch2.nii.gz
if [ -f "$ch2" ]; then
  RANKS="4" same_file ch2-mc "$ch2" --iso 49.5 --method mc --device cpu
  grep -q '"reading":"a compressed stream' ch2-mc-4.json || fail "ch2: $(cat ch2-mc-4.json)"
  gzip -dc "$ch2" >ch2.nii
  RANKS="4" same_file ch2-nii-ccl ch2.nii --iso 49.5 --method ccl --device cpu && reads_by_offset ch2-nii-ccl
else
  echo "skip ch2: $ch2 is missing (Debian package mricron-data)"
fi
RANKS="3" same_file torus-lavapipe --object torus:c=10,a=4 --grid 29,27,25 --method mt6 --device lavapipe

# The split follows the work: on a sphere near one end, the ranks' work is
# closer than their plane counts.
mpi 3 extract --object "sphere:r=6" --grid 33,33,90 --device cpu --json >split.json || fail "split run failed"
/usr/bin/python3 - split.json <<'PY' || fail "the split does not follow the work"
import json, sys
s = json.load(open(sys.argv[1]))["split"]
planes = [r["planes"][1] - r["planes"][0] for r in s]
work = [r["work"] for r in s]
assert sum(planes) == 90 and s[0]["planes"][0] == 0 and s[-1]["planes"][1] == 90, planes
assert max(work) / min(work) < max(planes) / min(planes), (planes, work)
PY
echo "ok  split by work"

# A rank that fails: every rank stops, the message names it, no file is left.
for step in read extract write; do
  if VKISO_MPI_FAIL=2:$step mpi 4 extract --object torus --grid 33 -o failed.ply 2>err.txt >/dev/null; then
    fail "a failure injected at $step on rank 2 did not fail the run"
  fi
  grep -q "rank 2: injected failure at $step" err.txt || { cat err.txt; fail "the error does not name rank 2's failure at $step"; }
  ls failed.ply* >/dev/null 2>&1 && fail "a failed run ($step) left an output file: $(ls failed.ply*)"
done
echo "ok  a failing rank ends the run"
# A NaN sample in one rank's planes of a file read by offset: vkiso extract's message.
/usr/bin/python3 -c "
import struct; d = [1.0] * (5 * 5 * 6); d[5 * 5 * 4 + 7] = float('nan')
open('nan.raw', 'wb').write(struct.pack('<%df' % len(d), *d))"
"$vkiso" extract nan.raw --raw-dims 5,5,6 --raw-type f32 2>one-err.txt >/dev/null && fail "vkiso read the NaN"
if mpi 3 extract nan.raw --raw-dims 5,5,6 --raw-type f32 -o nan.ply 2>err.txt >/dev/null; then fail "a NaN was read"; fi
grep -qF "$(sed 's/^vkiso: error: //' one-err.txt)" err.txt || { cat one-err.txt err.txt; fail "the NaN's message differs"; }
ls nan.ply* >/dev/null 2>&1 && fail "the NaN run left an output file"
echo "ok  a NaN in a slab read by offset gives vkiso extract's message"

# An unreadable slab: a raw file shorter than its dimensions.
head -c 1000 /dev/urandom >short.raw
if mpi 3 extract short.raw --raw-dims 10,10,20 --raw-type u8 -o short.ply 2>err.txt >/dev/null; then fail "a short raw file was read"; fi
grep -q "short.raw" err.txt || { cat err.txt; fail "the error does not name the file"; }
ls short.ply* >/dev/null 2>&1 && fail "a failed run left an output file"
"$vkiso" extract short.raw --raw-dims 10,10,20 --raw-type u8 2>one-err.txt >/dev/null && fail "vkiso read the short file"
grep -qF "$(sed 's/^vkiso: error: //' one-err.txt)" err.txt || { cat err.txt one-err.txt; fail "the message differs from vkiso extract's"; }
echo "ok  a short raw file is refused as vkiso extract refuses it"
# Not PLY: refused before anything is read.
if mpi 2 extract --object torus -o out.obj 2>err.txt >/dev/null; then fail "an .obj output was accepted"; fi
grep -q "writes PLY" err.txt || fail "no clear error for a non-PLY output"

# --- A full disk (a 1 MiB tmpfs; mounting needs root): the run fails with
# the reason and leaves nothing, whether the file system reserves the space
# up front (fallocate) or only the writes' counts can tell
# (VKISO_TEST_NO_FALLOCATE), and when not even the header fits.
mkdir -p full
if mount -t tmpfs -o size=1m tmpfs full 2>/dev/null; then
  trap 'umount "$scratch/full" 2>/dev/null || true' EXIT
  head -c $((30 * 30 * 30)) /dev/urandom >dense.raw  # a 1.9 MB PLY
  full_disk_fails() {  # args: what it must say, the ranks, then the run's environment
    local say=$1 n=$2; shift 2
    if env "$@" "$mpiexec" --allow-run-as-root --oversubscribe -np "$n" "$vkiso_mpi" extract dense.raw --raw-dims 30,30,30 \
         --raw-type u8 --iso 127.5 --device cpu -o full/dense.ply --json >out.json 2>err.txt; then
      fail "full disk (-np $n $*): exit 0: $(cat out.json)"
    fi
    grep -q "cannot write 'full/dense.ply': .*$say" err.txt || { cat err.txt; fail "full disk (-np $n $*): no clear error"; }
    [ -s out.json ] && fail "full disk (-np $n $*): printed its figures: $(cat out.json)"
    [ -z "$(ls full)" ] || fail "full disk (-np $n $*): left $(ls full)"
  }
  for n in 1 2; do
    full_disk_fails "No space left on device" $n
    full_disk_fails "wrote [0-9]* of [0-9]* bytes" $n VKISO_TEST_NO_FALLOCATE=1
  done
  head -c 2000000 /dev/zero >full/filler 2>/dev/null || true
  if VKISO_TEST_NO_FALLOCATE=1 mpi 2 extract --object torus --grid 33 -o full/t.ply >/dev/null 2>err.txt; then
    fail "a full disk took the header"
  fi
  grep -q "cannot write 'full/t.ply': No space left on device (MPI_File_write_at wrote 0" err.txt || { cat err.txt; fail "the header's failed write is not named"; }
  ls full/t.ply* >/dev/null 2>&1 && fail "a failed header write left $(ls full/t.ply*)"
  umount full && trap - EXIT
  echo "ok  a full disk fails the run with its reason, and leaves no file"
else
  echo "skip full disk: cannot mount a tmpfs here (needs root)"
fi

# --- Every rank must be started alike (MPMD launches; a stale copy of the
# input on one node). mpmd WHAT A... -- B...: rank 0 runs extract A, rank 1
# extract B; unless WHAT is "ok", the run is refused on every rank, naming
# rank 1 and WHAT, and writes nothing.
mpmd() {
  local what=$1 a=() b=(); shift
  while [ "$1" != -- ]; do a+=("$1"); shift; done; shift; b=("$@")
  rm -f mpmd.ply
  if timeout 60 "$mpiexec" --allow-run-as-root --oversubscribe -np 1 "$vkiso_mpi" extract "${a[@]}" -o mpmd.ply : \
       -np 1 "$vkiso_mpi" extract "${b[@]}" -o mpmd.ply >/dev/null 2>err.txt; then
    [ "$what" = ok ] || fail "ranks differing in $what: exit 0"
    "$vkiso" extract "${a[@]}" -q -o mpmd-one.ply >/dev/null || fail "vkiso extract ${a[*]} failed"
    cmp -s mpmd.ply mpmd-one.ply || fail "ranks with alike runs (${b[*]}) wrote another file than vkiso extract"
    return
  fi
  [ "$what" = ok ] && { cat err.txt; fail "alike ranks (${b[*]}) were refused"; }
  grep -q "differ from rank 0's ([^)]*): rank 1 ([^)]*) in its $what" err.txt || { cat err.txt; fail "no clear refusal of $what"; }
  ls mpmd.ply* >/dev/null 2>&1 && fail "a refused run ($what) left $(ls mpmd.ply*)"
  return 0
}
r="random.raw --raw-dims 23,19,17 --raw-type u8 --device cpu"
mpmd "arguments (--iso)" $r --iso 127.5 -- $r --iso 100
mpmd "arguments (--method)" $r --iso 127.5 --method mc -- $r --iso 127.5 --method ccl
mpmd "arguments (--grid)" --object torus --grid 33 -- --object torus --grid 33,33,34
mpmd "arguments (FILE or --object)" --object torus --grid 33 -- --object sphere --grid 33
cp random.raw stale.raw && printf '\x01' | dd of=stale.raw bs=1 seek=4000 conv=notrunc status=none
[ "$(od -An -tu1 -j4000 -N1 random.raw)" = "$(od -An -tu1 -j4000 -N1 stale.raw)" ] && printf '\x02' | dd of=stale.raw bs=1 seek=4000 conv=notrunc status=none
mpmd "input (sampled bytes)" $r --iso 127.5 -- stale.raw --raw-dims 23,19,17 --raw-type u8 --device cpu --iso 127.5
# Grids that differ (here 13 planes against 12) crashed the run.
{ sed -n '1,/^$/p' flipped.nrrd | sed 's/sizes: 17 15 13/sizes: 17 15 12/'; head -c $((2 * 17 * 15 * 12)) random16.raw; } >fewer.nrrd
mpmd "input (grid or frame, size, sampled bytes)" flipped.nrrd --iso 30000 --device cpu -- fewer.nrrd --iso 30000 --device cpu
if timeout 60 "$mpiexec" --allow-run-as-root --oversubscribe -np 1 "$vkiso_mpi" extract $r -o mpmd.ply : -np 1 \
     "$vkiso_mpi" extract $r --bogus -o mpmd.ply >/dev/null 2>err.txt; then fail "a rank whose arguments do not parse ran"; fi
grep -q "rank 1: its arguments do not parse: .*--bogus" err.txt || { cat err.txt; fail "rank 1's parse error is not named"; }
# Alike: the same bytes at another path, another device.
cp random.raw "$scratch/copy.raw"
mpmd ok $r --iso 127.5 -- "$scratch/copy.raw" --raw-dims 23,19,17 --raw-type u8 --device reference --iso 127.5
echo "ok  ranks given other arguments or input are refused, by rank and host"

# --- The output: written through a link, and no temporary file outlives a
# run a signal ends; what SIGKILL leaves, the next run or `clean` removes.
"$vkiso" extract --object torus --grid 33 -q -o torus-one.ply >/dev/null
mkdir -p real && ln -sfn real/torus.ply link.ply
mpi 2 extract --object torus --grid 33 -o link.ply >/dev/null || fail "writing through a link failed"
[ -L link.ply ] || fail "the link was replaced"
cmp -s real/torus.ply torus-one.ply || fail "the link's target is not vkiso extract's file"
ls real/torus.ply.tmp* >/dev/null 2>&1 && fail "writing through a link left $(ls real/torus.ply.tmp*)"
echo "ok  a linked output is written through the link"

# killed N SIGNAL WHO: an N-rank run held still mid-write gets SIGNAL, sent
# to rank 0, to another rank or to mpirun (WHO: 0, 1 or mpirun) once its
# temporary file exists; sets $tmp to that file's name.
killed() {
  local n=$1 sig=$2 who=$3 pid=
  rm -f sig.ply
  VKISO_TEST_PAUSE_WRITE_MS=5000 "$mpiexec" --allow-run-as-root --oversubscribe -np "$n" "$vkiso_mpi" extract \
    --object torus --grid 33 -o sig.ply >/dev/null 2>err.txt &
  local run=$!
  tmp=
  for _ in $(seq 300); do tmp=$(ls sig.ply.tmp-vkiso-mpi-* 2>/dev/null) && break; sleep 0.05; done
  [ -n "$tmp" ] || { kill $run; fail "no temporary sig.ply.tmp-vkiso-mpi-HOST-PID appeared"; }
  case $who in
    0) pid=${tmp##*-} ;;
    1) pid=$(pgrep -P $run | grep -vx "${tmp##*-}" | head -1) ;;
    mpirun) pid=$run ;;
  esac
  kill -s "$sig" "$pid"
  if wait $run; then fail "a run sent SIG$sig ($who) exited 0"; fi
  ls sig.ply >/dev/null 2>&1 && fail "a run sent SIG$sig ($who) wrote sig.ply"
  return 0
}
for case in "TERM 0" "TERM 1" "HUP 1" "INT mpirun" "TERM mpirun" "KILL 1"; do
  killed 2 $case
  ls sig.ply.tmp* >/dev/null 2>&1 && fail "SIG$case left $(ls sig.ply.tmp*)"
done
# SIGKILL to every rank leaves the temporary, named for its writer: the next run removes it...
killed 1 KILL 0
[ -f "$tmp" ] || fail "SIGKILL of the only rank left no temporary (the test needs one)"
mpi 2 extract --object torus --grid 33 -o sig.ply >/dev/null 2>err.txt || fail "the run after a SIGKILL failed"
grep -q "removed sig.ply.tmp-vkiso-mpi-.*, left by a run that was killed" err.txt || { cat err.txt; fail "no note of the removed leftover"; }
ls sig.ply.tmp* >/dev/null 2>&1 && fail "the next run left $(ls sig.ply.tmp*)"
cmp -s sig.ply torus-one.ply || fail "the run after a SIGKILL wrote another file"
# ... and so does `vkiso-mpi clean`, which keeps another host's unless told.
killed 1 KILL 0
cp "$tmp" sig.ply.tmp-vkiso-mpi-elsewhere-42
"$vkiso_mpi" clean sig.ply >clean.txt 2>&1 || { cat clean.txt; fail "vkiso-mpi clean failed"; }
[ -e "$tmp" ] && fail "vkiso-mpi clean kept $tmp, whose writer is gone"
[ -e sig.ply.tmp-vkiso-mpi-elsewhere-42 ] || fail "vkiso-mpi clean removed another host's temporary"
grep -q "kept sig.ply.tmp-vkiso-mpi-elsewhere-42: written from elsewhere" clean.txt || { cat clean.txt; fail "clean did not say what it kept"; }
"$vkiso_mpi" clean --any-host sig.ply >clean.txt 2>&1 || fail "vkiso-mpi clean --any-host failed"
ls sig.ply.tmp* >/dev/null 2>&1 && fail "clean --any-host left $(ls sig.ply.tmp*)"
echo "ok  signals leave no temporary file; SIGKILL's is removed by the next run or by clean"
echo "mpi_extract: all passed"
