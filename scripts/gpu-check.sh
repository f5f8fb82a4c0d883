#!/usr/bin/env bash
# On a machine with a real GPU (no network needed; CMake, Ninja, a compiler,
# glslang and the Vulkan headers and loader installed, or a build carried
# in): builds vkiso, checks that the GPU's meshes have the reference's
# topology, and times the extraction beside the CPU path, a streamed
# extraction under --memory-limit beside the whole one (the same bytes, the
# peak within the limit) and a new iso-value on a resident volume, in well
# under ten minutes. Prints one line per check and a summary; exits non-zero if a
# check fails. Figures go to $OUT/gpu-check.json when OUT is set.
#
#   bash scripts/gpu-check.sh [BUILD_DIR]
#
# DEVICE (default gpu) picks the device under test; QUICK=1 shrinks the
# timed grids (a dry run on lavapipe: DEVICE=lavapipe QUICK=1). The device is
# checked and timed reading samples both ways (VKISO_TEXEL_READS=0 and 1:
# storage buffers, a GPU's default, and uniform texel buffers, lavapipe's).
#
# Real GPUs round differently from the CPU (fused multiply-adds aside, which
# the shaders forbid, their sqrt and division are not correctly rounded), so
# positions may differ in the last bits from the reference's; the counts of
# vertices and triangles, and the surface they make, must not.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-gpu}
out=${OUT:-/tmp/vkiso-gpu-check}
mkdir -p "$out"
start=$(date +%s)

if [ ! -x "$build/vkiso" ]; then
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVKISO_TESTS=OFF
    cmake --build "$build" --target vkiso_cli
fi
vkiso="$build/vkiso"
"$vkiso" devices | tee "$out/devices.txt"

/usr/bin/env python3 - "$vkiso" "$out" "${DEVICE:-gpu}" "${QUICK:-0}" <<'EOF'
import json, math, os, subprocess, sys
vkiso, out, device_under_test, quick = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
failures, rows = [], []

def extract(device, *args, texels=None):
    env = dict(os.environ)
    if texels is not None:
        env["VKISO_TEXEL_READS"] = "1" if texels else "0"
    r = subprocess.run([vkiso, "extract", "--device", device, "--json", *args], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"{device} {' '.join(args)}: {r.stderr.strip()}")
    return json.loads(r.stdout)

# Topology: every method on objects and odd grids, the GPU against the CPU
# path (which equals the reference byte for byte).
cases = [("sphere", "63,65,67"), ("torus", "97,89,61"), ("noisedsph", "65,64,63"), ("csph", "130,66,40"),
         ("sombrero", "101,99,37")]
for obj, grid in cases:
    for m in ("mc", "mt5", "mt6", "ccl"):
        args = ["--object", obj, "--grid", grid, "--method", m]
        c = extract("cpu", *args)
        for texels in (False, True):
            g = extract(device_under_test, *args, texels=texels)
            reads = "texels" if texels else "storage"
            same = g["triangles"] == c["triangles"] and g["vertices"] == c["vertices"]
            close = abs(g["area"] - c["area"]) <= 1e-5 * max(1.0, c["area"])
            print(f"{'ok  ' if same and close else 'FAIL'} topology {obj} {grid} {m} ({reads}): "
                  f"{g['triangles']} vs {c['triangles']} triangles, area {g['area']:.6f} vs {c['area']:.6f}")
            if not (same and close):
                failures.append(f"{obj} {m} {reads}")

# Smoothing on the device (docs/postprocess.md, On the GPU): the same
# topology as the CPU's, a note that it ran on the device, and whether the
# file is the CPU's bytes (lavapipe's is; a GPU whose double division or
# sqrt is not correctly rounded may differ in the last bits).
for obj, grid in (("sphere", "64"), ("sombrero", "40")):
    for steps in (["--smooth", "10"], ["--smooth-sinc", "20"]):
        files = {}
        for device in ("cpu", device_under_test):
            path = f"{out}/smooth-{obj}-{steps[0][2:]}-{device.replace(':', '_')}.ply"
            r = extract(device, "--object", obj, "--grid", grid, *steps, "-o", path)
            files[device] = (r, open(path, "rb").read())
        (c, cb), (g, gb) = files["cpu"], files[device_under_test]
        on_device = any("smoothed on the device" in n for n in g.get("notes", []))
        same = g["triangles"] == c["triangles"] and g["vertices"] == c["vertices"]
        close = abs(g["area"] - c["area"]) <= 1e-5 * max(1.0, c["area"])
        ok = same and close and on_device
        print(f"{'ok  ' if ok else 'FAIL'} smoothing {obj} {' '.join(steps)}: on the device {on_device}, "
              f"{'the same bytes' if gb == cb else 'bytes differ'}, area {g['area']:.6f} vs {c['area']:.6f}")
        if not ok:
            failures.append(f"smoothing {obj} {steps[0]}")

# Speed: a sparse 1024^3 f32 field (the sphere, r = 25: 4 GiB of samples
# read once by RANGES) and the dense one of 512^3, cold and warm.
def timed(device, obj, grid, method="mc", texels=None):
    best = None
    for _ in range(2):
        r = extract(device, "--object", obj, "--grid", grid, "--method", method, texels=texels)
        best = r if best is None or r["seconds"] < best["seconds"] else best
    return best

speed = (("sphere", "128"), ("noisedsph", "96")) if quick else \
        (("sphere", "1024"), ("sphere:r=200", "512"), ("noisedsph", "512"))
for obj, grid in speed:
    for device, texels in ((device_under_test, False), (device_under_test, True), ("cpu", None)):
        r = timed(device, obj, grid, texels=texels)
        dims = [int(d) for d in grid.split(",")]
        n = math.prod(dims * 3 if len(dims) == 1 else dims)
        if texels is not None:
            r["device"] += " (texels)" if texels else " (storage)"
        row = {"object": obj, "grid": grid, "device": r["device"], "seconds": r["seconds"],
               "setup_seconds": r["setup_seconds"], "triangles": r["triangles"],
               "pass_seconds": r.get("pass_seconds", {}), "read_GBps": 4 * n / r["seconds"] / 1e9}
        rows.append(row)
        print(f"time {obj} {grid} {r['device']}: {r['seconds']:.4f} s ({row['read_GBps']:.1f} GB/s of samples), "
              f"setup {r['setup_seconds']:.3f} s, {r['triangles']} triangles, passes {row['pass_seconds']}")

# Streamed extraction (docs/streaming.md) on the device: the sphere's planes
# sampled a slab at a time under --memory-limit, beside the same extraction
# held whole; the two files must be the same bytes, the peak within the limit.
def run_measured(argv):
    """The command's JSON and its own peak resident memory (wait4's rusage)."""
    with open(f"{out}/stdout.json", "w") as so, open(f"{out}/stderr.txt", "w") as se:
        p = subprocess.Popen(argv, stdout=so, stderr=se)
        _, status, usage = os.wait4(p.pid, 0)
    if status != 0:
        raise RuntimeError(f"{' '.join(argv)}: {open(f'{out}/stderr.txt').read().strip()}")
    return json.load(open(f"{out}/stdout.json")), usage.ru_maxrss * 1024

stream_grid, stream_limit = ("256", "192M") if quick else ("1024", "1G")  # lavapipe holds 90 MiB before any slab
stream = {}
for limit in (None, stream_limit):
    path = f"{out}/stream-{'whole' if limit is None else 'streamed'}.ply"
    argv = [vkiso, "extract", "--object", "sphere", "--grid", stream_grid, "--device", device_under_test, "--json", "-q", "-o", path]
    if limit:
        argv += ["--memory-limit", limit]
    r, peak = run_measured(argv)
    stream[limit] = (r, path, peak)
(w, wpath, _), (st, spath, speak) = stream[None], stream[stream_limit]
limit_bytes = int(stream_limit[:-1]) << (30 if stream_limit.endswith("G") else 20)
same = open(wpath, "rb").read() == open(spath, "rb").read()
within = speak <= limit_bytes + (4 << 20)
ok = same and within
print(f"{'ok  ' if ok else 'FAIL'} streamed sphere {stream_grid}^3 under --memory-limit {stream_limit} on {st['device']}: "
      f"{st['seconds']:.3f} s against {w['seconds']:.3f} s whole, peak {speak / 2**20:.0f} MiB, "
      f"{'the same bytes' if same else 'bytes differ'}")
rows.append({"streamed": stream_grid, "limit": stream_limit, "device": st["device"], "seconds": st["seconds"],
             "whole_seconds": w["seconds"], "peak_bytes": speak, "same_bytes": same})
if not ok:
    failures.append("streamed")
for path in (wpath, spath):
    os.unlink(path)

# A new iso-value on a volume kept on the device, beside a cold extraction
# (issue 31's target: at most a third of cold on the device).
sweep_grid = "128" if quick else "256"  # the target's grid
r = subprocess.run([vkiso, "bench", "--iso-sweep", "8", "--radius", "25", "--grid", sweep_grid, "--devices",
                    f"{device_under_test},cpu", "--methods", "mc,mt5,mt6,ccl", "--json"], capture_output=True, text=True)
if r.returncode != 0:
    raise RuntimeError(f"bench --iso-sweep: {r.stderr.strip()}")
for row in json.loads(r.stdout)["iso_sweep"]:
    rows.append(dict(row, sweep_grid=sweep_grid))
    print(f"time iso-sweep {sweep_grid}^3 r=25 {row['device']} {row['method']}: cold {row['cold_seconds']:.4f} s, "
          f"new iso {row['seconds_per_iso']:.4f} s ({row['ratio_to_cold']:.2f} of cold)")

json.dump({"rows": rows, "failures": failures}, open(f"{out}/gpu-check.json", "w"), indent=1)
print(f"{len(failures)} topology failures" if failures else "every topology check passed")
sys.exit(1 if failures else 0)
EOF
echo "gpu-check took $(( $(date +%s) - start )) s"
