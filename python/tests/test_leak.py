"""No leak across 1000 small extractions: resident memory stays flat."""

import gc

import numpy as np
import pytest

import vkiso
from conftest import SANITIZED


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS in /proc/self/status")


@pytest.mark.skipif(SANITIZED, reason="ASan's quarantine keeps freed memory resident; the unsanitized build checks")
def test_no_leak_over_1000_extractions():
    rng = np.random.default_rng(3)
    a = rng.standard_normal((16, 16, 16)).astype(np.float32)  # noise: ~10,000 triangles a mesh
    ex = vkiso.Extractor("cpu")
    resident = ex.upload(a)

    def round_():
        m = vkiso.extract(a, 0.1, method="ccl", device="cpu")
        p, t = m.positions, m.triangles  # views that hold the mesh
        assert t.shape[0] > 1000 and p.base is not None
        resident.extract(0.2)
        vkiso.marching_cubes(a, 0.0, device="cpu")
        vkiso.Mesh(p, t).drop_degenerate()
        try:
            vkiso.extract(a[:, :, ::2], 0.0, device="cpu")
        except vkiso.Error:
            pass

    for _ in range(100):  # warm-up: allocator pools, first-touch pages
        round_()
    gc.collect()
    before = rss_kib()
    for _ in range(1000):
        round_()
    gc.collect()
    grown = rss_kib() - before
    # One leaked mesh a round would be ~0.4 MB x 1000; allow 8 MiB of noise.
    assert grown < 8 * 1024, f"resident memory grew by {grown} KiB over 1000 rounds"
