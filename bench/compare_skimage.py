#!/usr/bin/python3
"""vkiso.marching_cubes beside skimage.measure.marching_cubes on the same
array and level: triangle and vertex counts, area, whether the mesh is
closed, and time. Prints a Markdown table (or JSON with --json) and the
machine it ran on.

    PYTHONPATH=build/python /usr/bin/python3 bench/compare_skimage.py
    /usr/bin/python3 bench/compare_skimage.py --fields ch2 --devices cpu,lavapipe --repeats 5

Fields: ch2 (Debian's mricron-data Colin27 T1 MRI, 181 x 217 x 181 u8, at
49.5 as in bench/compare_vtk.py) and sphere (a 128^3 float32 signed distance,
r = 50, at 0).

Every mesh is measured the same way, on the returned (verts, faces):
area by skimage.measure.mesh_surface_area; "holes" counts the edges in one
triangle that do not lie on a face of the grid's box (where a surface leaving
the grid is rightly open), "non-manifold" the edges in three or more; a mesh
is closed where both are 0. Time: the best of --repeats calls, each the
whole function call, array in, arrays out ("vkiso.extract" rows: the Mesh
alone, without scikit-image's values and axis order; for vkiso on a Vulkan device,
the context is made anew in each call: that is vkiso.marching_cubes; the
"Extractor" rows keep one and the volume resident, the case of many levels).
"""

import argparse
import json
import os
import platform
import sys
import time

import numpy as np
import skimage
import skimage.measure

import vkiso

import load_average

CH2 = "/usr/share/mricron/templates/ch2.nii.gz"


def field(name):
    if name == "ch2":
        a, spacing, _, _ = vkiso.read_volume(CH2)
        return a, 49.5, tuple(spacing[::-1])
    n, r = 128, 50.0
    x = np.arange(n, dtype=np.float64) - (n - 1) / 2 - 0.25
    zz, yy, xx = np.meshgrid(x, x, x, indexing="ij")
    return (np.sqrt(xx * xx + yy * yy + zz * zz) - r).astype(np.float32), 0.0, (1.0, 1.0, 1.0)


def shape_of(verts, faces, hi):
    """(holes, non-manifold edges) as the module docstring defines them."""
    f = faces.astype(np.int64)
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    e = e[e[:, 0] != e[:, 1]]
    n = len(verts)
    keys, counts = np.unique(e[:, 0] * n + e[:, 1], return_counts=True)
    open_keys = keys[counts == 1]
    a, b = verts[open_keys // n], verts[open_keys % n]
    on_box = (((a == 0) & (b == 0)) | ((a == hi) & (b == hi))).any(axis=1)
    return int((~on_box).sum()), int((counts > 2).sum())


def best_of(repeats, fn):
    best, out = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fields", default="ch2,sphere")
    p.add_argument("--methods", default="mc,mc33,ccl", help="vkiso's methods to run (mc33 beside lewiner, mc beside lorensen)")
    p.add_argument("--devices", default="cpu", help="vkiso devices, e.g. cpu,lavapipe")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    load_before = load_average.now()

    rows = []
    for name in args.fields.split(","):
        a, level, spacing = field(name)
        hi = ((np.asarray(a.shape) - 1) * np.asarray(spacing)).astype(np.float32)
        runs = [(f"skimage {m}", lambda m=m: skimage.measure.marching_cubes(a, level, spacing=spacing, method=m))
                for m in ("lewiner", "lorensen")]
        for device in args.devices.split(","):
            for method in args.methods.split(","):
                runs.append((f"vkiso {method} {device}", lambda method=method, device=device:
                             vkiso.marching_cubes(a, level, spacing=spacing, method=method, device=device)))
            # The mesh alone (vkiso.extract: no values, no axis flips).
            runs.append((f"vkiso.extract mc {device}", lambda device=device:
                         vkiso.extract(a, level, spacing=spacing[::-1], device=device)))
            if device not in ("cpu", "reference"):
                ex = vkiso.Extractor(device)
                vol = ex.upload(a, spacing=spacing[::-1])
                for method in args.methods.split(","):
                    ex.prepare(method, a.dtype)  # pipelines built before the timing
                    runs.append((f"vkiso Extractor {method} {device} (resident)",
                                 lambda method=method, vol=vol: vol.extract(level, method)))
        for label, fn in runs:
            seconds, out = best_of(args.repeats, fn)
            if isinstance(out, vkiso.Mesh):
                verts, faces = out.positions[:, ::-1], out.triangles
            else:
                verts, faces = out[0], out[1]
            holes, nonmanifold = shape_of(np.asarray(verts, np.float32), faces, hi)
            rows.append({"field": name, "shape": list(a.shape), "dtype": str(a.dtype), "level": level, "run": label,
                         "triangles": int(len(faces)), "vertices": int(len(verts)),
                         "area": float(skimage.measure.mesh_surface_area(verts, faces)),
                         "holes": holes, "nonmanifold": nonmanifold, "closed": holes == 0 and nonmanifold == 0,
                         "seconds": seconds})
            del out
    machine = {"python": sys.version.split()[0], "numpy": np.__version__, "skimage": skimage.__version__,
               "cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
               "vkiso_devices": [d["name"] for d in vkiso.devices()]}
    load, load_line = load_average.report(load_before, load_average.now())
    if args.json:
        print(json.dumps({"machine": machine, "rows": rows, "load_average": load}, indent=1))
        return
    print(f"Python {machine['python']}, numpy {machine['numpy']}, scikit-image {machine['skimage']}, "
          f"{machine['cores']} cores; best of {args.repeats}\n")
    print("| field | run | triangles | vertices | area | closed (holes, non-manifold edges) | seconds |")
    print("|---|---|---:|---:|---:|---|---:|")
    for r in rows:
        base = next(x for x in rows if x["field"] == r["field"] and x["run"] == "skimage lewiner")
        rel = 100 * (r["area"] / base["area"] - 1)
        closed = "yes" if r["closed"] else f"no ({r['holes']}, {r['nonmanifold']})"
        print(f"| {r['field']} | {r['run']} | {r['triangles']:,} | {r['vertices']:,} | {r['area']:,.1f} "
              f"({rel:+.2f} %) | {closed} | {r['seconds']:.3f} |")
    print("\n" + load_line)


if __name__ == "__main__":
    main()
