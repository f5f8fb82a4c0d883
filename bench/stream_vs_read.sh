#!/bin/bash
# Streamed extraction beside the in-memory one and beside one read of the
# file (`cat FILE > /dev/null`), cold (page cache dropped: needs root) and
# warm, with each run's wall time and peak RSS (GNU time's %M). Prints the
# load average before and after; a run above a load of 1.5 is flagged.
#
#   bench/stream_vs_read.sh VKISO NX NY NZ LIMIT [METHOD]
#   e.g. bench/stream_vs_read.sh build/vkiso 1024 1024 2048 256M mc
set -euo pipefail
vkiso=$1 nx=$2 ny=$3 nz=$4 limit=$5 method=${6:-mc}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
c++ -O2 -o "$dir/sphere_volume" "$(dirname "$0")/sphere_volume.cpp"
"$dir/sphere_volume" "$nx" "$ny" "$nz" "$dir/in.raw"
args=("$dir/in.raw" --raw-dims "$nx,$ny,$nz" --raw-type u8 --iso 127.5 --method "$method" --device cpu -q)
. "$(dirname "$0")/load_average.sh"
load_start
cold() { sync; echo 3 > /proc/sys/vm/drop_caches 2>/dev/null || echo "(could not drop the page cache: warm)"; }
run() {  # NAME COMMAND...
    local name=$1; shift
    /usr/bin/time -f "$name: %e s, peak RSS %M KiB" "$@" > /dev/null
}
for state in cold warm; do
    echo "--- $state"
    [ $state = cold ] && cold; run "cat FILE > /dev/null" cat "$dir/in.raw"
    [ $state = cold ] && cold; run "streamed --memory-limit $limit" "$vkiso" extract "${args[@]}" --memory-limit "$limit" -o "$dir/st.ply"
    [ $state = cold ] && cold; run "in memory" "$vkiso" extract "${args[@]}" -o "$dir/mem.ply"
    cmp "$dir/st.ply" "$dir/mem.ply" && echo "the same bytes ($(stat -c %s "$dir/st.ply") bytes)"
done
load_report
