"""Label maps (issue 28): vkiso.extract_labels returns {label: Mesh}; on AAL
(Debian's mricron-data) its triangle counts are VTK's vtkDiscreteFlyingEdges3D's
label by label (shared_faces=False: exactly; shared_faces=True: but where a
face is cut the other way so that neighbours coincide, which is explained in
docs/labels.md and printed here)."""

import os

import numpy as np
import pytest

import vkiso

AAL = "/usr/share/mricron/templates/aal.nii.gz"


def two_boxes():
    a = np.zeros((12, 12, 16), np.uint8)  # z, y, x
    a[2:10, 2:10, 2:8] = 1
    a[2:10, 2:10, 8:14] = 2
    return a


def test_labels_give_a_dict_of_closed_meshes():
    a = two_boxes()
    meshes = vkiso.extract_labels(a, spacing=(0.5, 1, 2), origin=(1, 2, 3))
    assert sorted(meshes) == [1, 2]
    assert vkiso.labels_present(a) == [0, 1, 2]
    for label, m in meshes.items():
        assert isinstance(m, vkiso.Mesh)
        assert m.triangle_count > 0
        figures = vkiso.measure(m)
        assert figures["closed"]
        # 6 x 8 x 8 voxels of 0.5 x 1 x 2, less the corners the surface cuts
        voxels = 6 * 8 * 8 * 1.0
        assert 0.9 * voxels < figures["volume_above_iso"] < voxels
    ref = vkiso.extract_labels(a, device="reference")
    for label in meshes:
        m, r = vkiso.extract_labels(a, [label])[label], ref[label]
        assert m.positions.tobytes() == r.positions.tobytes()
        assert m.triangles.tobytes() == r.triangles.tobytes()
        assert m.normals.tobytes() == r.normals.tobytes()


def test_every_integer_dtype_and_whole_floats_agree():
    a = two_boxes()
    want = vkiso.extract_labels(a)
    for dt in (np.int8, np.uint16, np.int16, np.int32, np.int64, np.float32, np.float64, bool):
        got = vkiso.extract_labels(a.astype(dt) if dt is not bool else (a == 1))
        labels = [1] if dt is bool else [1, 2]
        assert sorted(got) == labels
        for label in labels:
            if dt is not bool:
                assert got[label].triangles.tobytes() == want[label].triangles.tobytes()


def test_refusals():
    a = two_boxes().astype(np.float32)
    a[3, 4, 5] = 1.5
    with pytest.raises(vkiso.Error, match="not a whole number"):
        vkiso.extract_labels(a)
    with pytest.raises(vkiso.Error, match="not in the volume"):
        vkiso.extract_labels(two_boxes(), [1, 7])
    with pytest.raises(vkiso.Error, match="unknown device"):
        vkiso.extract_labels(two_boxes(), device="gpu-ish")
    with pytest.raises(ValueError):
        vkiso.extract_labels(two_boxes(), [])


def test_lavapipe_gives_the_cpu_bytes():
    rng = np.random.default_rng(7)
    a = rng.integers(0, 5, size=(18, 15, 12)).astype(np.int16) * 3 - 2
    for shared in (True, False):
        cpu = vkiso.extract_labels(a, shared_faces=shared, spacing=(0.5, 1, 2))
        gpu = vkiso.extract_labels(a, shared_faces=shared, spacing=(0.5, 1, 2), device="lavapipe")
        assert sorted(gpu) == sorted(cpu)
        for label, mesh in cpu.items():
            assert gpu[label].device.startswith("lavapipe")
            assert gpu[label].positions.tobytes() == mesh.positions.tobytes()
            assert gpu[label].normals.tobytes() == mesh.normals.tobytes()
            assert gpu[label].triangles.tobytes() == mesh.triangles.tobytes()


def vtk_counts(a, labels):
    vtk = pytest.importorskip("vtk")
    from vtk.util import numpy_support as ns

    img = vtk.vtkImageData()
    img.SetDimensions(a.shape[2], a.shape[1], a.shape[0])
    img.GetPointData().SetScalars(ns.numpy_to_vtk(a.ravel(), deep=1))
    f = vtk.vtkDiscreteFlyingEdges3D()
    f.SetInputData(img)
    f.ComputeNormalsOff()
    f.ComputeGradientsOff()
    f.ComputeScalarsOn()
    for i, label in enumerate(labels):
        f.SetValue(i, label)
    f.Update()
    out = f.GetOutput()
    scalars = ns.vtk_to_numpy(out.GetPointData().GetScalars())
    polys = ns.vtk_to_numpy(out.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    per = np.bincount(scalars[polys[:, 0]].astype(np.int64), minlength=max(labels) + 1)
    return {label: int(per[label]) for label in labels}


@pytest.mark.skipif(not os.path.exists(AAL), reason=f"{AAL} is absent (Debian package mricron-data)")
def test_aal_triangle_counts_are_vtk_discrete_flying_edges():
    a = vkiso.read_volume(AAL)[0]
    labels = [int(x) for x in np.unique(a) if x != 0]
    assert len(labels) == 116
    want = vtk_counts(a, labels)
    own = vkiso.extract_labels(a, shared_faces=False)
    assert {label: m.triangle_count for label, m in own.items()} == want
    shared = vkiso.extract_labels(a)
    diff = {label: shared[label].triangle_count - want[label] for label in labels
            if shared[label].triangle_count != want[label]}
    print(f"AAL, shared faces: {len(diff)} of 116 labels differ from VTK's counts: {diff}")
    # Each face cut the other way turns one loop of the cell into two or two
    # into one: two triangles more or fewer in each of its two cells.
    assert all(d % 2 == 0 for d in diff.values())
    assert sum(abs(d) for d in diff.values()) < 1e-3 * sum(want.values())
