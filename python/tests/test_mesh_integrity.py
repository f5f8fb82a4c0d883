"""A vkiso.Mesh holds only what its consumers can trust: Mesh(...) refuses
NaN and infinite values as it refuses indices out of range, and the arrays a
mesh hands out are read-only views, so no write reaches measure, compare,
save or drop_degenerate (an index written through a view was a segfault)."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import vkiso


def cube_mesh():
    field = vkiso.sample_object("sphere:r=5", 16)
    return vkiso.extract(field, 0.0, device="cpu")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_mesh_refuses_non_finite_positions(bad):
    p = np.zeros((3, 3), np.float32)
    p[1] = [1, 0, 0]
    p[2] = [0, 1, 0]
    p[2, 1] = bad
    with pytest.raises(ValueError, match="position 2 is .*not finite"):
        vkiso.Mesh(p, np.array([[0, 1, 2]]))


def test_mesh_refuses_non_finite_normals():
    p = np.eye(3, dtype=np.float32)
    n = np.eye(3, dtype=np.float32)
    n[0, 0] = np.nan
    with pytest.raises(ValueError, match="normal 0 is .*not finite"):
        vkiso.Mesh(p, np.array([[0, 1, 2]]), n)


def test_float64_positions_beyond_float32_are_refused():
    # 1e300 becomes inf in float32: refused, not stored as inf.
    p = np.array([[0, 0, 0], [1e300, 0, 0], [0, 1, 0]], np.float64)
    with pytest.raises(ValueError, match="position 1 .*not finite"), np.errstate(over="ignore"):
        vkiso.Mesh(p, np.array([[0, 1, 2]]))


@pytest.mark.parametrize("name", ["positions", "normals", "triangles"])
def test_mesh_views_are_read_only(name):
    m = cube_mesh()
    view = getattr(m, name)
    assert not view.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        view[0, 0] = 10**9 if name == "triangles" else np.nan
    with pytest.raises(ValueError):
        view.setflags(write=True)  # numpy refuses: the mesh is no writeable buffer
    # Nothing changed, and every consumer still works.
    assert vkiso.measure(m)["closed"]
    assert vkiso.compare(m, m)["hausdorff"] < 1e-9
    assert m.drop_degenerate().triangle_count > 0


def test_an_edited_copy_makes_a_new_mesh(tmp_path):
    m = cube_mesh()
    moved = vkiso.Mesh(m.positions * 2, m.triangles, m.normals)
    assert vkiso.measure(moved)["area"] == pytest.approx(4 * vkiso.measure(m)["area"], rel=1e-6)
    bad = m.triangles.copy()
    bad[0, 0] = 10**9
    with pytest.raises(ValueError, match="names vertex 1000000000"):
        vkiso.Mesh(m.positions, bad)
    nan = m.positions.copy()
    nan[5] = np.nan
    with pytest.raises(ValueError, match="position 5"):
        vkiso.Mesh(nan, m.triangles)
    path = tmp_path / "moved.ply"
    moved.save(path)
    assert vkiso.read_mesh(path) == moved


def test_measure_refuses_a_grid_below_two_samples():
    m = cube_mesh()
    for grid in (0, 1, (16, 16, 1), (16, 16)):
        with pytest.raises(ValueError, match="grid .*at least 2"):
            vkiso.measure(m, object="sphere:r=5", grid=grid)
    with pytest.raises(ValueError, match="grid .*at least 2"):
        vkiso.sample_object("sphere:r=5", 0)


@pytest.mark.parametrize("dtype,value", [(np.int64, -2**63), (np.uint64, 2**63), (np.uint64, 2**64 - 2**40)])
def test_integers_exactly_float32_at_the_dtypes_ends_are_read(dtype, value):
    a = np.zeros((3, 3, 3), dtype)
    a[1, 1, 1] = value
    # (A spacing of 1000 keeps the gradients within vkiso's bound on them.)
    m = vkiso.extract(a, float(np.float32(value)) / 2, spacing=(1e3, 1e3, 1e3), device="cpu")
    assert m.triangle_count > 0


@pytest.mark.parametrize("dtype,value", [(np.int64, 2**63 - 1), (np.uint64, 2**64 - 1), (np.int64, 2**40 + 1)])
def test_integers_without_a_float32_name_the_sample(dtype, value):
    a = np.zeros((3, 3, 3), dtype)
    a[2, 1, 0] = value
    with pytest.raises(ValueError, match=rf"sample \(2, 1, 0\) = {value} .*no exact float32"):
        vkiso.extract(a, 0.5, device="cpu")


@pytest.mark.skipif(os.environ.get("VKISO_SANITIZED") == "1", reason="timing; the sanitized build is ~10x slower")
def test_ctrl_c_stops_compare_within_a_fraction_of_a_second():
    field = vkiso.sample_object("sphere:r=40", 96)
    a = vkiso.extract(field, 0.0, device="cpu")
    b = vkiso.extract(field, 0.5, device="cpu")
    # ~1e8 samples each way: minutes on two cores, uninterrupted.
    density = 1e8 / vkiso.measure(a)["area"]
    sent = {}

    def interrupt():
        time.sleep(1.0)
        sent["at"] = time.monotonic()
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        vkiso.compare(a, b, samples_per_area=density)
    assert time.monotonic() - sent["at"] < 1.0
