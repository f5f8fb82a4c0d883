"""Shared by the module's tests: the CLI to compare with, PLY parsing, the
ch2 scan, and test volumes of every sample type."""

import os
import shutil
import subprocess

import numpy as np
import pytest

CH2 = "/usr/share/mricron/templates/ch2.nii.gz"
SANITIZED = os.environ.get("VKISO_SANITIZED") == "1"


@pytest.fixture(scope="session")
def cli():
    """The vkiso binary: $VKISO_CLI (ctest sets it), else `vkiso` on PATH."""
    path = os.environ.get("VKISO_CLI") or shutil.which("vkiso")
    if not path:
        pytest.fail("VKISO_CLI is not set and no vkiso on PATH (run the tests through ctest)")
    return path


def run_cli(cli, *args):
    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"vkiso {' '.join(map(str, args))} failed: {r.stderr.strip()}")
    return r.stdout


def read_ply(path):
    """positions, normals, triangles of a PLY as vkiso writes it (SPEC §7):
    binary little-endian, float x y z nx ny nz, list uchar uint faces."""
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert header[1] == "format binary_little_endian 1.0", header
    nv = nf = None
    for line in header:
        if line.startswith("element vertex "):
            nv = int(line.split()[2])
        if line.startswith("element face "):
            nf = int(line.split()[2])
    vertices = np.frombuffer(data, dtype="<f4", count=6 * nv, offset=end).reshape(nv, 6)
    faces = np.frombuffer(data, dtype=[("n", "u1"), ("i", "<u4", 3)], count=nf, offset=end + 24 * nv)
    assert (faces["n"] == 3).all()
    assert end + 24 * nv + 13 * nf == len(data), "trailing bytes after the faces"
    return vertices[:, :3], vertices[:, 3:], faces["i"]


def typed_volume(dtype, shape=(13, 17, 20), seed=1):
    """A smooth field plus noise in the range of `dtype`, [z, y, x], with
    many samples exactly on integer iso-values (degenerate triangles)."""
    rng = np.random.default_rng(seed)
    z, y, x = np.meshgrid(*(np.arange(n, dtype=np.float64) for n in shape), indexing="ij")
    r = np.sqrt(((x - shape[2] / 2) / 7) ** 2 + ((y - shape[1] / 2) / 6) ** 2 + ((z - shape[0] / 2) / 5) ** 2)
    field = 1.0 - r + 0.15 * rng.standard_normal(shape)  # about -1.5 .. 1.5, 0 near the ellipsoid
    dt = np.dtype(dtype)
    if dt.kind == "f":
        return field.astype(dt), 0.0
    info = np.iinfo(dt)
    lo, hi = max(info.min, -20000), min(info.max, 20000)
    scaled = np.round((field + 1.5) / 3.0 * (hi - lo) + lo)
    return np.clip(scaled, lo, hi).astype(dt), float(np.round((lo + hi) / 2))
