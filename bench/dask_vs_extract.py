#!/usr/bin/env python3
"""vkiso.dask.extract on a LocalCluster against vkiso.extract on the whole
array (issue 32's target: at most 1.5x), on the 256^3 sphere and ch2.

    PYTHONPATH=build/python /usr/bin/python3 bench/dask_vs_extract.py [--workers 2] [--repeats 5]

The chunks are persisted on the workers first (as an array read from zarr
or made by earlier tasks would be), so the figure is the extraction's: the
workers' pieces, their transfer to the client and the join. The baseline is
vkiso.extract on the same samples in the client's memory, on "cpu" (all
cores, the fastest device here) and on "auto" (vkiso.extract's default).
"join ms" is the client's
share of "dask ms": joining the pieces and making the Mesh of them. Each
figure is the median of --repeats runs, after one warm-up; the load
average is printed before and after, since the machine may be shared.
"""

import argparse
import os
import statistics
import time

import numpy as np

import dask
import dask.array as da
import distributed

import vkiso
import vkiso.dask

CH2 = "/usr/share/mricron/templates/ch2.nii.gz"


def median_seconds(fn, repeats):
    fn()  # warm-up: pages, pipelines, the workers' imports
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--methods", default="mc,ccl")
    args = p.parse_args()

    fields = [("sphere 256^3", vkiso.sample_object("sphere", 256), 0.0, {}, (128, 128, 128))]
    if os.path.exists(CH2):
        a, _, _, affine = vkiso.read_volume(CH2)
        fields.append(("ch2 181x217x181", a, 49.5, {"affine": affine, "inside": "above"}, (91, 109, 91)))
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    with distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        print(f"cluster: {args.workers} worker processes x 1 thread; {os.cpu_count()} cores")
        print(f"{'field':18} {'method':6} {'chunks':>14} {'cpu ms':>8} {'auto ms':>8} {'dask ms':>8} "
              f"{'dask/cpu':>8} {'dask/auto':>9} {'join ms':>8}")
        for name, volume, iso, placement, chunks in fields:
            arr = client.persist(da.from_array(volume, chunks=chunks))
            distributed.wait(arr)
            for method in args.methods.split(","):
                want = vkiso.extract(volume, iso, method, device="cpu", **placement)
                assert vkiso.dask.extract(arr, iso, method, **placement) == want, "not the one-machine mesh"
                cpu = median_seconds(lambda: vkiso.extract(volume, iso, method, device="cpu", **placement),
                                     args.repeats)
                auto = median_seconds(lambda: vkiso.extract(volume, iso, method, **placement), args.repeats)
                dsk = median_seconds(lambda: vkiso.dask.extract(arr, iso, method, **placement), args.repeats)
                # The client's share: the join and the Mesh made of it, on pieces computed once.
                boxes, tasks = vkiso.dask._tasks(arr, iso, method, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), None, "below",
                                                 False)
                pieces = [vkiso.dask._Piece(*values) for values in dask.compute(*tasks)]
                join = median_seconds(lambda: vkiso.dask._join(arr.shape, arr.chunks, boxes, pieces), args.repeats)
                chunk_text = "x".join(str(c) for c in chunks[::-1])
                print(f"{name:18} {method:6} {chunk_text:>14} {cpu * 1e3:8.1f} {auto * 1e3:8.1f} {dsk * 1e3:8.1f} "
                      f"{dsk / cpu:8.2f} {dsk / auto:9.2f} {join * 1e3:8.1f}")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f'("auto" ran on {vkiso.extract(np.zeros((2, 2, 2), np.float32), 0.5).device})')


if __name__ == "__main__":
    main()
