#!/usr/bin/python3
"""vkiso beside VTK's Flying Edges, in one run, on the very same arrays.

Each field is written once as a raw little-endian file in a temp dir; VTK
(vtkFlyingEdges3D, in a child process of this script) and the vkiso CLI
(`vkiso extract RAW --raw-dims ... --json`) both read that file. Prints a
Markdown table (or JSON with --json) with the times, rates, triangle counts
and peak resident memory of each run, and the machine it ran on.

Run with Debian's python3 and python3-vtk9 + python3-numpy:

    /usr/bin/python3 bench/compare_vtk.py                 # the full benchmark
    /usr/bin/python3 bench/compare_vtk.py --quick --fields sphere --methods mc --devices cpu

With --memory, no VTK: `vkiso extract ... -o MESH.ply` end to end on ch2
and the 256^3 sphere, on each of --devices, against the memory target (peak
RSS at most the input in its own sample type plus the mesh, plus 10 %, plus
a fixed few MiB, on cpu; twice that on lavapipe), with each phase's wall time
from --json's phase_seconds:

    /usr/bin/python3 bench/compare_vtk.py --memory --devices cpu,lavapipe

With --labels, label maps (issue 28): AAL's 116 labels (mricron-data) through
vtkDiscreteFlyingEdges3D (one SetValue per label) and through `vkiso extract
--labels all` and vkiso.extract_labels, with each label's triangle count:

    /usr/bin/python3 bench/compare_vtk.py --labels

With --post, issue 30's target: ch2's mc surface at 49.5 with the largest
component kept, 20 windowed-sinc iterations and decimation to 10 %, by
`vkiso extract` whole (reading and writing included, one fresh process) and
by VTK's vtkNIFTIImageReader, vtkFlyingEdges3D, vtkPolyDataConnectivityFilter,
vtkWindowedSincPolyDataFilter, vtkQuadricDecimation and vtkPLYWriter in a
row; then each tool's Hausdorff distance (`vkiso compare`) from its own
undecimated smoothed mesh to its decimated one:

    /usr/bin/python3 bench/compare_vtk.py --post

Timing, like for like: "time" is the best of --repeats extractions in one
process after a first one, on both sides (VTK: Update() on all cores, through
vtkSMPTools; vkiso: `vkiso bench FILE`). "First run" is the first extraction
of a fresh process (VTK: its first Update(); vkiso: the "seconds" of
`vkiso extract --json`, the best of --repeats processes), in memory the
process has never touched: on a virtual machine each fresh page costs a
hypervisor's fault, so first runs are slower on both sides. Neither covers
reading the file or making the Vulkan context and pipelines (vkiso reports
those apart as "setup_seconds"; the notes give them, on an 8^3 grid).
"""

import argparse
import gzip
import json
import os
import platform
import re
import shlex
import signal
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

import load_average

ALL_FIELDS = ["sphere", "ch2", "smooth", "random"]
ALL_METHODS = ["mc", "mt5", "mt6", "ccl"]
CH2 = "/usr/share/mricron/templates/ch2.nii.gz"


# ---------------------------------------------------------------- the fields

def sphere_field(n, r=25.0):
    """vkiso's `--object sphere` on an n^3 grid, sample for sample: the signed
    distance |p - c| - r in double, c = ((n-1)/2, ...) in index space, stored
    as f32 (src/objects/objects.cpp: sample_object, Object::field)."""
    c = 0.5 * float(n - 1)
    x = np.arange(n, dtype=np.float64) - c
    out = np.empty((n, n, n), dtype=np.float32)
    yy = (x * x)[:, None]          # y^2 over (j, 1)
    xx = (x * x)[None, :]          # x^2 over (1, i)
    for k in range(n):
        # glm::length: sqrt((x*x + y*y) + z*z), the same order, no FMA.
        out[k] = (np.sqrt((xx + yy) + x[k] * x[k]) - r).astype(np.float32)
    return out


def smooth_field(n, periods=4.0):
    """A gyroid, sin x cos y + sin y cos z + sin z cos x, with `periods`
    periods across the grid and a phase that keeps samples off exact zeros."""
    t = np.arange(n, dtype=np.float64) * (2.0 * np.pi * periods / (n - 1)) + 0.37
    s, c = np.sin(t), np.cos(t)
    out = np.empty((n, n, n), dtype=np.float32)
    sx_cy = s[None, :] * c[:, None]      # sin x cos y over (j, i)
    cx = c[None, :]
    sy = s[:, None]
    for k in range(n):
        out[k] = (sx_cy + sy * c[k] + s[k] * cx).astype(np.float32)
    return out


def random_field(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.0, 1.0, size=(n, n, n)).astype(np.float32)


def read_nifti1(path):
    """A NIfTI-1 (.nii / .nii.gz) volume as a (nz, ny, nx) array, raw stored
    values (no scl_slope / scl_inter: ch2 has slope 1, inter 0)."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        data = f.read()
    if struct.unpack("<i", data[:4])[0] == 348:
        e = "<"
    elif struct.unpack(">i", data[:4])[0] == 348:
        e = ">"
    else:
        raise ValueError(f"{path}: not a NIfTI-1 file")
    dim = struct.unpack(e + "8h", data[40:56])
    datatype, _bitpix = struct.unpack(e + "hh", data[70:74])
    vox_offset = int(struct.unpack(e + "f", data[108:112])[0])
    types = {2: "u1", 4: "i2", 8: "i4", 16: "f4", 64: "f8", 256: "i1", 512: "u2", 768: "u4"}
    if dim[0] < 3 or any(d != 1 for d in dim[4:dim[0] + 1]):
        raise ValueError(f"{path}: not a 3-D volume (dim {dim})")
    nx, ny, nz = dim[1:4]
    dt = np.dtype(e + types[datatype])
    a = np.frombuffer(data, dtype=dt, count=nx * ny * nz, offset=vox_offset)
    return a.reshape(nz, ny, nx).astype(dt.newbyteorder("<"))


def make_fields(names, quick, seed):
    """(name, label, array (nz,ny,nx), iso, raw-type) for each field asked for."""
    n_sphere, n_smooth, n_random = (128, 256, 128) if quick else (256, 512, 256)
    for name in names:
        if name == "sphere":
            yield name, f"sphere {n_sphere}^3", lambda: sphere_field(n_sphere), 0.0, "f32", n_sphere
        elif name == "ch2":
            yield name, "ch2 MRI 181x217x181", lambda: read_nifti1(CH2), 49.5, "u8", None
        elif name == "smooth":
            yield name, f"gyroid {n_smooth}^3", lambda: smooth_field(n_smooth), 0.0, "f32", None
        elif name == "random":
            yield name, f"random {n_random}^3", lambda: random_field(n_random, seed), 0.0, "f32", None
        else:
            raise SystemExit(f"compare_vtk: unknown field '{name}'; expected {', '.join(ALL_FIELDS)}")


# ------------------------------------------------------- running a child

def run_child(argv, timeout):
    """Runs argv; returns (rc or None on timeout, stdout, stderr, peak RSS in
    bytes, wall seconds, largest file-backed RSS seen in bytes). The peak is
    the child's own ru_maxrss (os.wait4); the file-backed part (RssFile: the
    code of the shared libraries it maps, LLVM's on lavapipe) is sampled from
    /proc every 10 ms."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.monotonic()
        p = subprocess.Popen(argv, stdout=out, stderr=err, start_new_session=True)
        deadline = start + timeout
        rc, rusage, timed_out = None, None, False
        file_rss = 0
        try:
            while True:
                file_rss = max(file_rss, rss_file_bytes(p.pid))
                pid, status, rusage = os.wait4(p.pid, os.WNOHANG)
                if pid == p.pid:
                    rc = os.waitstatus_to_exitcode(status)
                    break
                if time.monotonic() > deadline:
                    timed_out = True
                    os.killpg(p.pid, signal.SIGKILL)
                    _, status, rusage = os.wait4(p.pid, 0)
                    break
                time.sleep(0.01)
        except BaseException:  # interrupted or terminated: take the child along
            os.killpg(p.pid, signal.SIGKILL)
            os.wait4(p.pid, 0)
            p.returncode = -9
            raise
        p.returncode = rc if rc is not None else -9  # reaped here; keep Popen quiet
        wall = time.monotonic() - start
        out.seek(0)
        err.seek(0)
        return (None if timed_out else rc, out.read().decode(errors="replace"),
                err.read().decode(errors="replace"), rusage.ru_maxrss * 1024, wall, file_rss)


def rss_file_bytes(pid):
    """The RssFile of /proc/PID/status in bytes; 0 where it cannot be read."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("RssFile:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    return 0


# ------------------------------------------------- end to end, memory (--memory)

NIFTI_SAMPLE_BYTES = {2: 1, 4: 2, 8: 4, 16: 4, 64: 8, 256: 1, 512: 2, 768: 4}


def nifti_samples(path):
    """(sample count, bytes per stored sample) from a NIfTI-1 header."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        head = f.read(348)
    e = "<" if struct.unpack("<i", head[:4])[0] == 348 else ">"
    dim = struct.unpack(e + "8h", head[40:56])
    datatype = struct.unpack(e + "h", head[70:72])[0]
    return dim[1] * dim[2] * dim[3], NIFTI_SAMPLE_BYTES[datatype]


def memory_cases(quick):
    """(label, extract arguments, sample count, bytes per sample in its own type)."""
    n = 128 if quick else 256
    if os.path.isfile(CH2):
        count, size = nifti_samples(CH2)
        yield "ch2 MRI (u8)", [CH2, "--iso", "49.5"], count, size
    yield f"sphere {n}^3 (f32)", ["--object", "sphere", "--grid", str(n)], n ** 3, 4


def memory_report(opts, devices, log):
    """Peak RSS of `vkiso extract ... -o MESH.ply` against the target, per case
    and device. The mesh is held as float x, y, z and nx, ny, nz per vertex
    and three uint32 per triangle."""
    fixed = opts.memory_fixed_mib * 2**20
    rows = []
    with tempfile.TemporaryDirectory(prefix="compare_vtk.", dir=opts.tmpdir) as tmp:
        for label, args, count, size in memory_cases(opts.quick):
            for device in devices:
                log(f"compare_vtk: --memory: {label} on {device}")
                argv = [opts.vkiso, "extract", *args, "--device", device, "--json", "-q",
                        "-o", os.path.join(tmp, "mesh.ply")]
                r = run_vkiso_argv(opts, argv, opts.repeats)
                row = {"case": label, "device": device, "argv": argv, "status": r["status"],
                       "input_bytes": count * size, "input_float_bytes": count * 4, "rss_bytes": r["rss_bytes"],
                       "file_rss_bytes": r["file_rss_bytes"]}
                if r["status"] == "ok":
                    mesh = 24 * r["vertices"] + 12 * r["triangles"]
                    factor = 1 if device in ("cpu", "reference") else 2
                    row.update(mesh_bytes=mesh, triangles=r["triangles"], seconds=r["seconds"],
                               phase_seconds=r.get("phase_seconds", {}),
                               target_bytes=factor * (1.1 * (count * size + mesh) + fixed),
                               target_float_bytes=factor * (1.1 * (count * 4 + mesh) + fixed))
                else:
                    row["error"] = r.get("error", r["status"])
                rows.append(row)
    return {"command": " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]),
            "machine": machine_info(opts), "repeats": opts.repeats, "fixed_mib": opts.memory_fixed_mib,
            "rows": rows}


def memory_markdown(result):
    mib = lambda b: f"{b / 2**20:.1f}"
    m = result["machine"]
    lines = [f"Machine: {m.get('cpu', '?')}, {m.get('usable_cpus', '?')} usable CPUs; "
             f"best of {result['repeats']} (time), largest peak RSS.", "",
             "| case | device | input, own type (MiB) | mesh (MiB) | peak RSS (MiB) | target (MiB) "
             "| RSS / target | of it, shared libraries' code (MiB) | the rest / target "
             "| setup / read / extract / measure / write / total (s) | extraction's seconds |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        if r["status"] != "ok":
            lines.append(f"| {r['case']} | {r['device']} | {mib(r['input_bytes'])} | | | | {r['status']} | | | | |")
            continue
        p = r["phase_seconds"]
        phases = " / ".join(f"{p[k]:.3f}" for k in ("setup", "read", "extract", "measure", "write", "total") if k in p)
        lines.append(f"| {r['case']} | {r['device']} | {mib(r['input_bytes'])} | {mib(r['mesh_bytes'])} "
                     f"| {mib(r['rss_bytes'])} | {mib(r['target_bytes'])} "
                     f"| {r['rss_bytes'] / r['target_bytes']:.2f} | {mib(r['file_rss_bytes'])} "
                     f"| {(r['rss_bytes'] - r['file_rss_bytes']) / r['target_bytes']:.2f} "
                     f"| {phases} | {r['seconds']:.3f} |")
    lines += ["", f"Target: 1.1 x (input in its own sample type + mesh) + {result['fixed_mib']} MiB on cpu, "
              "twice that on a Vulkan device; RSS / target at most 1 meets it. The mesh counts 24 bytes a vertex "
              "and 12 a triangle. The shared libraries' code is the largest file-backed resident set (RssFile) seen, "
              "sampled every 10 ms: pages of the libraries the process maps (on lavapipe, mostly LLVM's), which "
              "the kernel counts in the peak and shares between processes; the rest is what the process itself "
              "allocated. Measure and write run at once, so their times overlap."]
    return "\n".join(lines)


# ------------------------------------------------------------ the VTK side

def vtk_worker(args):
    """In a child process: one field through vtkFlyingEdges3D; prints JSON."""
    import vtk
    from vtk.util import numpy_support

    nx, ny, nz = args.dims
    dtype = {"f32": "<f4", "u8": "u1"}[args.type]
    a = np.fromfile(args.raw, dtype=dtype).reshape(nz, ny, nx)
    backend_ok = True
    if args.smp_backend:
        backend_ok = bool(vtk.vtkSMPTools.SetBackend(args.smp_backend))
    vtk.vtkSMPTools.Initialize(args.threads)
    scalars = numpy_support.numpy_to_vtk(a.ravel(), deep=False)  # x fastest, no copy
    scalars.SetName("f")
    image = vtk.vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(1.0, 1.0, 1.0)
    image.SetOrigin(0.0, 0.0, 0.0)
    image.GetPointData().SetScalars(scalars)
    fe = vtk.vtkFlyingEdges3D()
    fe.SetInputData(image)
    fe.ComputeNormalsOn()
    fe.ComputeGradientsOff()
    fe.ComputeScalarsOff()
    fe.SetValue(0, args.iso)
    times, first = [], None
    for i in range(args.repeats + 1):  # the first is the warm-up
        fe.Modified()
        t0 = time.perf_counter()
        fe.Update()
        t1 = time.perf_counter()
        if i > 0:
            times.append(t1 - t0)
        else:
            first = t1 - t0
    out = fe.GetOutput()
    print(json.dumps({
        "seconds": min(times), "times": times, "first_seconds": first,
        "triangles": out.GetNumberOfCells(), "vertices": out.GetNumberOfPoints(),
        "vtk_version": vtk.vtkVersion.GetVTKVersion(),
        "smp_backend": vtk.vtkSMPTools.GetBackend(), "smp_backend_set": backend_ok,
        "threads": vtk.vtkSMPTools.GetEstimatedNumberOfThreads(),
    }))


def run_vtk(opts, raw, dims, iso, rtype):
    argv = [sys.executable, os.path.abspath(__file__), "--vtk-worker", raw,
            "--dims", *map(str, dims), "--type", rtype, "--iso", repr(iso),
            "--repeats", str(opts.repeats), "--threads", str(opts.threads),
            "--smp-backend", opts.vtk_smp]
    rc, out, err, rss, wall, _ = run_child(argv, opts.timeout)
    row = {"tool": "vtk", "device": f"FlyingEdges3D ({opts.threads} threads)", "method": "flying edges",
           "rss_bytes": rss, "wall_seconds": wall}
    if rc is None:
        row["status"] = "timeout"
    elif rc != 0:
        row["status"] = "error"
        row["error"] = err.strip()[-500:]
    else:
        j = json.loads(out.strip().splitlines()[-1])
        row.update(status="ok", seconds=j["seconds"], times=j["times"], first_seconds=j["first_seconds"],
                   triangles=j["triangles"],
                   vertices=j["vertices"], vtk_version=j["vtk_version"], smp_backend=j["smp_backend"],
                   smp_backend_set=j["smp_backend_set"], smp_threads=j["threads"])
        row["device"] = f"FlyingEdges3D ({j['smp_backend']}, {opts.threads} threads)"
    return row


# ------------------------------------------------- label maps (issue 28)

AAL = "/usr/share/mricron/templates/aal.nii.gz"


def vtk_labels_worker(args):
    """In a child process: every label of a u8 label map through
    vtkDiscreteFlyingEdges3D (one SetValue per label); prints JSON with the
    best time after a warm-up and each label's triangle count."""
    import vtk
    from vtk.util import numpy_support

    nx, ny, nz = args.dims
    a = np.fromfile(args.raw, dtype="u1").reshape(nz, ny, nx)
    if args.smp_backend:
        vtk.vtkSMPTools.SetBackend(args.smp_backend)
    vtk.vtkSMPTools.Initialize(args.threads)
    image = vtk.vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(a.ravel(), deep=False))
    labels = [int(x) for x in np.unique(a) if x != 0]
    fe = vtk.vtkDiscreteFlyingEdges3D()
    fe.SetInputData(image)
    fe.ComputeNormalsOn()  # vkiso's label meshes have normals too
    fe.ComputeGradientsOff()
    fe.ComputeScalarsOn()  # the label of each point, to count per label
    for i, label in enumerate(labels):
        fe.SetValue(i, label)
    times = []
    for i in range(args.repeats + 1):  # the first is the warm-up
        fe.Modified()
        t0 = time.perf_counter()
        fe.Update()
        times.append(time.perf_counter() - t0)
    out = fe.GetOutput()
    scalars = numpy_support.vtk_to_numpy(out.GetPointData().GetScalars())
    polys = numpy_support.vtk_to_numpy(out.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    per = np.bincount(scalars[polys[:, 0]].astype(np.int64), minlength=256)
    print(json.dumps({"seconds": min(times[1:]), "first_seconds": times[0], "triangles": int(out.GetNumberOfCells()),
                      "per_label": {str(label): int(per[label]) for label in labels},
                      "threads": vtk.vtkSMPTools.GetEstimatedNumberOfThreads(),
                      "smp_backend": vtk.vtkSMPTools.GetBackend()}))


def labels_report(opts, log):
    """AAL's 116 labels, all in one call: VTK's discrete Flying Edges beside
    `vkiso extract --labels all` (fresh processes) and the Python module's
    vkiso.extract_labels (in one process, best after a warm-up, like VTK's
    Update()), on the same array; per-label triangle counts compared."""
    if not os.path.exists(AAL):
        raise SystemExit(f"compare_vtk: --labels needs {AAL} (Debian package mricron-data)")
    a = read_nifti1(AAL)
    nz, ny, nx = a.shape
    lines = [f"AAL label map {nx}x{ny}x{nz} u8, {len(np.unique(a)) - 1} labels, {opts.threads} threads", ""]
    with tempfile.TemporaryDirectory(prefix="compare_vtk.", dir=opts.tmpdir) as tmp:
        raw = os.path.join(tmp, "aal.raw")
        a.astype("u1").tofile(raw)
        log("compare_vtk: labels: VTK")
        argv = [sys.executable, os.path.abspath(__file__), "--vtk-labels-worker", raw, "--dims", str(nx), str(ny),
                str(nz), "--repeats", str(opts.repeats), "--threads", str(opts.threads),
                "--smp-backend", opts.vtk_smp]
        rc, out, err, rss, _, _ = run_child(argv, opts.timeout)
        if rc != 0:
            raise SystemExit(f"compare_vtk: VTK's label run failed: {err.strip()[-300:]}")
        v = json.loads(out.strip().splitlines()[-1])
        lines.append(f"| run | time | triangles | peak RSS |")
        lines.append(f"|---|---|---|---|")
        lines.append(f"| VTK vtkDiscreteFlyingEdges3D ({v['smp_backend']}, normals on), best of {opts.repeats} "
                     f"after a warm-up | {v['seconds'] * 1e3:.0f} ms (first {v['first_seconds'] * 1e3:.0f} ms) | "
                     f"{v['triangles']:,} | {rss / 2**20:.0f} MiB |")
        log("compare_vtk: labels: vkiso CLI")
        argv = [opts.vkiso, "extract", raw, "--raw-dims", f"{nx},{ny},{nz}", "--raw-type", "u8", "--labels", "all",
                "--device", "cpu", "--json", "-q"]
        best, rss_k, j = None, 0, None
        for _ in range(opts.repeats):
            rc, out, err, rss, _, _ = run_child(argv, opts.timeout)
            if rc != 0:
                raise SystemExit(f"compare_vtk: vkiso --labels failed: {err.strip()[-300:]}")
            j = json.loads(out.strip().splitlines()[-1])
            best = j["seconds"] if best is None else min(best, j["seconds"])
            rss_k = max(rss_k, rss)
        shared = {str(x["label"]): x["triangles"] for x in j["labels"]}
        lines.append(f"| vkiso extract --labels all --device cpu (fresh process, best of {opts.repeats}; "
                     f"normals on) | {best * 1e3:.0f} ms | {sum(shared.values()):,} | {rss_k / 2**20:.0f} MiB |")
        own = None
        try:
            sys.path.insert(0, os.path.join(os.path.dirname(opts.vkiso), "python"))
            import vkiso
            times = []
            for i in range(opts.repeats + 1):
                t0 = time.perf_counter()
                vkiso.extract_labels(a)
                times.append(time.perf_counter() - t0)
            lines.append(f"| vkiso.extract_labels (Python, best of {opts.repeats} after a warm-up) | "
                         f"{min(times[1:]) * 1e3:.0f} ms | | |")
            own = {str(k): m.triangle_count for k, m in vkiso.extract_labels(a, shared_faces=False).items()}
        except ImportError as e:
            lines.append(f"(the Python module is not importable: {e}; no in-process row and no shared_faces=False counts)")
    lines.append("")
    want = v["per_label"]
    failed = False
    if own is not None:
        differ = {k: own[k] - want[k] for k in want if own.get(k) != want[k]}
        failed = bool(differ)
        lines.append(f"- shared_faces=False (every label its own case, VTK's rule): {len(want) - len(differ)} of "
                     f"{len(want)} labels have VTK's triangle count" + (f"; differ: {differ}" if differ else "."))
    differ = {k: shared[k] - want[k] for k in want if shared.get(k) != want[k]}
    lines.append(f"- shared faces (the default): {len(want) - len(differ)} of {len(want)} labels have VTK's count; "
                 f"the others differ by {differ} (faces cut so that two labels' surfaces coincide, docs/labels.md).")
    lines.append(f"- command: {' '.join(shlex.quote(x) for x in [sys.executable, *sys.argv])}")
    print("\n".join(lines))
    if failed:
        log("compare_vtk: FAILED: with shared_faces=False some labels' counts are not VTK's")
    return 1 if failed else 0


# ------------------------------------------- after extracting (issue 30)

def vtk_post_worker(args):
    """In a child process: ch2 through VTK's reader, Flying Edges,
    connectivity (largest region), windowed sinc (20 iterations, pass band
    0.1, Hamming: VTK 9.1's only window), quadric decimation (90 % off) and
    the PLY writer, each timed; then (untimed) the undecimated smoothed mesh
    written too, for the Hausdorff distance. Prints JSON."""
    import vtk

    if args.smp_backend:
        vtk.vtkSMPTools.SetBackend(args.smp_backend)
    vtk.vtkSMPTools.Initialize(args.threads)
    out_dir = args.raw  # a directory here
    stages = {}

    def timed(name, algo):
        t0 = time.perf_counter()
        algo.Update()
        stages[name] = time.perf_counter() - t0
        return algo

    start = time.perf_counter()
    reader = vtk.vtkNIFTIImageReader()
    reader.SetFileName(CH2)
    timed("read", reader)
    fe = vtk.vtkFlyingEdges3D()
    fe.SetInputConnection(reader.GetOutputPort())
    fe.ComputeNormalsOn()
    fe.ComputeGradientsOff()
    fe.ComputeScalarsOff()
    fe.SetValue(0, args.iso)
    timed("flying_edges", fe)
    conn = vtk.vtkPolyDataConnectivityFilter()
    conn.SetInputConnection(fe.GetOutputPort())
    conn.SetExtractionModeToLargestRegion()
    timed("connectivity", conn)
    clean = vtk.vtkCleanPolyData()  # drops the points the other regions used (connectivity keeps them)
    clean.SetInputConnection(conn.GetOutputPort())
    clean.PointMergingOff()
    timed("clean", clean)
    sinc = vtk.vtkWindowedSincPolyDataFilter()
    sinc.SetInputConnection(clean.GetOutputPort())
    sinc.SetNumberOfIterations(20)
    sinc.SetPassBand(0.1)
    sinc.BoundarySmoothingOn()
    sinc.FeatureEdgeSmoothingOff()
    sinc.NonManifoldSmoothingOn()
    sinc.NormalizeCoordinatesOn()
    timed("windowed_sinc", sinc)
    dec = vtk.vtkQuadricDecimation()
    dec.SetInputConnection(sinc.GetOutputPort())
    dec.SetTargetReduction(0.9)
    timed("quadric_decimation", dec)
    writer = vtk.vtkPLYWriter()
    writer.SetInputConnection(dec.GetOutputPort())
    writer.SetFileName(os.path.join(out_dir, "vtk_decimated.ply"))
    writer.SetFileTypeToBinary()
    t0 = time.perf_counter()
    writer.Write()
    stages["write"] = time.perf_counter() - t0
    total = time.perf_counter() - start
    w2 = vtk.vtkPLYWriter()
    w2.SetInputConnection(sinc.GetOutputPort())
    w2.SetFileName(os.path.join(out_dir, "vtk_smoothed.ply"))
    w2.SetFileTypeToBinary()
    w2.Write()
    print(json.dumps({"seconds": total, "stages": stages,
                      "triangles_extracted": fe.GetOutput().GetNumberOfCells(),
                      "triangles_largest": clean.GetOutput().GetNumberOfCells(),
                      "triangles": dec.GetOutput().GetNumberOfCells(),
                      "vtk_version": vtk.vtkVersion.GetVTKVersion(),
                      "smp_backend": vtk.vtkSMPTools.GetBackend(),
                      "threads": vtk.vtkSMPTools.GetEstimatedNumberOfThreads()}))


def post_report(opts, log):
    """Issue 30's target, one run of each: the times, the ratio and the
    Hausdorff distances at (nearly) equal triangle counts."""
    if not os.path.exists(CH2):
        raise SystemExit(f"compare_vtk: --post needs {CH2} (Debian package mricron-data)")
    steps = ["--largest", "--smooth-sinc", "20", "--decimate", "0.1"]
    lines = []
    with tempfile.TemporaryDirectory(prefix="compare_vtk.", dir=opts.tmpdir) as tmp:
        log("compare_vtk: post: VTK")
        argv = [sys.executable, os.path.abspath(__file__), "--vtk-post-worker", tmp, "--iso", "49.5",
                "--threads", str(opts.threads), "--smp-backend", opts.vtk_smp]
        rc, out, err, vrss, vwall, _ = run_child(argv, opts.timeout)
        if rc != 0:
            raise SystemExit(f"compare_vtk: VTK's post run failed: {err.strip()[-500:]}")
        v = json.loads(out.strip().splitlines()[-1])
        log("compare_vtk: post: vkiso")
        kdec = os.path.join(tmp, "vkiso_decimated.ply")
        kargv = [opts.vkiso, "extract", CH2, "--iso", "49.5", "--method", "mc", "--device", "cpu", *steps,
                 "-o", kdec, "--json", "-q"]
        rc, out, err, krss, kwall, _ = run_child(kargv, opts.timeout)
        if rc != 0:
            raise SystemExit(f"compare_vtk: vkiso's post run failed: {err.strip()[-500:]}")
        k = json.loads(out.strip().splitlines()[-1])
        ksmooth = os.path.join(tmp, "vkiso_smoothed.ply")
        rc, out, err, _, _, _ = run_child([opts.vkiso, "extract", CH2, "--iso", "49.5", "--method", "mc", "--device",
                                           "cpu", "--largest", "--smooth-sinc", "20", "-o", ksmooth, "--json", "-q"],
                                          opts.timeout)
        if rc != 0:
            raise SystemExit(f"compare_vtk: vkiso's smoothed run failed: {err.strip()[-500:]}")
        ks = json.loads(out.strip().splitlines()[-1])
        dist = {}
        for who, a, b in (("vtk", "vtk_smoothed.ply", "vtk_decimated.ply"), ("vkiso", "vkiso_smoothed.ply", "vkiso_decimated.ply")):
            log(f"compare_vtk: post: vkiso compare ({who})")
            rc, out, err, _, _, _ = run_child([opts.vkiso, "compare", os.path.join(tmp, a), os.path.join(tmp, b), "--json"],
                                              opts.timeout)
            if rc != 0:
                raise SystemExit(f"compare_vtk: vkiso compare ({who}) failed: {err.strip()[-500:]}")
            dist[who] = json.loads(out.strip().splitlines()[-1])
    kt = k["phase_seconds"]["total"]
    lines.append(f"ch2 MRI 181x217x181 at 49.5 (mc), largest component, 20 windowed-sinc iterations (pass band 0.1), "
                 f"decimated to 10 %; VTK {v['vtk_version']} ({v['smp_backend']}, {v['threads']} threads); "
                 f"vkiso --device cpu, {opts.threads} hardware threads")
    lines.append("")
    lines.append("| tool | whole run (s) | stages (s) | triangles extracted / largest / decimated | "
                 "Hausdorff to its undecimated mesh | mean | RMS | peak RSS (MiB) |")
    lines.append("|---|--:|---|---|--:|--:|--:|--:|")
    vs = ", ".join(f"{n} {t:.2f}" for n, t in v["stages"].items())
    dv, dk = dist["vtk"], dist["vkiso"]
    lines.append(f"| VTK: NIFTI reader, FlyingEdges3D, PolyDataConnectivity (largest), CleanPolyData, "
                 f"WindowedSinc, QuadricDecimation (0.9), PLY writer | {v['seconds']:.2f} | {vs} | "
                 f"{v['triangles_extracted']:,} / {v['triangles_largest']:,} / {v['triangles']:,} | "
                 f"{dv['hausdorff']:.4f} | {max(dv['forward']['mean'], dv['backward']['mean']):.4f} | "
                 f"{max(dv['forward']['rms'], dv['backward']['rms']):.4f} | {vrss / 2**20:.0f} |")
    p = k["phase_seconds"]
    ksx = f"read {p['read']:.2f}, extract {p['extract']:.2f}, post {p['post']:.2f}, write {p['write']:.2f}"
    lines.append(f"| vkiso extract {' '.join(steps)} -o head.ply (process wall {kwall:.2f} s) | {kt:.2f} | {ksx} | "
                 f"{k['post']['decimate']['triangles_before'] + 0:,} (largest) / {k['triangles']:,} | "
                 f"{dk['hausdorff']:.4f} | {max(dk['forward']['mean'], dk['backward']['mean']):.4f} | "
                 f"{max(dk['forward']['rms'], dk['backward']['rms']):.4f} | {krss / 2**20:.0f} |")
    lines.append("")
    lines.append(f"- ratio (VTK's whole run / vkiso's process wall time): {v['seconds'] / kwall:.1f}x "
                 f"(target: at least 5x)")
    lines.append(f"- vkiso's decimation error reached (meshoptimizer's, an RMS-like figure): "
                 f"{k['post']['decimate']['error']:.4f} mm")
    lines.append(f"- Hausdorff at {v['triangles']:,} (VTK) and {k['triangles']:,} (vkiso) triangles: VTK "
                 f"{dv['hausdorff']:.4f}, vkiso {dk['hausdorff']:.4f} (target: vkiso's no worse)")
    lines.append(f"- command: {' '.join(shlex.quote(x) for x in [sys.executable, *sys.argv])}")
    print("\n".join(lines))
    return 0


# ----------------------------------------------------------- the vkiso side

def vkiso_argv(opts, raw, dims, iso, rtype, device, method):
    return [opts.vkiso, "extract", raw, "--raw-dims", ",".join(map(str, dims)), "--raw-type", rtype,
            "--iso", repr(iso), "--method", method, "--device", device, "--json", "-q"]


def run_vkiso_argv(opts, argv, repeats):
    """Best of `repeats` processes; peak RSS is the largest of them."""
    row = {"status": "ok", "times": [], "rss_bytes": 0, "file_rss_bytes": 0, "wall_seconds": 0.0}
    for _ in range(repeats):
        rc, out, err, rss, wall, file_rss = run_child(argv, opts.timeout)
        if rss > row["rss_bytes"]:
            row["rss_bytes"], row["file_rss_bytes"] = rss, file_rss
        row["wall_seconds"] += wall
        if rc is None:
            row["status"] = "timeout"
            break
        if rc != 0:
            row["status"] = "error"
            row["error"] = err.strip()[-500:]
            break
        j = json.loads(out.strip().splitlines()[-1])
        row["times"].append(j["seconds"])
        row["setup_times"] = row.get("setup_times", []) + [j.get("setup_seconds", 0.0)]
        row["triangles"] = j["triangles"]
        if "phase_seconds" in j and ("phase_seconds" not in row or
                                     j["phase_seconds"]["total"] < row["phase_seconds"]["total"]):
            row["phase_seconds"] = j["phase_seconds"]
        row["vertices"] = j["vertices"]
        row["device_label"] = j["device"]
        if "device_fallback" in j:
            row["device_fallback"] = j["device_fallback"]
    if row["times"] and row["status"] == "ok":
        row["seconds"] = min(row["times"])
        row["setup_seconds"] = min(row["setup_times"])
    return row


def vkiso_bench_argv(opts, raw, dims, iso, rtype, device, method):
    return [opts.vkiso, "bench", raw, "--raw-dims", ",".join(map(str, dims)), "--raw-type", rtype,
            "--iso", repr(iso), "--devices", device, "--methods", method, "--repeat", str(opts.repeats + 1), "--json"]


def run_vkiso_bench(opts, argv):
    """`vkiso bench FILE`: --repeats + 1 extractions in one process, as VTK's
    Update() calls are timed (the first in fresh memory, like VTK's warm-up);
    (best seconds, or None, and the error)."""
    rc, out, err, _, _, _ = run_child(argv, opts.timeout * (opts.repeats + 1))
    if rc != 0:
        return None, ("timeout" if rc is None else err.strip()[-300:])
    rows = json.loads(out.strip().splitlines()[-1])["bench"]
    return rows[0]["seconds"], None


def vkiso_accepts_device(opts, device):
    rc, out, err, _, _, _ = run_child([opts.vkiso, "extract", "--object", "sphere", "--grid", "8",
                                    "--device", device, "--json", "-q"], 60)
    return rc == 0


def skipped(opts, field, device, method):
    for pat in opts.skip:
        parts = pat.split(":")
        if len(parts) != 3:
            raise SystemExit(f"compare_vtk: --skip '{pat}' is not FIELD:DEVICE:METHOD")
        if all(p in ("*", v) for p, v in zip(parts, (field, device, method))):
            return True
    return False


# ---------------------------------------------------------------- reporting

def machine_info(opts):
    info = {"nproc": os.cpu_count(), "usable_cpus": len(os.sched_getaffinity(0)),
            "python": sys.executable + " " + platform.python_version(), "numpy": np.__version__}
    try:
        with open("/proc/cpuinfo") as f:
            m = re.search(r"^model name\s*:\s*(.*)$", f.read(), re.M)
            info["cpu"] = m.group(1).strip() if m else "unknown"
    except OSError:
        info["cpu"] = "unknown"
    try:
        with open("/proc/meminfo") as f:
            m = re.search(r"^MemTotal:\s*(\d+) kB", f.read(), re.M)
            info["memory_gib"] = round(int(m.group(1)) / 2**20, 1)
    except (OSError, AttributeError):
        pass
    try:
        s = subprocess.run(["vulkaninfo", "--summary"], capture_output=True, text=True, timeout=30).stdout
        infos = sorted(set(re.findall(r"driverInfo\s*=\s*(.*)", s)))
        names = sorted(set(re.findall(r"deviceName\s*=\s*(.*)", s)))
        info["vulkan_devices"] = [n.strip() for n in names]
        mesa = [i.strip() for i in infos if "Mesa" in i]
        info["mesa"] = mesa[0] if mesa else (infos[0].strip() if infos else "unknown")
    except (OSError, subprocess.SubprocessError):
        info["mesa"] = "unknown (no vulkaninfo)"
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        info["vkiso_commit"] = subprocess.run(["git", "-C", repo, "rev-parse", "--short", "HEAD"],
                                              capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def fmt_time(row):
    if row["status"] == "timeout":
        return f"timeout (>{row.get('timeout', '?')} s)"
    if row["status"] == "skipped":
        return "skipped"
    if row["status"] != "ok":
        return "error"
    return f"{row['seconds'] * 1e3:.1f}"


def markdown(result):
    lines = []
    head = ["field", "tool / device", "method", "time (ms)", "Mcells/s", "Mtriangles/s", "triangles",
            "Δ triangles vs VTK", "peak RSS (MiB)", "ratio to VTK", "ratio to VTK on the field's type",
            "first run (ms)", "ratio, first runs"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "|".join(["---"] * 3 + ["--:"] * (len(head) - 3)) + "|")
    for f in result["fields"]:
        # The ratio is to VTK's fastest input (a VTK user converts a u8 scan
        # to f32 where Flying Edges runs faster on it); the own-type ratio beside.
        vtk_rows = [r for r in f["rows"] if r["tool"] == "vtk" and r["status"] == "ok"]
        own_row = next((r for r in f["rows"] if r["tool"] == "vtk"), None)
        vtk_row = min(vtk_rows, key=lambda r: r["seconds"]) if vtk_rows else own_row
        vtk_ok = vtk_row is not None and vtk_row["status"] == "ok"
        two_types = len(vtk_rows) > 1
        for r in f["rows"]:
            ok = r["status"] == "ok"
            cells = f["cells"]
            t = r.get("seconds")
            tool = r["device"] if r["tool"] == "vtk" else f"vkiso {r['device']}"
            delta = ""
            if ok and vtk_ok and r["tool"] != "vtk":
                d = (r["triangles"] - vtk_row["triangles"]) / vtk_row["triangles"] * 100.0
                delta = f"{d:+.2f}%"
            ratio = own_ratio = first_ratio = ""
            first = r.get("first_seconds") if ok else None
            if ok and vtk_ok and r["tool"] != "vtk":
                ratio = f"{vtk_row['seconds'] / t:.2f}"
                if two_types and own_row["status"] == "ok":
                    own_ratio = f"{own_row['seconds'] / t:.2f}"
                if first and vtk_row.get("first_seconds"):
                    first_ratio = f"{vtk_row['first_seconds'] / first:.2f}"
            elif r["tool"] == "vtk" and ok:
                ratio = f"{vtk_row['seconds'] / t:.2f}"
                first_ratio = "1" if r is vtk_row else ""
            lines.append("| " + " | ".join([
                f["label"], tool, r["method"], fmt_time(r),
                f"{cells / t / 1e6:.1f}" if ok else "",
                f"{r['triangles'] / t / 1e6:.2f}" if ok else "",
                f"{r['triangles']:,}" if ok else "",
                delta,
                f"{r['rss_bytes'] / 2**20:.0f}" if r.get("rss_bytes") else "",
                ratio, own_ratio,
                f"{first * 1e3:.1f}" if first else "",
                first_ratio]) + " |")
    m = result["machine"]
    lines.append("")
    lines.append("Command: `" + result["command"] + "`")
    lines.append("")
    lines.append(f"Machine: {m['nproc']} CPUs ({m['usable_cpus']} usable), {m['cpu']}, "
                 f"{m.get('memory_gib', '?')} GiB; Vulkan: {', '.join(m.get('vulkan_devices', [])) or 'none'}, "
                 f"{m['mesa']}; VTK {result.get('vtk_version', '?')} "
                 f"(vtkSMPTools {result.get('vtk_smp_backend', '?')}, {result['threads']} threads); "
                 f"vkiso {m.get('vkiso_commit', '?')}; {m['python']}, numpy {m['numpy']}.")
    lines.append("")
    lines.append(f"Time: the best of {result['repeats']} extractions in one process after a first one, on both "
                 "sides (VTK: Update(); vkiso: `vkiso bench FILE`, pipelines built first), file reading excluded. "
                 "First run: the first extraction of a fresh process, in memory the process has never touched "
                 "(VTK: its first Update(); vkiso: the `seconds` of `vkiso extract --json`, best of "
                 f"{result['repeats']} processes), which on a virtual machine pays for every fresh page. "
                 "Mcells/s = (nx-1)(ny-1)(nz-1) / time. Ratio = VTK time / vkiso time (>1: vkiso faster), to VTK "
                 "on its fastest input: for a u8 field VTK also runs on the same samples as f32, and the ratio "
                 "to the field's own type is beside. "
                 "Peak RSS: the process's ru_maxrss (VTK: the Python child holding the array).")
    for note in result["notes"]:
        lines.append("")
        lines.append("- " + note)
    return "\n".join(lines)


# --------------------------------------------------------------------- main

def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--vkiso", default="./build/vkiso", help="the vkiso CLI (default ./build/vkiso)")
    p.add_argument("--fields", default=",".join(ALL_FIELDS), help="comma list of " + ", ".join(ALL_FIELDS))
    p.add_argument("--devices", default="cpu,lavapipe",
                   help="vkiso devices, comma list (default cpu,lavapipe); 'reference' is added when "
                        "vkiso accepts --device reference")
    p.add_argument("--methods", default=",".join(ALL_METHODS), help="vkiso methods (default mc,mt5,mt6,ccl)")
    p.add_argument("--quick", action="store_true", help="small grids: 128^3 sphere, 256^3 smooth, 128^3 random")
    p.add_argument("--repeats", type=int, default=3, help="best of N, for VTK and vkiso (default 3)")
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per run before it is killed (default 300)")
    p.add_argument("--threads", type=int, default=len(os.sched_getaffinity(0)),
                   help="VTK's vtkSMPTools threads (default: all usable CPUs)")
    p.add_argument("--vtk-smp", default="", help="vtkSMPTools backend (default '': VTK's own, TBB in Debian's VTK; "
                   "STDThread is 1.6x slower on the sphere)")
    p.add_argument("--seed", type=int, default=1, help="the random field's numpy default_rng seed (default 1)")
    p.add_argument("--skip", action="append", default=[], metavar="FIELD:DEVICE:METHOD",
                   help="skip vkiso runs that match ('*' matches any), e.g. smooth:lavapipe:ccl; repeatable")
    p.add_argument("--tmpdir", default=None, help="where the raw files go (default: the system's temp dir)")
    p.add_argument("--json", metavar="FILE", help="also write the results as JSON to FILE ('-': stdout, no table)")
    p.add_argument("--check-mc-agreement", type=float, metavar="PERCENT",
                   help="exit 1 unless vkiso mc's triangle count is within PERCENT of VTK's on every field")
    # The VTK child (internal).
    p.add_argument("--memory", action="store_true",
                   help="no VTK: peak RSS of vkiso extract end to end (ch2, sphere 256^3) against the memory target")
    p.add_argument("--memory-fixed-mib", type=float, default=8.0,
                   help="--memory: the target's fixed part, in MiB (default 8)")
    p.add_argument("--labels", action="store_true",
                   help="label maps (issue 28): AAL's 116 labels, VTK's vtkDiscreteFlyingEdges3D beside "
                        "vkiso extract --labels all, per-label triangle counts compared")
    p.add_argument("--post", action="store_true",
                   help="issue 30: ch2's largest component, smoothed and decimated, vkiso extract beside VTK's filters")
    p.add_argument("--vtk-post-worker", metavar="DIR", help=argparse.SUPPRESS)
    p.add_argument("--vtk-labels-worker", metavar="RAW", help=argparse.SUPPRESS)
    p.add_argument("--vtk-worker", metavar="RAW", help=argparse.SUPPRESS)
    p.add_argument("--dims", type=int, nargs=3, help=argparse.SUPPRESS)
    p.add_argument("--type", help=argparse.SUPPRESS)
    p.add_argument("--iso", type=float, help=argparse.SUPPRESS)
    p.add_argument("--smp-backend", help=argparse.SUPPRESS)
    return p.parse_args(argv)


def main(argv):
    opts = parse_args(argv)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # so run_child kills its child
    if opts.vtk_worker:
        vtk_worker(argparse.Namespace(raw=opts.vtk_worker, dims=opts.dims, type=opts.type, iso=opts.iso,
                                      repeats=opts.repeats, threads=opts.threads, smp_backend=opts.smp_backend))
        return 0
    if opts.vtk_labels_worker:
        vtk_labels_worker(argparse.Namespace(raw=opts.vtk_labels_worker, dims=opts.dims, repeats=opts.repeats,
                                             threads=opts.threads, smp_backend=opts.smp_backend))
        return 0
    if opts.vtk_post_worker:
        vtk_post_worker(argparse.Namespace(raw=opts.vtk_post_worker, iso=opts.iso, threads=opts.threads,
                                           smp_backend=opts.smp_backend))
        return 0
    log = (lambda *a: print(*a, file=sys.stderr, flush=True))
    load_before = load_average.now()
    if not (os.path.isfile(opts.vkiso) and os.access(opts.vkiso, os.X_OK)):
        raise SystemExit(f"compare_vtk: no vkiso binary at {opts.vkiso} (build it: cmake --build build --target vkiso_cli)")
    opts.vkiso = os.path.abspath(opts.vkiso)
    if opts.labels or opts.post:
        rc = labels_report(opts, log) if opts.labels else post_report(opts, log)
        print("- " + load_average.report(load_before, load_average.now())[1])
        return rc
    fields = [f for f in opts.fields.split(",") if f]
    devices = [d for d in opts.devices.split(",") if d]
    methods = [m for m in opts.methods.split(",") if m]
    if opts.memory:
        result = memory_report(opts, devices, log)
        result["load_average"], load_line = load_average.report(load_before, load_average.now())
        if opts.json == "-":
            print(json.dumps(result, indent=1))
            return 0
        print(memory_markdown(result))
        print("\n- " + load_line)
        if opts.json:
            with open(opts.json, "w") as f:
                json.dump(result, f, indent=1)
        return 0
    has_reference = vkiso_accepts_device(opts, "reference")
    if "reference" not in devices and has_reference:
        devices.append("reference")

    notes = []
    result = {"command": " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]),
              "machine": machine_info(opts), "repeats": opts.repeats, "threads": opts.threads,
              "timeout": opts.timeout, "devices": devices, "methods": methods, "fields": [], "notes": notes}
    if not has_reference:
        notes.append("vkiso does not accept `--device reference` (its cpu device is the reference code), "
                     "so no reference rows.")

    # The fixed cost of a Vulkan device (instance, device, pipelines), which
    # vkiso reports apart from its seconds: an 8^3 sphere, best of the repeats.
    for device in devices:
        if device in ("cpu", "reference"):
            continue
        costs = []
        for method in methods:
            r = run_vkiso_argv(opts, [opts.vkiso, "extract", "--object", "sphere", "--grid", "8", "--method", method,
                                      "--device", device, "--json", "-q"], opts.repeats)
            if r["status"] == "ok":
                costs.append(f"{method} {r['setup_seconds'] * 1e3:.0f} ms")
        if costs:
            notes.append(f"vkiso's set-up on {device} (Vulkan context and the method's pipelines, not in its "
                         f"time above), on an 8^3 grid: {', '.join(costs)}.")

    failed_checks = []
    with tempfile.TemporaryDirectory(prefix="compare_vtk.", dir=opts.tmpdir) as tmp:
        for name, label, make, iso, rtype, sphere_n in make_fields(fields, opts.quick, opts.seed):
            log(f"compare_vtk: {label}: making the field")
            a = make()
            nz, ny, nx = a.shape
            dims = (nx, ny, nz)
            raw = os.path.join(tmp, f"{name}_{nx}x{ny}x{nz}_{rtype}.raw")
            a.astype("<f4" if rtype == "f32" else "u1", copy=False).tofile(raw)
            del a
            field = {"name": name, "label": label, "dims": list(dims), "type": rtype, "iso": iso,
                     "cells": (nx - 1) * (ny - 1) * (nz - 1), "rows": []}
            log(f"compare_vtk: {label}: VTK")
            vrow = run_vtk(opts, raw, dims, iso, rtype)
            vrow["timeout"] = opts.timeout
            vrow["input_type"] = rtype
            field["rows"].append(vrow)
            if rtype != "f32":
                # The same samples as f32: Flying Edges' faster input for a scan.
                raw32 = raw[:-len(rtype) - 4] + "f32.raw"
                np.fromfile(raw, dtype="u1").astype("<f4").tofile(raw32)
                log(f"compare_vtk: {label}: VTK on f32")
                v32 = run_vtk(opts, raw32, dims, iso, "f32")
                v32.update(timeout=opts.timeout, input_type="f32")
                v32["device"] += " on f32 (the same samples)"
                field["rows"].append(v32)
                os.unlink(raw32)
            if vrow["status"] == "ok":
                result["vtk_version"] = vrow["vtk_version"]
                result["vtk_smp_backend"] = vrow["smp_backend"]
                if not vrow["smp_backend_set"]:
                    notes.append(f"vtkSMPTools.SetBackend('{opts.vtk_smp}') failed; VTK used {vrow['smp_backend']}.")
            for device in devices:
                for method in methods:
                    if skipped(opts, name, device, method):
                        field["rows"].append({"tool": "vkiso", "device": device, "method": method,
                                              "status": "skipped"})
                        continue
                    log(f"compare_vtk: {label}: vkiso {device} {method}")
                    argv = vkiso_argv(opts, raw, dims, iso, rtype, device, method)
                    r = run_vkiso_argv(opts, argv, opts.repeats)
                    r.update(tool="vkiso", device=device, method=method, argv=argv, timeout=opts.timeout)
                    if r["status"] == "ok":
                        # `seconds` is the first extraction of a fresh process
                        # (VTK's first Update() is its match); then the same
                        # in one process, VTK's best after its warm-up.
                        r["first_seconds"] = r["seconds"]
                        bench = vkiso_bench_argv(opts, raw, dims, iso, rtype, device, method)
                        warm, why = run_vkiso_bench(opts, bench)
                        r["bench_argv"] = bench
                        if warm is None:
                            r["status"] = "error"
                            r["error"] = f"vkiso bench: {why}"
                        else:
                            r["seconds"] = warm
                    if r.get("device_fallback"):
                        notes.append(f"{label}: vkiso {device} fell back to cpu ({r['device_fallback']}).")
                    if r["status"] == "error":
                        notes.append(f"{label}: vkiso {device} {method} failed: {r['error']}")
                    field["rows"].append(r)
            # The raw sphere against vkiso's own `--object sphere`: the same triangles.
            if sphere_n is not None:
                r = run_vkiso_argv(opts, [opts.vkiso, "extract", "--object", "sphere", "--grid", str(sphere_n),
                                          "--method", "mc", "--device", "cpu", "--json", "-q"], 1)
                ours = next((x for x in field["rows"] if x["tool"] == "vkiso" and x["method"] == "mc"
                             and x["device"] == "cpu" and x["status"] == "ok"), None)
                if ours is None:
                    ours = run_vkiso_argv(opts, vkiso_argv(opts, raw, dims, iso, rtype, "cpu", "mc"), 1)
                same = r["status"] == "ok" and ours["status"] == "ok" and r["triangles"] == ours["triangles"]
                field["sphere_matches_vkiso_object"] = same
                if same:
                    notes.append(f"{label}: the raw file gives vkiso cpu mc the same {r['triangles']:,} triangles "
                                 f"as `vkiso extract --object sphere --grid {sphere_n}`.")
                else:
                    notes.append(f"{label}: MISMATCH: the raw file and `--object sphere --grid {sphere_n}` differ "
                                 f"({ours.get('triangles')} vs {r.get('triangles')} triangles).")
                    failed_checks.append("sphere raw vs --object sphere")
            # vkiso mc against VTK's Flying Edges (both marching cubes).
            vt = vrow.get("triangles")
            for x in field["rows"]:
                if x["tool"] == "vkiso" and x["method"] == "mc" and x["status"] == "ok" and vt:
                    d = abs(x["triangles"] - vt) / vt * 100.0
                    x["mc_vs_vtk_percent"] = d
                    if opts.check_mc_agreement is not None and d > opts.check_mc_agreement:
                        failed_checks.append(f"{label} {x['device']} mc: {x['triangles']} vs VTK {vt} ({d:.3f}%)")
            if opts.check_mc_agreement is not None and not vt:
                failed_checks.append(f"{label}: VTK gave no result")
            if opts.check_mc_agreement is not None and "mc" in methods and not any(
                    "mc_vs_vtk_percent" in x for x in field["rows"]):
                failed_checks.append(f"{label}: vkiso mc gave no result")
            os.remove(raw)
            result["fields"].append(field)

    result["load_average"], line = load_average.report(load_before, load_average.now())
    notes.append(line)
    if opts.json == "-":
        print(json.dumps(result, indent=1))
    else:
        print(markdown(result))
        if opts.json:
            with open(opts.json, "w") as f:
                json.dump(result, f, indent=1)
    if failed_checks:
        log("compare_vtk: FAILED: " + "; ".join(failed_checks))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
