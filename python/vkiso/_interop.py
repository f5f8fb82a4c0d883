"""Mesh hand-offs to and from VTK, meshio and Open3D (issue 32): the methods
Mesh.to_vtk/to_meshio/to_open3d and Mesh.from_vtk/from_meshio/from_open3d,
attached to vkiso.Mesh by vkiso/__init__.py, which documents them.

Each receiver is optional: it is imported when its method is called, never
when vkiso is, and its absence raises ImportError naming the Debian package.
A hand-off shares the mesh's memory where the receiver can hold it (VTK's
arrays and meshio's are views; the mesh stays alive while they do); Open3D
keeps float64 and int32 Eigen vectors of its own, so it gets copies. A Mesh
owns its vectors, so from_* always copies (through Mesh(...), which checks
indices and values).
"""

import importlib

import numpy as np

from . import _vkiso

_DEBIAN = {"vtk": "python3-vtk9", "meshio": "python3-meshio", "open3d": "python3-open3d"}


def _need(module, receiver, caller):
    """`module` imported, or ImportError naming the Debian package."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        package = _DEBIAN[receiver]
        raise ImportError(f"{caller} needs {receiver} ({module} did not import: {e}); on Debian: "
                          f"apt-get install {package}") from e


def _normals_or_none(normals, n, what):
    if normals is None:
        return None
    a = np.asarray(normals)
    if a.shape != (n, 3):
        raise ValueError(f"{what}: normals of shape {a.shape} for {n} points (expected {n} x 3)")
    return a


# --- VTK ------------------------------------------------------------------

def to_vtk(mesh):
    ns = _need("vtkmodules.util.numpy_support", "vtk", "Mesh.to_vtk")
    core = _need("vtkmodules.vtkCommonCore", "vtk", "Mesh.to_vtk")
    dm = _need("vtkmodules.vtkCommonDataModel", "vtk", "Mesh.to_vtk")
    points = core.vtkPoints()
    # deep=False: the vtkFloatArray points at the mesh's memory and holds the
    # view (and so the mesh) alive; VTK does not write into a filter's input.
    points.SetData(ns.numpy_to_vtk(mesh.positions, deep=False))
    if mesh.vertex_count >= 2**31:
        connectivity = ns.numpy_to_vtk(mesh.triangles.astype(np.int64).reshape(-1), deep=True)
        offsets = ns.numpy_to_vtk(np.arange(0, 3 * mesh.triangle_count + 1, 3, dtype=np.int64), deep=True)
    else:
        # VTK 9's cells are offsets plus connectivity, int32 or int64: the
        # uint32 indices, all below 2**31, are the same bytes as int32, so
        # the connectivity is shared too; the offsets (0, 3, 6, ...) are new.
        connectivity = ns.numpy_to_vtk(mesh.triangles.view(np.int32).reshape(-1), deep=False)
        offsets = ns.numpy_to_vtk(np.arange(0, 3 * mesh.triangle_count + 1, 3, dtype=np.int32), deep=True)
    cells = dm.vtkCellArray()
    if not cells.SetData(offsets, connectivity):
        raise _vkiso.Error("Mesh.to_vtk: vtkCellArray refused the triangles")
    polydata = dm.vtkPolyData()
    polydata.SetPoints(points)
    polydata.SetPolys(cells)
    normals = ns.numpy_to_vtk(mesh.normals, deep=False)
    normals.SetName("Normals")
    polydata.GetPointData().SetNormals(normals)
    return polydata


def from_vtk(polydata):
    ns = _need("vtkmodules.util.numpy_support", "vtk", "Mesh.from_vtk")
    if not (hasattr(polydata, "IsA") and polydata.IsA("vtkPolyData")):
        kind = polydata.GetClassName() if hasattr(polydata, "GetClassName") else type(polydata).__name__
        raise TypeError(f"Mesh.from_vtk: expected a vtkPolyData, got {kind} (vtkGeometryFilter makes one of "
                        "a dataset's surface)")
    for what, count in (("vertex", polydata.GetNumberOfVerts()), ("line", polydata.GetNumberOfLines()),
                        ("strip", polydata.GetNumberOfStrips())):
        if count:
            raise ValueError(f"Mesh.from_vtk: the polydata has {count} {what} cell(s); a vkiso.Mesh holds "
                             "triangles only (vtkTriangleFilter turns strips and polygons into triangles)")
    if polydata.GetPoints() is None:
        return _vkiso.Mesh(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32))
    positions = ns.vtk_to_numpy(polydata.GetPoints().GetData())
    polys = polydata.GetPolys()
    offsets = ns.vtk_to_numpy(polys.GetOffsetsArray())
    sizes = np.diff(offsets)
    if (sizes != 3).any():
        bad = int(np.argmax(sizes != 3))
        raise ValueError(f"Mesh.from_vtk: polygon {bad} has {int(sizes[bad])} points; a vkiso.Mesh holds "
                         "triangles only (vtkTriangleFilter splits polygons)")
    triangles = ns.vtk_to_numpy(polys.GetConnectivityArray()).reshape(-1, 3)
    vtk_normals = polydata.GetPointData().GetNormals()
    normals = None if vtk_normals is None else _normals_or_none(ns.vtk_to_numpy(vtk_normals), len(positions),
                                                                "Mesh.from_vtk")
    return _vkiso.Mesh(positions, triangles, normals)


# --- meshio ---------------------------------------------------------------

def to_meshio(mesh):
    meshio = _need("meshio", "meshio", "Mesh.to_meshio")
    # meshio.Mesh keeps the arrays it is given (np.asarray): the read-only
    # views of the mesh's memory, no copy.
    return meshio.Mesh(mesh.positions, [("triangle", mesh.triangles)], point_data={"Normals": mesh.normals})


def from_meshio(m):
    _need("meshio", "meshio", "Mesh.from_meshio")
    blocks = []
    for block in m.cells:
        if block.type != "triangle":
            raise ValueError(f"Mesh.from_meshio: a cell block of {len(block.data)} {block.type!r} cells; a "
                             "vkiso.Mesh holds triangles only")
        blocks.append(np.asarray(block.data))
    triangles = np.concatenate(blocks) if blocks else np.zeros((0, 3), np.int64)
    normals = None
    for key in ("Normals", "normals"):
        if key in m.point_data:
            normals = _normals_or_none(m.point_data[key], len(m.points), "Mesh.from_meshio")
            break
    return _vkiso.Mesh(np.asarray(m.points), triangles, normals)


# --- Open3D ---------------------------------------------------------------

def to_open3d(mesh):
    o3d = _need("open3d", "open3d", "Mesh.to_open3d")
    # Open3D's TriangleMesh holds std::vector<Eigen::Vector3d / Vector3i>:
    # float64 and int32 copies, whatever it is given.
    out = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(mesh.positions.astype(np.float64)),
                                    o3d.utility.Vector3iVector(mesh.triangles.astype(np.int32)))
    out.vertex_normals = o3d.utility.Vector3dVector(mesh.normals.astype(np.float64))
    return out


def from_open3d(tm):
    o3d = _need("open3d", "open3d", "Mesh.from_open3d")
    if not isinstance(tm, o3d.geometry.TriangleMesh):
        raise TypeError(f"Mesh.from_open3d: expected an open3d.geometry.TriangleMesh, got {type(tm).__name__}")
    positions = np.asarray(tm.vertices)
    normals = np.asarray(tm.vertex_normals) if tm.has_vertex_normals() else None
    return _vkiso.Mesh(positions, np.asarray(tm.triangles), _normals_or_none(normals, len(positions),
                                                                             "Mesh.from_open3d"))
