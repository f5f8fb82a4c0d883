#!/usr/bin/env bash
# Strong and weak scaling of vkiso-mpi extract on this machine: prints one
# row per (run, ranks) with the wall time (rank 0's total), the slowest
# rank's extraction and the vertices/triangles, from --json.
#   strong: the same grid on 1..N ranks
#   weak:   64 planes of 256x256 per rank
# Ranks are not bound to cores (--bind-to none): each uses every thread it
# finds, and Open MPI would otherwise pin a rank and its threads to one core.
# usage: bench/mpi_scaling.sh BUILD_DIR [MAX_RANKS=4] [DEVICE=cpu]
set -euo pipefail
. "$(dirname "$0")/load_average.sh"
load_start
build=${1:?usage: $0 BUILD_DIR [MAX_RANKS] [DEVICE]} max=${2:-4} device=${3:-cpu}
scratch=$(mktemp -d) && trap 'rm -rf "$scratch"' EXIT
run() {  # label ranks args...
  local label=$1 n=$2; shift 2
  mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$n" "$build/vkiso-mpi" extract "$@" --device "$device" \
    -o "$scratch/out.ply" --json | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
slowest = max(r["extract_seconds"] for r in j["split"])
row = (sys.argv[1], j["ranks"], j["phase_seconds"]["total"], slowest, j["vertices"], j["triangles"])
print("%-34s %5d %9.3f %11.3f %10d %10d" % row)' "$label"
}
printf '%-34s %5s %9s %11s %10s %10s\n' run ranks total_s extract_s vertices triangles
for n in $(seq 1 "$max"); do run "strong: torus 256^3" "$n" --object torus:c=80,a=30 --grid 256; done
ch2=/usr/share/mricron/templates/ch2.nii.gz
[ -f "$ch2" ] && for n in $(seq 1 "$max"); do run "strong: ch2 iso 49.5" "$n" "$ch2" --iso 49.5; done
for n in $(seq 1 "$max"); do run "weak: sphere 256x256x(64/rank)" "$n" --object "sphere:r=100" --grid "256,256,$((64 * n))"; done
load_report
