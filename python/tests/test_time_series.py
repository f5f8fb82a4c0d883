"""read_volume on a time series (issue 28): volume=t reads volume t of a 4-D
NIfTI; without it the file is refused, naming T."""
import struct

import numpy as np
import pytest

import vkiso


def write_nifti_4d(path, frames):
    """frames: a float32 array [t, z, y, x], written as one 4-D NIfTI-1."""
    t, nz, ny, nx = frames.shape
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 4, nx, ny, nz, t, 1, 1, 1)
    struct.pack_into("<hh", h, 70, 16, 32)  # float32
    struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
    struct.pack_into("<f", h, 108, 352)
    h[344:348] = b"n+1\0"
    path.write_bytes(bytes(h) + np.ascontiguousarray(frames, dtype="<f4").tobytes())


def test_volume_t_reads_that_volume(tmp_path):
    rng = np.random.default_rng(3)
    frames = rng.random((3, 4, 5, 6), dtype=np.float32)
    p = tmp_path / "s.nii"
    write_nifti_4d(p, frames)
    for t in range(3):
        array, spacing, origin, affine = vkiso.read_volume(p, volume=t)
        assert array.shape == (4, 5, 6)
        np.testing.assert_array_equal(array, frames[t])
    with pytest.raises(vkiso.Error, match=r"3 volumes.*volume=T"):
        vkiso.read_volume(p)
    with pytest.raises(vkiso.Error, match=r"0 to 2"):
        vkiso.read_volume(p, volume=3)
    with pytest.raises(ValueError):
        vkiso.read_volume(p, volume=-1)
