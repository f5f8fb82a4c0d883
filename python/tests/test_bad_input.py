"""Bad input raises a Python exception with a clear message, never a crash."""

import numpy as np
import pytest

import vkiso


def field(shape=(8, 9, 10)):
    return np.random.default_rng(0).standard_normal(shape).astype(np.float32)


def test_two_dimensional_array():
    with pytest.raises(ValueError, match="3-D array.*2-D"):
        vkiso.extract(np.zeros((4, 4), np.float32), 0.5, device="cpu")
    with pytest.raises(ValueError, match="3D"):
        vkiso.marching_cubes(np.zeros((4, 4), np.float32), 0.5, device="cpu")


def test_non_contiguous_array():
    a = field((8, 9, 20))[:, :, ::2]
    with pytest.raises(vkiso.Error, match="not C-contiguous.*ascontiguousarray"):
        vkiso.extract(a, 0.0, device="cpu")
    with pytest.raises(vkiso.Error, match="not Fortran-contiguous.*asfortranarray"):
        vkiso.extract(field(), 0.0, device="cpu", order="xyz")
    # Copied explicitly, it works; marching_cubes copies like scikit-image.
    assert vkiso.extract(np.ascontiguousarray(a), 0.0, device="cpu").triangle_count > 0
    assert len(vkiso.marching_cubes(a, 0.0, device="cpu")[1]) > 0


def test_nan_names_the_sample():
    a = field()
    a[3, 2, 1] = np.nan  # z = 3, y = 2, x = 1
    with pytest.raises(vkiso.Error, match=r"\(1, 2, 3\).*NaN"):
        vkiso.extract(a, 0.0, device="cpu")
    a[3, 2, 1] = np.inf
    with pytest.raises(ValueError, match="infinite"):
        vkiso.extract(a, 0.0, device="cpu")


def test_unknown_method_and_device_and_order():
    with pytest.raises(vkiso.Error, match="unknown method 'mc34'; expected mc, mt5, mt6, ccl or mc33"):
        vkiso.extract(field(), 0.0, method="mc34", device="cpu")
    with pytest.raises(ValueError, match="method should be one of"):
        vkiso.marching_cubes(field(), 0.0, method="mc34", device="cpu")
    with pytest.raises(vkiso.Error):
        vkiso.extract(field(), 0.0, device="no-such-device")
    with pytest.raises(ValueError, match='order must be "zyx" or "xyz"'):
        vkiso.extract(field(), 0.0, device="cpu", order="yxz")


def test_bad_iso_spacing_shape_and_dtype():
    with pytest.raises(vkiso.Error, match="iso value must be finite"):
        vkiso.extract(field(), float("nan"), device="cpu")
    with pytest.raises(vkiso.Error, match="spacing"):
        vkiso.extract(field(), 0.0, spacing=(1, 0, 1), device="cpu")
    with pytest.raises(ValueError, match="three values"):
        vkiso.extract(field(), 0.0, spacing=(1, 1), device="cpu")
    with pytest.raises(vkiso.Error):
        vkiso.extract(np.zeros((1, 5, 5), np.float32), 0.0, device="cpu")
    with pytest.raises(TypeError, match="complex"):
        vkiso.extract(np.zeros((3, 3, 3), np.complex64), 0.0, device="cpu")
    with pytest.raises(ValueError, match="no exact float32"):
        vkiso.extract(np.full((3, 3, 3), 2**24 + 1, np.int64), 0.0, device="cpu")
    with pytest.raises(ValueError, match="beyond float32"):
        vkiso.extract(np.full((3, 3, 3), 1e300), 0.0, device="cpu")
    with pytest.raises(ValueError, match="within volume data range"):
        vkiso.marching_cubes(field(), 100.0, device="cpu")
    with pytest.raises(ValueError, match="mask"):
        vkiso.marching_cubes(field(), 0.0, method="ccl", mask=np.ones((8, 9, 10), bool), device="cpu")


def test_missing_file_and_bad_mesh():
    with pytest.raises(vkiso.Error, match="no-such.nii"):
        vkiso.read_volume("/nonexistent/no-such.nii")
    with pytest.raises(ValueError, match="names vertex 7 of 3"):
        vkiso.Mesh(np.zeros((3, 3), np.float32), np.array([[0, 1, 7]]))
