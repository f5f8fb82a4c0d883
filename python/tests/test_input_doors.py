"""Doors the hardening found open: arrays whose data is not aligned for
their dtype (a memmap at an odd byte offset) give every device the aligned
array's mesh, and a pipeline cache file that is skipped is a warning."""

import numpy as np
import pytest

import vkiso
from test_api import needs_lavapipe


def sphere(n=24, radius=8.0):
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32) - (n - 1) / 2
    return np.sqrt(x * x + y * y + z * z) - radius


def unaligned(tmp_path, a, offset):
    """`a`'s bytes in a file at `offset`, mapped back: data at that offset."""
    path = tmp_path / f"v-{a.dtype}-{offset}.bin"
    with open(path, "wb") as f:
        f.write(b"\0" * offset)
        f.write(a.tobytes())
    m = np.memmap(path, dtype=a.dtype, mode="r", offset=offset, shape=a.shape)
    assert m.ctypes.data % a.dtype.itemsize == offset % a.dtype.itemsize
    return m


CASES = [(np.float32, o) for o in (1, 2, 3, 13)] + [(t, 1) for t in (np.uint16, np.int16)]


def typed_sphere(dt):
    s = sphere()
    if dt == np.float32:
        return s, 0.0
    s = (s * 100 + 2000).round().astype(dt)
    return s, 2000.0


@pytest.mark.parametrize("dt,offset", CASES)
@pytest.mark.parametrize("device", ["cpu", "reference", pytest.param("lavapipe", marks=needs_lavapipe),
                                    pytest.param("auto", marks=needs_lavapipe)])
def test_unaligned_array_gives_the_aligned_arrays_mesh(tmp_path, dt, offset, device):
    a, iso = typed_sphere(dt)
    m = unaligned(tmp_path, a, offset)
    want = vkiso.extract(np.ascontiguousarray(a), iso, method="mc", device="cpu")
    assert want.triangles.shape[0] > 0
    for method in vkiso.methods:
        aligned = vkiso.extract(a, iso, method=method, device="cpu")
        assert vkiso.extract(m, iso, method=method, device=device) == aligned, (method, device)
    e = vkiso.Extractor(device)
    assert e.extract(m, iso, method="mc") == want
    r = e.upload(m)
    assert r.extract(iso, method="mc") == want


@needs_lavapipe
@pytest.mark.parametrize("dt,offset", CASES)
def test_unaligned_array_in_marching_cubes_equals_aligned(tmp_path, dt, offset):
    a, iso = typed_sphere(dt)
    m = unaligned(tmp_path, a, offset)
    for device in ("cpu", "lavapipe"):
        got = vkiso.marching_cubes(m, iso, device=device)
        want = vkiso.marching_cubes(np.ascontiguousarray(a), iso, device="cpu")
        assert len(got) == len(want)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)


@needs_lavapipe
def test_a_skipped_pipeline_cache_file_is_a_warning_and_the_mesh_is_made(tmp_path, monkeypatch):
    import os
    monkeypatch.setenv("VKISO_PIPELINE_CACHE", str(tmp_path))
    a, iso = typed_sphere(np.float32)
    want = vkiso.extract(a, iso, device="lavapipe")
    (cache,) = tmp_path.glob("pipelines-*.bin")
    cache.unlink()
    os.mkfifo(cache)  # once made the extraction wait for a writer forever
    with pytest.warns(UserWarning, match="skipped: it is a FIFO"):
        got = vkiso.extract(a, iso, device="lavapipe")
    assert got == want and got.notes and "FIFO" in got.notes[0]
    assert cache.is_file()  # the cache written afterwards replaced the FIFO
    cache.unlink()
    os.mkfifo(cache)
    with pytest.warns(UserWarning, match="skipped: it is a FIFO"):
        assert vkiso.Extractor("lavapipe").extract(a, iso) == want
