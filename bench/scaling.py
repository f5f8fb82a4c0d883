#!/usr/bin/python3
"""How vkiso's cost grows: Mcells/s and peak memory against the grid side.

For a sparse field (a sphere of radius 0.1 of the side: its triangles grow
as the side squared) and a dense one (a gyroid with a fixed wavelength of 64
cells: its triangles grow as the cells), each written once as a raw f32
file, `vkiso bench FILE` times every method on `cpu` with one thread and
with all, and mc on lavapipe; the peak RSS is the bench process's. Then one
streamed case larger than this machine's memory: a u8 sphere of --streamed-gib
GiB extracted with `vkiso extract --memory-limit 2G`, beside `cat FILE >
/dev/null`, cold where the page cache can be dropped (root).

    /usr/bin/python3 bench/scaling.py                       # 64 .. 1024, and 32 GiB streamed
    /usr/bin/python3 bench/scaling.py --sides 64,128,256 --streamed-gib 0 --plot scaling.png

Prints a Markdown table (and JSON with --json), the load average before and
after (a run above 1.5 is flagged), and with --plot draws the figures
(matplotlib). Cost should grow linearly with the samples read and with the
triangles written: Mcells/s flat for the dense field, rising for the sparse
one until the read dominates.
"""

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time

import numpy as np

import load_average

METHODS = ["mc", "mt5", "mt6", "ccl", "mc33"]
HERE = os.path.dirname(os.path.abspath(__file__))


def sparse_field(n):
    """The distance to a sphere of radius 0.1 n, centred (z, y, x order)."""
    r = 0.1 * n
    c = (n - 1) / 2.0
    x = (np.arange(n, dtype=np.float32) - c) ** 2
    out = np.empty((n, n, n), dtype=np.float32)
    for k in range(n):  # a plane at a time: 1024^3 would be 3 temporaries of 4 GiB
        out[k] = np.sqrt(x[None, :] + x[:, None] + np.float32((k - c) ** 2)) - np.float32(r)
    return out


def dense_field(n, wavelength=64.0):
    """A gyroid, sin x cos y + sin y cos z + sin z cos x, of fixed wavelength."""
    w = np.float32(2 * np.pi / wavelength)
    t = np.arange(n, dtype=np.float32) * w
    s, c = np.sin(t), np.cos(t)
    out = np.empty((n, n, n), dtype=np.float32)
    for k in range(n):
        out[k] = s[None, :] * c[:, None] + s[:, None] * c[k] + s[k] * c[None, :]
    return out


def physical_bytes():
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def predicted_peak(last, n):
    """The peak RSS a case should reach at side n, from its peak at a smaller
    side: the f32 samples, and the rest (mostly the mesh) grown as the cells."""
    if not last:
        return 0
    m, peak = last
    rest = max(0, peak - 4 * m ** 3)
    return 4 * n ** 3 + rest * (n / m) ** 3


def bench_cases(opts, vkiso, field, n, raw, log, last_peaks):
    """Each case in memory (vkiso bench, best of --repeats), or, where its
    peak would pass 70 % of physical memory (the dense field's ccl at 1024^3
    makes some 680 M triangles), streamed under --memory-limit of a quarter
    of it with no output file (vkiso extract's extraction seconds, once; a
    one-thread case pinned to one core with taskset)."""
    rows = []
    cases = [("cpu", t, m) for t in opts.threads for m in opts.methods]
    if "lavapipe" in opts.devices:
        cases.append(("lavapipe", 0, "mc"))
    for device, threads, method in cases:
        key = (field, device, method, threads)
        predicted = predicted_peak(last_peaks.get(key), n)
        streamed = predicted > 0.7 * physical_bytes()
        if streamed:
            limit = f"{physical_bytes() // 4 // 2**20}M"
            argv = (["taskset", "-c", "0"] if device == "cpu" and threads == 1 else []) + [
                vkiso, "extract", raw, "--raw-dims", f"{n},{n},{n}", "--raw-type", "f32", "--iso", "0",
                "--device", device, "--method", method, "--memory-limit", limit, "--json", "-q"]
        else:
            argv = [vkiso, "bench", raw, "--raw-dims", f"{n},{n},{n}", "--raw-type", "f32", "--iso", "0",
                    "--devices", device, "--methods", method, "--repeat", str(opts.repeats), "--json"]
            if device == "cpu":
                argv += ["--threads", str(threads)]
        log(f"scaling: {field} {n}^3 {device} {method} threads={threads or 'all'}"
            + (f" streamed (in memory it would need {predicted / 2**30:.1f} GiB)" if streamed else ""))
        rc, out, err, peak, wall = run_measured(argv, opts.timeout * (4 if streamed else 1))
        row = {"field": field, "side": n, "cells": (n - 1) ** 3, "device": device, "method": method,
               "threads": threads or os.cpu_count(), "wall_seconds": wall, "streamed": streamed}
        if rc != 0:
            row.update(status="timeout" if rc is None else "error", error=err.strip()[-300:])
        elif streamed:
            j = json.loads(out.strip().splitlines()[-1])
            seconds = j["phase_seconds"]["extract"]
            row.update(status="ok", seconds=seconds, triangles=j["triangles"],
                       mcells_per_s=(n - 1) ** 3 / seconds / 1e6, peak_rss_bytes=peak, memory_limit=limit)
        else:
            j = json.loads(out.strip().splitlines()[-1])
            b = j["bench"][0]
            row.update(status="ok", seconds=b["seconds"], triangles=b["triangles"],
                       mcells_per_s=b["mcells_per_s"], peak_rss_bytes=peak)
            last_peaks[key] = (n, peak)
        rows.append(row)
    return rows


def run_measured(argv, timeout):
    """(rc or None on timeout, stdout, stderr, peak RSS bytes, wall seconds)
    of a child. The peak is GNU time's %M: a child forked from this Python
    process would count the parent's resident pages it was forked with
    (Linux carries the pre-exec high-water mark into ru_maxrss)."""
    start = time.perf_counter()
    try:
        p = subprocess.run(["/usr/bin/time", "-f", "scaling-peak-kib %M", *argv], capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired as e:
        return None, e.stdout or "", e.stderr or "", 0, time.perf_counter() - start
    lines = p.stderr.splitlines()
    peak = 0
    if lines and lines[-1].startswith("scaling-peak-kib "):
        peak = int(lines[-1].split()[1]) * 1024
        lines = lines[:-1]
    return p.returncode, p.stdout, "\n".join(lines), peak, time.perf_counter() - start


def streamed_case(opts, vkiso, tmp, log):
    """A u8 sphere of opts.streamed_gib GiB through --memory-limit 2G, beside cat."""
    side = int(round((opts.streamed_gib * 2**30) ** (1 / 3)))
    nx = ny = side
    nz = int(opts.streamed_gib * 2**30 // (nx * ny))
    raw = os.path.join(tmp, "big.raw")
    exe = os.path.join(tmp, "sphere_volume")
    subprocess.run(["c++", "-O2", "-o", exe, os.path.join(HERE, "sphere_volume.cpp")], check=True)
    log(f"scaling: writing {nx}x{ny}x{nz} u8 ({nx * ny * nz / 2**30:.1f} GiB)")
    subprocess.run([exe, str(nx), str(ny), str(nz), raw], check=True)

    def drop_cache():
        try:
            subprocess.run(["sync"], check=True)
            with open("/proc/sys/vm/drop_caches", "w") as f:
                f.write("3\n")
            return True
        except OSError:
            return False

    cold = drop_cache()
    log("scaling: reading the file once")
    t0 = time.perf_counter()
    with open(raw, "rb") as f:
        while f.read(1 << 24):
            pass
    cat_s = time.perf_counter() - t0
    cold = drop_cache() and cold
    log("scaling: streamed extraction")
    out = os.path.join(tmp, "big.ply")
    rc, so, err, peak, wall = run_measured([vkiso, "extract", raw, "--raw-dims", f"{nx},{ny},{nz}", "--raw-type", "u8",
                                            "--iso", "127.5", "--method", "mc", "--device", "cpu",
                                            "--memory-limit", "2G", "-o", out, "-q"], opts.timeout * 20)
    row = {"dims": [nx, ny, nz], "gib": nx * ny * nz / 2**30, "cold": cold, "read_seconds": cat_s,
           "status": "ok" if rc == 0 else ("timeout" if rc is None else "error"), "wall_seconds": wall,
           "peak_rss_bytes": peak, "mesh_bytes": os.path.getsize(out) if rc == 0 else 0}
    if rc != 0:
        row["error"] = err.strip()[-300:]
    for p in (raw, out):
        if os.path.exists(p):
            os.unlink(p)
    return row


def markdown(result):
    lines = ["| field | side | device | method | threads | triangles | time (s) | Mcells/s | peak RSS (MiB) |",
             "|---|--:|---|---|--:|--:|--:|--:|--:|"]
    for r in result["rows"]:
        if r["status"] != "ok":
            lines.append(f"| {r['field']} | {r['side']} | {r['device']} | {r['method']} | {r['threads']} | "
                         f"{r['status']} | | | |")
            continue
        how = f" (streamed, --memory-limit {r['memory_limit']})" if r.get("streamed") else ""
        lines.append(f"| {r['field']} | {r['side']} | {r['device']} | {r['method']}{how} | {r['threads']} | "
                     f"{r['triangles']:,} | {r['seconds']:.4f} | {r['mcells_per_s']:.0f} | "
                     f"{r['peak_rss_bytes'] / 2**20:.0f} |")
    s = result.get("streamed")
    if s:
        lines.append("")
        if s["status"] == "ok":
            lines.append(f"Streamed: {s['dims'][0]}x{s['dims'][1]}x{s['dims'][2]} u8 ({s['gib']:.1f} GiB, "
                         f"{'cold' if s['cold'] else 'warm: the page cache could not be dropped'}) with "
                         f"--memory-limit 2G: {s['wall_seconds']:.1f} s, peak RSS {s['peak_rss_bytes'] / 2**30:.2f} "
                         f"GiB, mesh {s['mesh_bytes'] / 2**20:.0f} MiB; reading the file once: "
                         f"{s['read_seconds']:.1f} s ({s['wall_seconds'] / s['read_seconds']:.2f}x).")
        else:
            lines.append(f"Streamed: {s['status']}: {s.get('error', '')}")
    lines.append("")
    lines.append("Command: `" + result["command"] + "`")
    lines.append("")
    lines.append("- " + result["load_line"])
    return "\n".join(lines)


def plot(result, path):
    """Throughput against the side for each field, peak memory against the
    side, and time against triangles: a colour a method (lavapipe's mc its
    own), solid for one thread and dashed for all, hollow where streamed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(19, 4.8))
    rows = [r for r in result["rows"] if r["status"] == "ok"]
    colours = {m: plt.get_cmap("tab10")(i) for i, m in enumerate(METHODS + ["lavapipe mc"])}
    for key in sorted({(r["field"], r["device"], r["method"], r["threads"]) for r in rows}):
        field, device, method, threads = key
        rs = sorted((r for r in rows if (r["field"], r["device"], r["method"], r["threads"]) == key), key=lambda r: r["side"])
        name = method if device == "cpu" else f"{device} {method}"
        style = dict(color=colours.get(name, "black"), linestyle="-" if threads == 1 else "--", marker="o" if field == "sparse" else "s",
                     markersize=4)
        label = f"{name}, {threads} thr"
        sides = [r["side"] for r in rs]
        ax = axes[0] if field == "sparse" else axes[1]
        ax.plot(sides, [r["mcells_per_s"] for r in rs], label=label, **style)
        axes[2].plot(sides, [r["peak_rss_bytes"] / 2**20 for r in rs], **style)
        axes[3].plot([r["triangles"] for r in rs], [r["seconds"] for r in rs], **style)
        for r in rs:
            if r.get("streamed"):
                for a, y in ((ax, r["mcells_per_s"]), (axes[2], r["peak_rss_bytes"] / 2**20)):
                    a.plot([r["side"]], [y], marker="o", markersize=10, markerfacecolor="none", color=style["color"])
    axes[0].set(xscale="log", yscale="log", xlabel="grid side", ylabel="Mcells/s", title="sparse field (sphere): throughput")
    axes[1].set(xscale="log", yscale="log", xlabel="grid side", ylabel="Mcells/s", title="dense field (gyroid): throughput")
    axes[2].set(xscale="log", yscale="log", xlabel="grid side", ylabel="peak RSS (MiB)",
                title="memory (circles, squares: sparse, dense)")
    axes[3].set(xscale="log", yscale="log", xlabel="triangles", ylabel="seconds", title="time against triangles")
    for a in axes:
        a.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle("vkiso scaling (hollow: streamed, --memory-limit): " + result["command"], fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--vkiso", default="./build/vkiso")
    p.add_argument("--sides", default="64,128,256,512,1024")
    p.add_argument("--fields", default="sparse,dense")
    p.add_argument("--methods", default=",".join(METHODS))
    p.add_argument("--devices", default="cpu,lavapipe", help="cpu (every method) and lavapipe (mc)")
    p.add_argument("--threads", default="1,0", help="cpu thread counts; 0: all (default 1,0)")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--timeout", type=float, default=600)
    p.add_argument("--streamed-gib", type=float, default=32.0, help="the streamed case's size; 0: none")
    p.add_argument("--tmpdir", default=None)
    p.add_argument("--json", metavar="FILE")
    p.add_argument("--plot", metavar="PNG")
    opts = p.parse_args(argv)
    opts.methods = [m for m in opts.methods.split(",") if m]
    opts.devices = [d for d in opts.devices.split(",") if d]
    opts.threads = [int(t) for t in opts.threads.split(",") if t != ""]
    for m in opts.methods:
        if m not in METHODS:
            raise SystemExit(f"scaling: unknown method '{m}'; expected {', '.join(METHODS)}")
    try:
        sides = [int(s) for s in opts.sides.split(",") if s]
    except ValueError:
        raise SystemExit(f"scaling: --sides '{opts.sides}': expected whole numbers, e.g. 64,128,256")
    if any(s < 8 for s in sides):
        raise SystemExit("scaling: every side must be at least 8")
    vkiso = os.path.abspath(opts.vkiso)
    if not os.access(vkiso, os.X_OK):
        raise SystemExit(f"scaling: no vkiso binary at {opts.vkiso}")
    log = lambda *a: print(*a, file=sys.stderr, flush=True)
    before = load_average.now()
    result = {"command": " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]), "rows": []}
    makers = {"sparse": sparse_field, "dense": dense_field}
    last_peaks = {}  # (field, device, method, threads): (side, peak RSS) of its last case in memory
    with tempfile.TemporaryDirectory(prefix="scaling.", dir=opts.tmpdir) as tmp:
        for field in [f for f in opts.fields.split(",") if f]:
            if field not in makers:
                raise SystemExit(f"scaling: unknown field '{field}'; expected sparse, dense")
            for n in sides:
                raw = os.path.join(tmp, f"{field}_{n}.raw")
                log(f"scaling: making {field} {n}^3")
                makers[field](n).tofile(raw)
                os.sync()  # its writeback done before the first case: at 1024^3 it slowed mc's one thread 1.9x
                result["rows"] += bench_cases(opts, vkiso, field, n, raw, log, last_peaks)
                os.unlink(raw)
        if opts.streamed_gib > 0:
            result["streamed"] = streamed_case(opts, vkiso, tmp, log)
    result["load_average"], result["load_line"] = load_average.report(before, load_average.now())
    print(markdown(result))
    if opts.json:
        with open(opts.json, "w") as f:
            json.dump(result, f, indent=1)
    if opts.plot:
        plot(result, opts.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
