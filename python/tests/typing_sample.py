"""A user's script that calls every public function and method of vkiso, for
`mypy --strict` over the stubs (vkiso/__init__.pyi) and to run as it is:
test_stubs.py runs it and checks that it names every public name.
Its argument: a scratch folder."""

from __future__ import annotations

import os
import sys

import numpy as np
import numpy.typing as npt

import vkiso


class Bar:
    """A tqdm-like progress object (tqdm itself has no type information)."""

    def __init__(self) -> None:
        self.n = 0
        self.descriptions: list[str] = []

    def update(self, n: int = 1) -> None:
        self.n += n

    def set_description(self, desc: str | None = None, refresh: bool = True) -> None:
        self.descriptions.append(desc or "")


def main(folder: str) -> int:
    stages: list[tuple[str, float | None]] = []

    def progress(stage: str, fraction: float | None) -> None:
        stages.append((stage, fraction))

    field: npt.NDArray[np.float32] = vkiso.sample_object("sphere:r=10", grid=32)
    mesh: vkiso.Mesh = vkiso.extract(field, 0.0, method=vkiso.methods[0], device="cpu", progress=progress)
    positions: npt.NDArray[np.float32] = mesh.positions
    normals: npt.NDArray[np.float32] = mesh.normals
    triangles: npt.NDArray[np.uint32] = mesh.triangles
    assert positions.shape == normals.shape and triangles.shape == (mesh.triangle_count, 3)
    assert mesh.vertex_count == len(positions) and mesh.device == "cpu" and mesh.fallback == ""
    assert mesh.seconds >= mesh.setup_seconds >= 0.0 and mesh.notes == []

    path = os.path.join(folder, "sample.ply")
    bar = Bar()
    mesh.save(path, progress=bar)
    again: vkiso.Mesh = vkiso.read_mesh(path, progress=progress)
    assert again == mesh and bar.n == 100

    ch2, spacing, origin, affine = vkiso.read_volume("/usr/share/mricron/templates/ch2.nii.gz", progress=progress)
    assert ch2.dtype == np.uint8 and ch2.shape == (181, 217, 181) and len(affine) == 4
    ex = vkiso.Extractor("cpu")
    ex.prepare("mc", np.float32)
    resident: vkiso.ResidentVolume = ex.upload(field, spacing=spacing, origin=origin)
    assert resident.dims == (32, 32, 32) and resident.dtype == np.float32 and resident.device_bytes >= 0
    assert resident.spacing == spacing and resident.origin == origin and len(resident.frame) == 4
    assert resident.extract(0.0, progress=progress) == ex.extract(resident, 0.0) == ex.extract(field, 0.0, spacing=spacing, origin=origin)
    assert ex.device == "cpu" and ex.fallback == "" and ex.setup_seconds >= 0.0

    labels = np.zeros((8, 8, 8), np.uint8)
    labels[2:6, 2:6, 2:6] = 3
    by_label: dict[int, vkiso.Mesh] = vkiso.extract_labels(labels, "all", progress=progress)
    assert vkiso.labels_present(labels) == [0, 3] and list(by_label) == [3]

    figures = vkiso.measure(mesh)
    assert figures["closed"] is True
    distances = vkiso.compare(mesh, again, progress=progress)
    assert float(distances["hausdorff"]) < 1e-9
    acmr, atvr = vkiso.vertex_cache_figures(mesh)
    assert acmr > 0.0 and atvr > 0.0
    assert all(isinstance(d["name"], str) for d in vkiso.devices())

    smoothed, info = mesh.postprocess(smooth_sinc=10, progress=progress)
    assert info["smooth"] == "windowed_sinc"
    bounded, info = mesh.postprocess(decimate=0.5, max_deviation=0.5)
    assert info["decimation_deviation_met"] in (True, False) and bounded.triangle_count > 0
    for m in (mesh.drop_degenerate(), mesh.keep_largest_component(), mesh.drop_small_components(1),
              mesh.fill_cavities(), mesh.clean_smooth_decimate(0.5), smoothed):
        assert m.triangle_count > 0 and len(m.components()) == 1

    assert vkiso.Mesh.from_vtk(mesh.to_vtk()) == mesh
    assert vkiso.Mesh.from_meshio(mesh.to_meshio()) == mesh
    assert vkiso.Mesh.from_open3d(mesh.to_open3d()) == mesh
    made = vkiso.Mesh(positions.copy(), triangles.astype(np.int64), normals)
    assert made == mesh

    verts, faces, mc_normals, values = vkiso.marching_cubes(field, 0.0, spacing=(1.0, 1.0, 1.0), device="cpu")
    assert verts.dtype == np.float32 and faces.dtype == np.int32 and len(mc_normals) == len(values)

    try:
        vkiso.extract(field, 0.0, method="none")
    except vkiso.Error as e:
        assert isinstance(e, ValueError)
    assert ("extracting (mc)", 1.0) in stages
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
