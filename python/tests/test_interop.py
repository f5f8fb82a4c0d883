"""Mesh hand-offs (issue 32): to and from VTK, meshio and Open3D, each round
trip byte for byte, VTK's and meshio's sharing the mesh's memory, and each
receiver optional (a clear ImportError naming its Debian package)."""

import gc
import sys

import numpy as np
import pytest
import vkiso


def receiver(module, package):
    return pytest.importorskip(module, reason=f"{module} (Debian {package}) is not installed")


@pytest.fixture(scope="module")
def mesh():
    # An open surface with degenerate triangles as well as a closed one:
    # nothing in a hand-off may depend on a tidy mesh.
    a = np.zeros((9, 10, 11), np.uint8)
    a[1:5, 1:6, 1:7] = 1
    a[2:4, 2:5, 2:6] = 2
    a[6:, 4:, 3:] = 2
    m = vkiso.extract(a, 1, device="cpu")
    assert m.triangle_count > 100 and not vkiso.measure(m)["closed"]
    return m


def same_bytes(a, b):
    assert a == b
    for name in ("positions", "normals", "triangles"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name


def address(array):
    return array.__array_interface__["data"][0]


# --- VTK --------------------------------------------------------------------

def test_vtk_round_trip_shares_the_mesh_memory(mesh):
    receiver("vtkmodules", "python3-vtk9")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    pd = mesh.to_vtk()
    assert type(pd).__name__ == "vtkPolyData"
    assert (pd.GetNumberOfPoints(), pd.GetNumberOfCells()) == (mesh.vertex_count, mesh.triangle_count)
    points = vtk_to_numpy(pd.GetPoints().GetData())
    connectivity = vtk_to_numpy(pd.GetPolys().GetConnectivityArray())
    normals = vtk_to_numpy(pd.GetPointData().GetNormals())
    assert address(points) == address(mesh.positions), "points are the mesh's memory"
    assert address(connectivity) == address(mesh.triangles), "connectivity is the mesh's memory"
    assert address(normals) == address(mesh.normals)
    same_bytes(vkiso.Mesh.from_vtk(pd), mesh)


def test_vtk_keeps_the_mesh_alive():
    receiver("vtkmodules", "python3-vtk9")
    m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    expected = m.positions.copy()
    pd = m.to_vtk()
    del m
    gc.collect()
    vkiso.extract(vkiso.sample_object("sphere:r=12", grid=32), 0.0, device="cpu")  # reuses freed memory, if any
    assert vkiso.Mesh.from_vtk(pd).positions.tobytes() == expected.tobytes()


def test_vtk_filters_take_the_polydata(mesh):
    receiver("vtkmodules", "python3-vtk9")
    from vtkmodules.vtkFiltersCore import vtkTriangleFilter
    f = vtkTriangleFilter()
    f.SetInputData(mesh.to_vtk())
    f.Update()
    same_bytes(vkiso.Mesh.from_vtk(f.GetOutput()), mesh)


def test_from_vtk_refuses_what_is_no_triangle_mesh():
    receiver("vtkmodules", "python3-vtk9")
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkFiltersSources import vtkCubeSource, vtkLineSource
    cube = vtkCubeSource()
    cube.Update()
    with pytest.raises(ValueError, match="polygon 0 has 4 points.*vtkTriangleFilter"):
        vkiso.Mesh.from_vtk(cube.GetOutput())
    line = vtkLineSource()
    line.Update()
    with pytest.raises(ValueError, match="1 line cell"):
        vkiso.Mesh.from_vtk(line.GetOutput())
    with pytest.raises(TypeError, match="expected a vtkPolyData, got vtkImageData"):
        vkiso.Mesh.from_vtk(vtkImageData())
    with pytest.raises(TypeError, match="expected a vtkPolyData, got list"):
        vkiso.Mesh.from_vtk([])


# --- meshio -----------------------------------------------------------------

def test_meshio_round_trip_shares_the_mesh_memory(mesh):
    meshio = receiver("meshio", "python3-meshio")
    mm = mesh.to_meshio()
    assert isinstance(mm, meshio.Mesh)
    assert address(mm.points) == address(mesh.positions)
    assert address(mm.cells[0].data) == address(mesh.triangles)
    assert address(mm.point_data["Normals"]) == address(mesh.normals)
    same_bytes(vkiso.Mesh.from_meshio(mm), mesh)


def test_meshio_round_trip_through_a_file(mesh, tmp_path):
    meshio = receiver("meshio", "python3-meshio")
    path = tmp_path / "m.vtu"
    meshio.write(path, mesh.to_meshio())
    same_bytes(vkiso.Mesh.from_meshio(meshio.read(path)), mesh)


def test_from_meshio_refuses_other_cells():
    meshio = receiver("meshio", "python3-meshio")
    quad = meshio.Mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [("quad", [[0, 1, 2, 3]])])
    with pytest.raises(ValueError, match="1 'quad' cells"):
        vkiso.Mesh.from_meshio(quad)
    bad = meshio.Mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0]], [("triangle", [[0, 1, 3]])])
    with pytest.raises(ValueError, match="triangle 0 names vertex 3 of 3"):
        vkiso.Mesh.from_meshio(bad)


# --- Open3D -----------------------------------------------------------------

def test_open3d_round_trip(mesh):
    o3d = receiver("open3d", "python3-open3d")
    tm = mesh.to_open3d()
    assert isinstance(tm, o3d.geometry.TriangleMesh)
    assert np.array_equal(np.asarray(tm.vertices), mesh.positions.astype(np.float64))
    assert np.array_equal(np.asarray(tm.triangles), mesh.triangles.astype(np.int32))
    assert np.array_equal(np.asarray(tm.vertex_normals), mesh.normals.astype(np.float64))
    same_bytes(vkiso.Mesh.from_open3d(tm), mesh)


def test_open3d_without_normals():
    o3d = receiver("open3d", "python3-open3d")
    box = o3d.geometry.TriangleMesh.create_box(1.0, 2.0, 3.0)
    m = vkiso.Mesh.from_open3d(box)
    assert m.triangle_count == 12 and not m.normals.any()
    assert np.array_equal(m.positions, np.asarray(box.vertices, np.float32))
    with pytest.raises(TypeError, match="expected an open3d.geometry.TriangleMesh, got PointCloud"):
        vkiso.Mesh.from_open3d(o3d.geometry.PointCloud())


# --- each receiver optional -------------------------------------------------

@pytest.mark.parametrize("call, module, package", [
    (lambda m: m.to_vtk(), "vtkmodules.util.numpy_support", "python3-vtk9"),
    (lambda m: vkiso.Mesh.from_vtk(None), "vtkmodules.util.numpy_support", "python3-vtk9"),
    (lambda m: m.to_meshio(), "meshio", "python3-meshio"),
    (lambda m: vkiso.Mesh.from_meshio(None), "meshio", "python3-meshio"),
    (lambda m: m.to_open3d(), "open3d", "python3-open3d"),
    (lambda m: vkiso.Mesh.from_open3d(None), "open3d", "python3-open3d"),
])
def test_a_missing_receiver_names_its_debian_package(mesh, monkeypatch, call, module, package):
    monkeypatch.setitem(sys.modules, module, None)  # import raises ImportError, as if absent
    with pytest.raises(ImportError, match=f"apt-get install {package}"):
        call(mesh)


def test_importing_vkiso_imports_no_receiver():
    import subprocess
    code = ("import sys, vkiso; loaded = [m for m in ('vtkmodules', 'meshio', 'open3d') if m in sys.modules]; "
            "print(loaded); sys.exit(1 if loaded else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize("name, module, package", [
    ("vtk", "vtkmodules", "python3-vtk9"), ("meshio", "meshio", "python3-meshio"),
    ("open3d", "open3d", "python3-open3d")])
def test_an_empty_mesh_round_trips(name, module, package):
    receiver(module, package)
    empty = vkiso.extract(np.zeros((4, 4, 4), np.float32), 0.5, device="cpu")
    assert empty.vertex_count == 0
    same_bytes(getattr(vkiso.Mesh, "from_" + name)(getattr(empty, "to_" + name)()), empty)
