#!/usr/bin/env bash
# The SHA-256 of every method's mesh on every paper object, on ch2 and on
# random fields, from each device: what a refactoring must leave the same
# bytes. Usage:
#   scripts/mesh-digests.sh VKISO [--check FILE | --write FILE]
# With --check, fails naming every line that differs from FILE.
# tests/mesh_digests.txt holds the digests of ac8231a, the last commit before
# issue 27 reshaped the engine (cdde43a's differ only in mt6's ch2 mesh, one
# vertex whose gradient vanishes and which issue 26 gave a normal), with the
# volume files' lines made again for issue 28: a file's mesh now faces out
# of its bright object (--inside above) and its PLY says "comment vkiso
# space RAS"; with --inside below and that line taken out, ch2's mc and mt6
# meshes were checked to be ac8231a's bytes.
# mc33's lines are those of the commit that cut every tube within chord_ok
# (the annulus search): the cells that kept an inner edge against it changed
# in ch2, the noised sphere and the random f32 field, and nothing else.
set -euo pipefail
vkiso="$1"
mode="${2:-}"
file="${3:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Random fields, the same bytes everywhere (an LCG, no numpy): u8 samples,
# whose iso 127.5 no sample equals, and f32 samples in [-1, 1) at iso 0.
/usr/bin/python3 - "$work" <<'EOF'
import struct, sys
out = sys.argv[1]
state = 12345
def rand():
    global state
    state = (state * 6364136223846793005 + 1442695040888963407) % 2**64
    return state >> 33
with open(out + "/random_u8.raw", "wb") as f:
    f.write(bytes(rand() & 255 for _ in range(23 * 19 * 17)))
with open(out + "/random_f32.raw", "wb") as f:
    f.write(b"".join(struct.pack("<f", rand() / 2**30 - 1.0) for _ in range(31 * 29 * 27)))
EOF

inputs=()
for object in sphere noisedsph cube csph torus sombrero; do inputs+=("--object $object --grid 64"); done
inputs+=("--object torus:c=9,a=4 --grid 37,29,23")
inputs+=("$work/random_u8.raw --raw-dims 23,19,17 --raw-type u8 --iso 127.5")
inputs+=("$work/random_f32.raw --raw-dims 31,29,27 --raw-type f32 --spacing 0.5,1,2 --iso 0")
ch2="${VKISO_CH2:-/usr/share/mricron/templates/ch2.nii.gz}"  # mricron-data (scripts/install-deps.sh)
[[ -f "$ch2" ]] && inputs+=("$ch2 --iso 49.5")

# The devices to run ($VKISO_DIGEST_DEVICES, all three where unset): the
# suite runs cpu only, as cpu_test and gpu_test prove the others give its
# bytes; a refactoring of one device checks that one.
devices="${VKISO_DIGEST_DEVICES:-reference cpu lavapipe}"
methods="mc mt5 mt6 ccl mc33"
digests="$work/digests.txt"
for input in "${inputs[@]}"; do
    for method in $methods; do
        for device in $devices; do
            # ch2 on the one-thread reference and through ASan takes long; the
            # cpu device and lavapipe are byte-identical to it (gpu_test).
            [[ "$input" == "$ch2"* && "$device" == reference ]] && continue
            # shellcheck disable=SC2086
            "$vkiso" extract $input --method "$method" --device "$device" -q -o "$work/mesh.ply" >/dev/null
            name="${input//$work\//}"
            name="${name//$ch2/ch2}"
            echo "$(sha256sum < "$work/mesh.ply" | cut -c1-64)  $method $device $name" >> "$digests"
        done
    done
done

case "$mode" in
--write) cp "$digests" "$file" ;;
--check)
    # The lines of the devices run, and without the scan none of its meshes (said so).
    [[ -f "$ch2" ]] || echo "no $ch2: ch2's meshes are not compared" >&2
    expected="$work/expected"
    awk -v devices=" $devices " -v scan="$([[ -f "$ch2" ]] && echo 1)" \
        'index(devices, " " $3 " ") && (scan || $4 != "ch2")' "$file" > "$expected"
    if ! diff <(sort -k2 "$expected") <(sort -k2 "$digests") > "$work/diff"; then
        echo "meshes differ from $file:" >&2
        cat "$work/diff" >&2
        exit 1
    fi
    echo "$(wc -l < "$digests") meshes are the same bytes as in $file"
    ;;
*) cat "$digests" ;;
esac
