"""vkiso.dask.extract (issue 32): a chunked Dask array extracted chunk by chunk
on a LocalCluster's worker processes gives vkiso.extract's mesh on the whole
array byte for byte, for every method, on chunkings that cut all three axes
(chunks of a single plane, uneven chunks, chunks smaller than the halo), on
ch2 and on random fields; zarr arrays are read by the workers; bad input is
refused naming it."""

import doctest
import os

import numpy as np
import pytest

import vkiso
from conftest import CH2, typed_volume

dask = pytest.importorskip("dask")
da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")
import vkiso.dask  # noqa: E402  (after the skips: it imports dask)


@pytest.fixture(scope="module")
def client():
    """One cluster for the module (starting one costs seconds): two worker
    processes of one thread each, so every piece crosses a process boundary."""
    import warnings

    # tornado 6.2 under distributed 2022.12 warns of its own deprecated call.
    warnings.filterwarnings("ignore", "make_current is deprecated", DeprecationWarning)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  silence_logs=40) as cluster, distributed.Client(cluster) as c:
        yield c


def assert_same(got, want):
    assert (got.vertex_count, got.triangle_count) == (want.vertex_count, want.triangle_count)
    assert got.positions.tobytes() == want.positions.tobytes()
    assert got.normals.tobytes() == want.normals.tobytes()
    assert got.triangles.tobytes() == want.triangles.tobytes()


def uneven(n, sizes):
    """Chunks along an axis of n samples: `sizes` in turn, the last cut short."""
    out, i = [], 0
    while sum(out) < n:
        out.append(min(sizes[i % len(sizes)], n - sum(out)))
        i += 1
    return tuple(out)


# Every axis cut; planes of one sample; uneven sizes; chunks smaller than the
# 4-sample halo next to larger ones.
# (Few chunks each: every chunk is a task, and its halo a few more.)
CHUNKINGS = {
    "single planes": lambda s: (uneven(s[0], [1, 8]), uneven(s[1], [6, 1]), uneven(s[2], [1, 11])),
    "uneven": lambda s: (uneven(s[0], [5, 3]), uneven(s[1], [2, 9]), uneven(s[2], [6, 4])),
}


@pytest.fixture(scope="module")
def random_field():
    return np.random.default_rng(32).random((17, 15, 13), dtype=np.float32)


@pytest.mark.parametrize("chunking", CHUNKINGS)
@pytest.mark.parametrize("method", vkiso.methods)
def test_random_field_every_method(client, random_field, method, chunking):
    chunks = CHUNKINGS[chunking](random_field.shape)
    assert all(len(c) > 2 for c in chunks) and 1 in chunks[0] + chunks[1] + chunks[2]
    arr = da.from_array(random_field, chunks=chunks)
    want = vkiso.extract(random_field, 0.5, method, device="cpu")
    assert want.triangle_count > 3000
    assert_same(vkiso.dask.extract(arr, 0.5, method), want)


@pytest.fixture(scope="module")
def ch2():
    if not os.path.exists(CH2):
        pytest.skip(f"{CH2} is missing: install mricron-data")
    return vkiso.read_volume(CH2)


@pytest.mark.parametrize("method", vkiso.methods)
def test_ch2_every_method(client, ch2, method):
    a, spacing, origin, affine = ch2
    # Cuts on every axis, uneven, one a single plane.
    arr = da.from_array(a, chunks=((60, 1, 70, 50), (100, 117), (90, 45, 46)))
    want = vkiso.extract(a, 49.5, method, affine=affine, inside="above", device="cpu")
    assert want.triangle_count > 100000
    assert_same(vkiso.dask.extract(arr, 49.5, method, affine=affine, inside="above"), want)


def test_ch2_drop_degenerate_on_its_grid(client, ch2):
    a, spacing, origin, _ = ch2
    arr = da.from_array(a, chunks=(64, 80, 50))
    want = vkiso.extract(a, 50, "mc", spacing=(0.5, 1.5, 2), origin=(-3, 4, 9.5), drop_degenerate=True,
                         device="cpu")
    got = vkiso.dask.extract(arr, 50, "mc", spacing=(0.5, 1.5, 2), origin=(-3, 4, 9.5), drop_degenerate=True)
    assert want.triangle_count < vkiso.extract(a, 50, "mc", device="cpu").triangle_count  # something was dropped
    assert_same(got, want)


def test_mirrored_affine_xyz_order_and_integer_samples(client):
    v, iso = typed_volume(np.int16, shape=(21, 17, 19))  # [z, y, x]
    xyz = np.asfortranarray(v.transpose(2, 1, 0))  # a[x, y, z]
    affine = np.array([[-0.5, 0, 0.1, 3], [0, 1.25, 0, -2], [0, 0, 2, 1], [0, 0, 0, 1]])
    arr = da.from_array(np.ascontiguousarray(xyz), chunks=(6, (1, 16), 8))
    for method in ("mc", "ccl"):
        want = vkiso.extract(xyz, iso, method, order="xyz", affine=affine, device="cpu")
        assert_same(vkiso.dask.extract(arr, iso, method, order="xyz", affine=affine), want)


def test_an_iso_that_cuts_nothing_gives_the_empty_mesh(client, random_field):
    got = vkiso.dask.extract(da.from_array(random_field, chunks=5), 2.0, "ccl")
    assert got.vertex_count == 0 and got.triangle_count == 0
    assert_same(got, vkiso.extract(random_field, 2.0, "ccl", device="cpu"))


def test_converted_dtypes(client, random_field):
    for a in ((random_field * 1000).astype(np.int64), random_field.astype(np.float64), random_field > 0.5):
        iso = 500 if a.dtype == np.int64 else 0.5
        want = vkiso.extract(a, iso, "mt6", device="cpu")
        assert_same(vkiso.dask.extract(da.from_array(a, chunks=(5, 15, 6)), iso, "mt6"), want)


def test_zarr_is_read_by_the_workers(client, tmp_path, random_field):
    zarr = pytest.importorskip("zarr")
    store = str(tmp_path / "field.zarr")
    z = zarr.open(store, mode="w", shape=random_field.shape, chunks=(4, 10, 5), dtype=np.float32)
    z[...] = random_field
    arr = da.from_zarr(store)
    assert arr.chunks[0][0] == 4 and len(arr.chunks[2]) == 3
    assert_same(vkiso.dask.extract(arr, 0.5, "mc33"), vkiso.extract(random_field, 0.5, "mc33", device="cpu"))


def test_chunks_are_made_on_the_workers_not_the_client(client, random_field):
    here = os.getpid()

    def block(b, block_info=None):
        # A block made here would mean the array was gathered to the client.
        if os.getpid() == here:
            raise AssertionError("a chunk was computed on the client")
        return b

    arr = da.from_array(random_field, chunks=(8, 7, 6)).map_blocks(block, dtype=random_field.dtype)
    assert_same(vkiso.dask.extract(arr, 0.5, "mt5"), vkiso.extract(random_field, 0.5, "mt5", device="cpu"))
    # The check can fail: the same array on the client's own scheduler raises.
    with dask.config.set(scheduler="sync"), pytest.raises(AssertionError, match="on the client"):
        vkiso.dask.extract(arr, 0.5, "mt5")


def test_bad_input_is_named(client, random_field):
    arr = da.from_array(random_field, chunks=8)
    with pytest.raises(TypeError, match="dask_array: expected a dask.array.Array"):
        vkiso.dask.extract(random_field, 0.5)
    with pytest.raises(ValueError, match="dask_array: expected a 3-D array, got a 2-D"):
        vkiso.dask.extract(arr[0], 0.5)
    with pytest.raises(TypeError, match="dask_array: dtype complex64 is not supported"):
        vkiso.dask.extract(arr.astype(np.complex64), 0.5)
    with pytest.raises(ValueError, match="every axis needs at least 2 samples"):
        vkiso.dask.extract(arr[:1], 0.5)
    with pytest.raises(ValueError, match="iso: nan is not a finite number"):
        vkiso.dask.extract(arr, float("nan"))
    with pytest.raises(ValueError, match="method: 'marching' is none of"):
        vkiso.dask.extract(arr, 0.5, "marching")
    with pytest.raises(ValueError, match='order must be "zyx" or "xyz"'):
        vkiso.dask.extract(arr, 0.5, order="yxz")
    with pytest.raises(ValueError, match="inside must be"):
        vkiso.dask.extract(arr, 0.5, inside="outside")
    bad = random_field.copy()
    bad[14, 3, 9] = np.nan  # (x, y, z) = (9, 3, 14), far from the first chunk
    with pytest.raises(vkiso.Error, match=r"sample \(9, 3, 14\) is NaN"):
        vkiso.dask.extract(da.from_array(bad, chunks=(6, 7, 8)), 0.5)


def test_docstring_example(client):
    failed, tried = doctest.testmod(vkiso.dask, raise_on_error=False, verbose=False)
    assert tried >= 4 and failed == 0
