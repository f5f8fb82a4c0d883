"""The rest of the module: the extractor and resident volumes (cpu and
lavapipe), devices, files in and out, the measurements against the CLI's,
the dtype rules, zero-copy views and the GIL released while extracting."""

import json
import os
import threading
import time

import numpy as np
import pytest

import vkiso
from conftest import CH2, run_cli, typed_volume


def lavapipe_usable():
    try:
        return any(d["lavapipe"] and d["usable"] for d in vkiso.devices())
    except vkiso.Error:
        return False


needs_lavapipe = pytest.mark.skipif(not lavapipe_usable(), reason="no usable lavapipe (mesa-vulkan-drivers)")


def test_mesh_arrays_are_views_of_the_mesh():
    a, iso = typed_volume(np.float32)
    m = vkiso.extract(a, iso, device="cpu")
    p = m.positions
    assert p.base is m and m.triangles.base is m  # no copy: the mesh's own vectors
    assert p.flags["C_CONTIGUOUS"] and p.shape == (m.vertex_count, 3) and m.triangles.shape == (m.triangle_count, 3)
    assert p.ctypes.data == m.positions.ctypes.data  # the same memory each time
    del m
    assert np.isfinite(p).all()  # the view keeps the mesh alive
    assert m_info_fields(vkiso.extract(a, iso, device="cpu"))


def m_info_fields(m):
    return m.device == "cpu" and m.seconds >= 0 and m.fallback == ""


@pytest.mark.parametrize("device", ["cpu", "reference", pytest.param("lavapipe", marks=needs_lavapipe)])
def test_resident_volume_gives_extracts_mesh(device):
    a, iso = typed_volume(np.uint16)
    spacing, origin = (0.5, 1.0, 1.5), (-3.0, 2.0, 0.25)
    ex = vkiso.Extractor(device)
    assert ex.device == device
    vol = ex.upload(a, spacing=spacing, origin=origin)
    assert vol.dims == (a.shape[2], a.shape[1], a.shape[0]) and vol.dtype == np.uint16
    a[:] = 0  # the resident copy is the upload's
    b, _ = typed_volume(np.uint16)
    for method in vkiso.methods:
        for level in (iso, iso + 1000):
            want = vkiso.extract(b, level, method=method, spacing=spacing, origin=origin, device="cpu")
            assert vol.extract(level, method) == want
            assert ex.extract(vol, level, method) == want
            assert ex.extract(b, level, method, spacing=spacing, origin=origin) == want
    assert vol.extract(iso, "mc", drop_degenerate=True) == vkiso.extract(b, iso, spacing=spacing, origin=origin,
                                                                        device="cpu", drop_degenerate=True)


@needs_lavapipe
def test_lavapipe_extract_equals_cpu_for_every_type():
    for dt in (np.uint8, np.int8, np.uint16, np.int16, np.float32):
        a, iso = typed_volume(dt)
        for method in vkiso.methods:
            gpu = vkiso.extract(a, iso, method=method, device="lavapipe")
            assert gpu.device == "lavapipe" and gpu == vkiso.extract(a, iso, method=method, device="cpu")


def test_devices_lists_dicts():
    try:
        found = vkiso.devices()
    except vkiso.Error as e:  # no Vulkan loader or driver at all
        pytest.skip(str(e))
    for d in found:
        assert {"name", "driver", "usable", "select_as", "subgroup_size"} <= d.keys()


def test_read_volume_gives_the_clis_samples(cli, tmp_path):
    a, iso = typed_volume(np.int16)
    raw = tmp_path / "v.raw"
    a.tofile(raw)
    nz, ny, nx = a.shape
    got, spacing, origin, _ = vkiso.read_volume(raw, raw_dims=(nx, ny, nz), raw_type="i16", raw_spacing=(2, 3, 4))
    np.testing.assert_array_equal(got, a)
    assert got.dtype == np.int16 and spacing == (2, 3, 4) and origin == (0, 0, 0)
    xyz, _, _, _ = vkiso.read_volume(raw, order="xyz", raw_dims=(nx, ny, nz), raw_type="i16")
    assert xyz.shape == (nx, ny, nz) and xyz.flags["F_CONTIGUOUS"]
    np.testing.assert_array_equal(xyz, a.T)
    # i32 is converted to f32 by the reader, as the CLI does.
    a.astype(np.int32).tofile(raw)
    f, _, _, _ = vkiso.read_volume(raw, raw_dims=(nx, ny, nz), raw_type="i32")
    assert f.dtype == np.float32
    np.testing.assert_array_equal(f, a.astype(np.float32))


@pytest.mark.skipif(not os.path.exists(CH2), reason=f"{CH2} is missing: install mricron-data")
def test_ch2_file_round_trip(cli, tmp_path):
    a, spacing, origin, affine = vkiso.read_volume(CH2)
    # The CLI's mesh of a file faces out of its bright object, in RAS.
    m = vkiso.extract(a, 49.5, affine=affine, inside="above", device="cpu")
    assert m == vkiso.extract(a, 49.5, spacing=spacing, origin=origin, inside="above", device="cpu")
    ours = tmp_path / "ours.ply"
    m.save(ours)
    theirs = tmp_path / "cli.ply"
    run_cli(cli, "extract", CH2, "--iso", "49.5", "--method", "mc", "--device", "cpu", "-q", "-o", theirs)
    assert vkiso.read_mesh(theirs) == m
    assert ours.read_bytes() == theirs.read_bytes().replace(b"comment vkiso space RAS\n", b"", 1)
    assert vkiso.read_mesh(ours) == m


@pytest.mark.parametrize("ext", ["ply", "obj", "stl", "glb"])
def test_save_writes_each_format(tmp_path, ext):
    m = vkiso.extract(vkiso.sample_object("sphere", 32), 0.0, device="cpu")
    m.save(tmp_path / f"m.{ext}")
    assert (tmp_path / f"m.{ext}").stat().st_size > 1000
    with pytest.raises(vkiso.Error, match="unknown mesh format"):
        m.save(tmp_path / "m.xyz")


def test_measure_and_compare_equal_the_clis(cli, tmp_path):
    spec = "torus:c=20,a=8"
    a = vkiso.sample_object(spec, 64)
    mc = vkiso.extract(a, 0.0, method="mc", device="cpu")
    ccl = vkiso.extract(a, 0.0, method="ccl", device="cpu")
    mc.save(tmp_path / "mc.ply")
    ccl.save(tmp_path / "ccl.ply")
    ours = vkiso.measure(mc, object=spec, grid=64)
    theirs = json.loads(run_cli(cli, "measure", tmp_path / "mc.ply", "--object", spec, "--grid", "64", "--json"))
    for key, value in theirs.items():
        if key != "mesh":
            assert ours[key] == value, key
    plain = vkiso.measure(ccl)
    assert plain["closed"] and plain["volume_below_iso"] is not None and "p_err" not in plain
    ours = vkiso.compare(mc, ccl)
    theirs = json.loads(run_cli(cli, "compare", tmp_path / "mc.ply", tmp_path / "ccl.ply", "--json"))
    assert ours["hausdorff"] == theirs["hausdorff"] and ours["forward"] == theirs["forward"]
    assert ours["backward"] == theirs["backward"]


def test_mesh_from_arrays():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float64)
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    m = vkiso.Mesh(v, t)
    f = vkiso.measure(m)
    assert f["closed"] and f["triangles"] == 4 and abs(f["volume_below_iso"] - 1 / 6) < 1e-12
    np.testing.assert_array_equal(m.normals, 0)


def test_dtype_rules():
    base, _ = typed_volume(np.int16)
    want = vkiso.extract(base.astype(np.float32), 0.0, device="cpu")
    # int32 and int64 within 2**24, float64 of integers, big-endian: exact.
    for a in (base.astype(np.int32), base.astype(np.int64), base.astype(np.float64), base.astype(">f4")):
        assert vkiso.extract(a, 0.0, device="cpu") == want
    assert vkiso.extract(base.astype(">i2"), 0.0, device="cpu") == vkiso.extract(base, 0.0, device="cpu")
    b = base > 0
    assert vkiso.extract(b, 0.5, device="cpu") == vkiso.extract(b.astype(np.uint8), 0.5, device="cpu")
    big = np.full((3, 3, 3), 2**25, np.int64)
    big[1, 1, 1] = 2**25 + 4  # exactly a float32 (their spacing there is 4)
    assert vkiso.extract(big, 2**25 + 3, device="cpu").triangle_count > 0
    # Lists go through numpy: float64, converted.
    assert vkiso.extract(base.astype(float).tolist(), 0.0, device="cpu") == want


def test_gil_is_released_while_extracting():
    """Another Python thread runs while an extraction runs in C++."""
    a = np.random.default_rng(5).standard_normal((96, 96, 96)).astype(np.float32)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    time.sleep(0.05)
    start = time.perf_counter()
    m = vkiso.extract(a, 0.0, method="mt6", device="reference")  # one thread, ~1 s
    end = time.perf_counter()
    done.set()
    t.join()
    assert m.triangle_count > 0
    during = [x for x in ticks if start < x < end]
    assert end - start > 0.1 and len(during) > 0.25 * (end - start) / 0.002, (end - start, len(during))


def test_ctrl_c_is_not_swallowed():
    """SIGINT during a loop of extractions, and during one long one, ends the
    program with KeyboardInterrupt as soon as the running stage returns."""
    import signal
    import subprocess
    import sys

    script = (
        "import sys, numpy as np, vkiso\n"
        "a = np.random.default_rng(1).standard_normal((24, 24, 24)).astype(np.float32)\n"
        "big = np.random.default_rng(2).standard_normal((64, 64, 64)).astype(np.float32)\n"
        "print('ready', flush=True)\n"
        "if sys.argv[1] == 'loop':\n"
        "    while True: vkiso.extract(a, 0.0, device='cpu')\n"
        "m = vkiso.extract(big, 0.0, method='mt6', device='reference')\n"
        "print('continued', flush=True)\n")
    for mode in ("loop", "one"):
        p = subprocess.Popen([sys.executable, "-c", script, mode], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=os.environ)
        assert p.stdout.readline().strip() == "ready"
        time.sleep(0.3)
        start = time.perf_counter()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        waited = time.perf_counter() - start
        assert p.returncode != 0 and "KeyboardInterrupt" in err, (mode, p.returncode, err[-500:])
        assert "continued" not in out
        assert waited < 30, f"{mode}: {waited:.1f} s from SIGINT to exit"
