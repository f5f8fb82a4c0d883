"""vkiso.extract on an array gives the CLI's mesh for the same samples byte
for byte (positions, normals, triangles), for every method and sample type:
the array is written raw, `vkiso extract RAW --raw-type T` writes a PLY, and
its three arrays are compared with the module's."""

import numpy as np
import pytest

import vkiso
from conftest import read_ply, run_cli, typed_volume

TYPES = {"u8": np.uint8, "i8": np.int8, "u16": np.uint16, "i16": np.int16, "f32": np.float32}
SPACING = (0.5, 1.25, 2.0)  # (x, y, z): unequal, so a swapped axis shows


def cli_mesh(cli, tmp_path, a, raw_type, iso, method, drop=False):
    raw = tmp_path / "volume.raw"
    a.astype(a.dtype.newbyteorder("<")).tofile(raw)  # the CLI reads little-endian raw
    out = tmp_path / f"cli-{method}.ply"
    nz, ny, nx = a.shape
    args = ["extract", raw, "--inside", "below", "--raw-dims", f"{nx},{ny},{nz}", "--raw-type", raw_type, "--spacing",
            ",".join(map(str, SPACING)), "--iso", repr(iso), "--method", method, "--device", "cpu", "-q", "-o", out]
    if drop:
        args.append("--drop-degenerate")
    run_cli(cli, *args)
    return read_ply(out)


def assert_same_bytes(mesh, ply):
    positions, normals, triangles = ply
    assert mesh.positions.dtype == np.float32 and mesh.normals.dtype == np.float32
    assert mesh.triangles.dtype == np.uint32
    assert mesh.positions.shape == positions.shape and mesh.triangles.shape == triangles.shape
    assert mesh.positions.tobytes() == positions.astype("=f4").tobytes()
    assert mesh.normals.tobytes() == normals.astype("=f4").tobytes()
    assert mesh.triangles.tobytes() == triangles.astype("=u4").tobytes()


@pytest.mark.parametrize("method", vkiso.methods)
@pytest.mark.parametrize("raw_type", TYPES)
def test_extract_equals_cli(cli, tmp_path, raw_type, method):
    a, iso = typed_volume(TYPES[raw_type])
    mesh = vkiso.extract(a, iso, method=method, spacing=SPACING, device="cpu")
    assert mesh.triangle_count > 100, "the test volume should cut many cells"
    assert_same_bytes(mesh, cli_mesh(cli, tmp_path, a, raw_type, iso, method))
    # The same samples as a[x, y, z] in Fortran order: the same mesh.
    assert vkiso.extract(np.asfortranarray(a.T), iso, method=method, spacing=SPACING, device="cpu",
                         order="xyz") == mesh


@pytest.mark.parametrize("method", vkiso.methods)
def test_drop_degenerate_equals_cli(cli, tmp_path, method):
    a, iso = typed_volume(np.int16)
    a[::3, ::2, ::2] = int(iso)  # samples on the iso: zero-area triangles to drop
    mesh = vkiso.extract(a, iso, method=method, spacing=SPACING, device="cpu", drop_degenerate=True)
    assert_same_bytes(mesh, cli_mesh(cli, tmp_path, a, "i16", iso, method, drop=True))
    full = vkiso.extract(a, iso, method=method, spacing=SPACING, device="cpu")
    assert full.triangle_count > mesh.triangle_count


def test_paper_object_equals_cli(cli, tmp_path):
    """sample_object gives `--object`'s samples: the same mesh as the CLI's."""
    out = tmp_path / "torus.ply"
    run_cli(cli, "extract", "--object", "torus:c=20,a=8", "--grid", "48,40,32", "--method", "ccl", "--device", "cpu",
            "-q", "-o", out)
    a = vkiso.sample_object("torus:c=20,a=8", grid=(48, 40, 32))
    assert a.shape == (32, 40, 48)
    assert_same_bytes(vkiso.extract(a, 0.0, method="ccl", device="cpu"), read_ply(out))
