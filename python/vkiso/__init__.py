"""vkiso: iso-surfaces of 3-D numpy arrays, on the CPU or a Vulkan device.

    import numpy as np, vkiso
    z, y, x = np.mgrid[:64, :64, :64]
    field = np.sqrt((x - 31.5)**2 + (y - 31.5)**2 + (z - 31.5)**2).astype(np.float32)
    mesh = vkiso.extract(field, 25.0, method="mc", device="cpu")
    mesh.positions, mesh.normals, mesh.triangles   # n x 3 float32, n x 3 float32, m x 3 uint32

Axis order. vkiso's grid is x fastest in memory. A C-contiguous numpy array
indexed ``a[z, y, x]`` is exactly that, so ``order="zyx"`` (the default)
reads it in place: the last axis is x. ``order="xyz"`` takes ``a[x, y, z]``
instead, which is x fastest when the array is Fortran-contiguous (nibabel's
arrays, ``np.asfortranarray``, or ``a.T`` of a C array). Either way vkiso's
own figures are (x, y, z): ``spacing`` and ``origin`` of extract(), the
mesh's positions and normals, and what read_volume() returns.
marching_cubes() follows scikit-image instead: its spacing and its vertices
are in the array's axis order.

Sample types. uint8, int8, uint16, int16 and float32 arrays in native byte
order are read in place, never copied; one that is not contiguous in the
chosen order raises (copy it yourself with ``np.ascontiguousarray`` or
``np.asfortranarray``: a silent copy of a large volume is the memory a user
did not expect). Any other dtype is converted, into a new array:

- bool -> uint8 (0 and 1);
- other integers (int32, uint32, int64, ...) -> float32, only where every
  value is exactly a float32 (all are up to 2**24 in magnitude); else
  ValueError, since a rounded sample would move the surface silently;
- other floats (float16, float64, longdouble) -> float32 rounded to nearest,
  as scikit-image does; a finite value beyond float32's range raises
  ValueError;
- byte-swapped arrays of the five types -> the same type, native order;
- anything else (complex, object, strings) raises TypeError.

NaN or infinite samples are refused by vkiso itself (vkiso.Error naming the
first bad sample as (i, j, k) = (x, y, z)).

Errors. vkiso's own failures raise vkiso.Error, with vkiso's one-line
message; it is both a ValueError and a RuntimeError. Checks of Python
arguments raise ValueError or TypeError.

Threads and signals. Every extraction, upload, read, write and measurement
runs in C++ with the GIL released, so other Python threads run meanwhile.
Python handles a signal (Ctrl-C) only between bytecodes, so a KeyboardInterrupt
that arrives during a C++ stage is raised when that stage returns: each call
checks for pending signals before it starts and after each stage (the
extraction, drop_degenerate, a file's read or write), and raises then
instead of carrying on. One stage is one bounded piece of work (an extraction
of ch2 takes ~0.1 s on "cpu"; a Metro comparison is the longest, seconds on
meshes of a million triangles); a stage cannot be stopped halfway without
leaving a device's state undefined.
"""

import numpy as _np

from . import _vkiso
from ._vkiso import Error, Mesh, ResidentVolume, compare, devices, read_mesh

__all__ = [
    "Error", "Mesh", "ResidentVolume", "Extractor", "extract", "marching_cubes", "devices", "read_volume",
    "read_mesh", "measure", "compare", "sample_object", "methods",
]

#: The four methods: Marching Cubes, Marching Tetrahedra (5 and 6 per cell),
#: the Centered Cubic Lattice.
methods = tuple(_vkiso.methods)

_IN_PLACE = (_np.uint8, _np.int8, _np.uint16, _np.int16, _np.float32)


def _layout(order):
    if order == "zyx":
        return "C"
    if order == "xyz":
        return "F"
    raise ValueError(f'order must be "zyx" or "xyz", not {order!r}')


def _as_volume(volume, order):
    """The array vkiso reads: `volume` itself where it can be read in place,
    else a converted copy by the rules of the module's docstring."""
    layout = _layout(order)
    a = volume if isinstance(volume, _np.ndarray) else _np.asarray(volume)
    if a.ndim != 3:
        raise ValueError(f"volume: expected a 3-D array, got a {a.ndim}-D array of shape {a.shape}")
    dt = a.dtype
    if dt.type in _IN_PLACE:
        if dt.isnative:
            return a  # contiguity is checked (and refused with a hint) by the C++ side
        return a.astype(dt.newbyteorder("="), order=layout)
    if dt == _np.bool_:
        return a.astype(_np.uint8, order=layout)
    if dt.kind in "iu":
        f = a.astype(_np.float32, order=layout)
        if a.size and (a.min() < -(1 << 24) or a.max() > (1 << 24)):
            # Beyond 2**24 some integers have no float32; check each one.
            back = f.astype(_np.float64)
            if not (_np.all(_np.abs(back) < 2.0**63) and _np.array_equal(back.astype(dt), a)):
                bad = _np.argwhere(back.astype(dt) != a)[0]
                raise ValueError(f"volume: sample {tuple(int(i) for i in bad)} = {a[tuple(bad)]} of dtype {dt} "
                                 "has no exact float32; convert the array yourself (e.g. scale it)")
        return f
    if dt.kind == "f":
        with _np.errstate(over="ignore", invalid="ignore"):
            f = a.astype(_np.float32, order=layout)
        overflow = ~_np.isfinite(f) & _np.isfinite(a)
        if overflow.any():
            bad = tuple(int(i) for i in _np.argwhere(overflow)[0])
            raise ValueError(f"volume: sample {bad} = {a[bad]!r} is beyond float32's range")
        return f
    raise TypeError(f"volume: dtype {dt} is not supported (integers, floats or bool)")


def _triple(v, what):
    t = tuple(float(x) for x in v)
    if len(t) != 3:
        raise ValueError(f"{what} must have three values, got {len(t)}")
    return t


def extract(volume, iso, method="mc", spacing=(1, 1, 1), origin=(0, 0, 0), device="auto",
            drop_degenerate=False, order="zyx"):
    """The iso-surface of `volume` at `iso` as a vkiso.Mesh.

    `volume`: a 3-D array (see the module's docstring for axis order and
    dtypes). `method`: "mc", "mt5", "mt6" or "ccl". `spacing` and `origin`:
    (x, y, z), world units; a sample's position is origin + spacing * (i, j, k).
    `device`: "cpu" (all cores), "reference" (the one-thread oracle),
    "lavapipe", "gpu", "gpu:K" or "auto" (a real GPU, else lavapipe, else
    "cpu"); each call on a Vulkan device makes its own context, so use an
    Extractor for many. `drop_degenerate`: collapse the zero-area triangles
    that samples equal to the iso make (the mesh stays closed).

    The mesh is vkiso's, byte for byte the CLI's (`vkiso extract`): positions
    (n x 3 float32), unit normals pointing toward increasing values (n x 3
    float32) and counter-clockwise triangles (m x 3 uint32), as views of the
    mesh's own memory. mesh.device, mesh.seconds and mesh.setup_seconds say
    where and how fast it ran.
    """
    a = _as_volume(volume, order)
    return _vkiso.extract(a, float(iso), str(method), _triple(spacing, "spacing"), _triple(origin, "origin"),
                          str(device), bool(drop_degenerate), order)


class Extractor:
    """One device for many extractions: the Vulkan context and pipelines are
    made once, and upload() keeps a volume on the device (samples and their
    min/max structure) for any number of iso-values and methods.

        ex = vkiso.Extractor("auto")
        vol = ex.upload(field)
        meshes = [vol.extract(iso) for iso in (10, 20, 30)]

    `device` as for extract(); "cpu" and "reference" need no Vulkan (upload
    then keeps a copy of the samples). ex.device names the device chosen. One
    Extractor runs one extraction at a time; threads that share it wait.
    """

    def __init__(self, device="auto", validation=False):
        self._ex = _vkiso.Extractor(str(device), bool(validation))

    @property
    def device(self):
        return self._ex.device

    @property
    def fallback(self):
        """For "auto" on the CPU: why no Vulkan device was used."""
        return self._ex.fallback

    @property
    def setup_seconds(self):
        return self._ex.setup_seconds

    def upload(self, volume, spacing=(1, 1, 1), origin=(0, 0, 0), order="zyx"):
        """`volume` resident on this device, as a vkiso.ResidentVolume."""
        return self._ex.upload(_as_volume(volume, order), _triple(spacing, "spacing"), _triple(origin, "origin"),
                               order)

    def prepare(self, method="mc", dtype=_np.float32):
        """Builds the pipelines an extraction of `method` on `dtype` samples
        needs now, rather than during the first one."""
        self._ex.prepare(str(method), _np.dtype(dtype))

    def extract(self, volume, iso, method="mc", spacing=(1, 1, 1), origin=(0, 0, 0), drop_degenerate=False,
                order="zyx"):
        """As vkiso.extract, on this device; `volume` may be a ResidentVolume
        (then spacing, origin and order are the upload's)."""
        if isinstance(volume, ResidentVolume):
            return volume.extract(float(iso), str(method), bool(drop_degenerate))
        return self._ex.extract_array(_as_volume(volume, order), float(iso), str(method),
                                      _triple(spacing, "spacing"), _triple(origin, "origin"),
                                      bool(drop_degenerate), order)


def read_volume(path, order="zyx", raw_dims=None, raw_type=None, raw_spacing=(1, 1, 1), big_endian=False):
    """Reads a NIfTI-1/2 (.nii, .nii.gz), NRRD (.nrrd, .nhdr) or MetaImage
    (.mha, .mhd) file, or a headerless raw one given raw_dims=(x, y, z) and
    raw_type ("u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64").

    Returns (array, spacing, origin): the samples in their own type where it
    is one of the five, else float32 (as `vkiso extract FILE` reads them),
    shaped [z, y, x] (order="zyx") or [x, y, z] (order="xyz", a Fortran-order
    view of the same memory); spacing and origin as (x, y, z) in world units,
    ready for extract(array, iso, spacing=spacing, origin=origin, order=order).
    For marching_cubes on a "zyx" array, pass spacing=spacing[::-1].
    """
    dims = None if raw_dims is None else tuple(int(n) for n in raw_dims)
    return _vkiso.read_volume(str(path), order, dims, "" if raw_type is None else str(raw_type),
                              _triple(raw_spacing, "raw_spacing"), bool(big_endian))


def measure(mesh, object=None, grid=64):
    """`vkiso measure` as a dict: counts (also without degenerate triangles),
    area, closed and its edge counts, and volume_below_iso (the volume a
    closed, consistently oriented mesh bounds; None otherwise). With `object`
    (a paper object, e.g. "sphere:r=25", sampled on `grid`: N or (x, y, z)),
    also P_ERR and the errors against the object's exact area and volume."""
    g = (int(grid),) * 3 if _np.isscalar(grid) else tuple(int(n) for n in grid)
    return _vkiso.measure(mesh, "" if object is None else str(object), g)


def sample_object(spec, grid=64):
    """A paper object (e.g. "torus:c=20,a=8") sampled as `vkiso extract
    --object` samples it, as a float32 array [z, y, x]; grid: N or (x, y, z)."""
    g = (int(grid),) * 3 if _np.isscalar(grid) else tuple(int(n) for n in grid)
    return _vkiso.sample_object(str(spec), g)


_SKIMAGE_METHODS = {"lewiner": "mc", "lorensen": "mc", "_lorensen": "mc"}


def marching_cubes(volume, level=None, *, spacing=(1.0, 1.0, 1.0), gradient_direction="descent", step_size=1,
                   allow_degenerate=True, method="mc", mask=None, device="auto"):
    """scikit-image's ``skimage.measure.marching_cubes``, same signature and
    return, on vkiso: ``verts, faces, normals, values``.

    - verts (V x 3 float32): in the array's axis order, scaled by `spacing`
      (also in the array's axis order), the first sample at 0 (float32 with
      any spacing: scikit-image's become float64 where it scales them);
    - faces (F x 3 int32): wound as scikit-image winds them: with
      "descent", a face's (b - a) x (c - a), in the array's axis frame,
      points toward increasing values; with "ascent", toward decreasing;
    - normals (V x 3 float32): unit, pointing toward decreasing values, as
      scikit-image's do;
    - values (V float32): scikit-image's: for each vertex, the largest range
      (max - min) of the 8 samples of a cell whose triangles use it.

    `level`: None takes the mean of the volume's min and max; one outside
    them raises ValueError, as in scikit-image. `method`: vkiso's "mc",
    "mt5", "mt6" or "ccl"; scikit-image's "lewiner" and "lorensen" give
    vkiso's Marching Cubes (its own crack-free table, not Lewiner's MC33
    triangulation, so counts differ slightly). `step_size` s > 1 extracts the
    array subsampled as a[::s, ::s, ::s] with spacing s times larger (the
    cells scikit-image's steps visit). `allow_degenerate=False` collapses the
    zero-area triangles (vkiso.drop_degenerate: the mesh stays closed).
    `mask` (boolean, the volume's shape): keeps the triangles of the cells
    whose upper corner is True, scikit-image's rule, for "mc", "mt5" and
    "mt6", whose triangles lie in one cell ("ccl"'s cross cells: ValueError).
    `device`: as for vkiso.extract.

    Unlike vkiso.extract, and like scikit-image, a non-contiguous array is
    copied rather than refused. Raises RuntimeError where there is no surface.
    """
    a = _np.asarray(volume)
    if a.ndim != 3:
        raise ValueError(f"Input volume should be a 3D numpy array (got {a.ndim}-D, shape {a.shape}).")
    if min(a.shape) < 2:
        raise ValueError("Input array must be at least 2x2x2.")
    if a.dtype.type in _IN_PLACE and a.dtype.isnative:
        a = _np.ascontiguousarray(a)
    else:
        a = _as_volume(a, "zyx")
    if level is None:
        level = 0.5 * (float(a.min()) + float(a.max()))
    else:
        level = float(level)
        if level < a.min() or level > a.max():
            raise ValueError("Surface level must be within volume data range.")
    spacing = _triple(spacing, "spacing")
    if gradient_direction not in ("descent", "ascent"):
        raise ValueError(f"Incorrect input {gradient_direction} in `gradient_direction`, see docstring.")
    step = int(step_size)
    if step < 1:
        raise ValueError("step_size must be at least one.")
    name = _SKIMAGE_METHODS.get(method, method)
    if name not in methods:
        raise ValueError(f"method should be one of {', '.join(methods)} (vkiso's) or 'lewiner', 'lorensen' "
                         f"(scikit-image's, both vkiso's mc); got {method!r}")
    if mask is not None:
        mask = _np.asarray(mask, dtype=bool)
        if mask.shape != a.shape:
            raise ValueError("volume and mask must have the same shape.")
        if name == "ccl":
            raise ValueError("mask: ccl's tetrahedra join the centres of neighbouring cells, so its triangles "
                             "belong to no one cell; use mc, mt5 or mt6 with a mask")
    if step > 1:
        full_shape = a.shape
        a = _np.ascontiguousarray(a[::step, ::step, ::step])
        if mask is not None:
            mask = mask[::step, ::step, ::step]
        if min(a.shape) < 2:
            raise ValueError(f"step_size {step} leaves fewer than 2 samples along an axis of {full_shape}")
        spacing = tuple(s * step for s in spacing)
    # The array's axes (0, 1, 2) are vkiso's (z, y, x): reverse the spacing in.
    xyz_spacing = spacing[::-1]
    mesh = extract(a, level, name, spacing=xyz_spacing, device=device,
                   drop_degenerate=not allow_degenerate)
    if mesh.triangle_count == 0:
        raise RuntimeError("No surface found at the given iso value.")
    values = _vkiso.vertex_values(mesh, a, "zyx", xyz_spacing, (0.0, 0.0, 0.0))
    # Reversing the axes mirrors the frame, which turns vkiso's winding
    # (counter-clockwise toward higher values) into scikit-image's "ascent".
    faces = mesh.triangles.view(_np.int32) if mesh.vertex_count < 2**31 else mesh.triangles.astype(_np.int64)
    verts = mesh.positions[:, ::-1]
    normals = -mesh.normals[:, ::-1]
    if mask is not None:
        cells = _vkiso.triangle_cells(mesh, a, "zyx", xyz_spacing, (0.0, 0.0, 0.0))  # (i, j, k) = (x, y, z)
        keep = mask[cells[:, 2] + 1, cells[:, 1] + 1, cells[:, 0] + 1]
        used, inverse = _np.unique(faces[keep], return_inverse=True)
        faces = inverse.reshape(-1, 3).astype(faces.dtype)
        verts, normals, values = verts[used], normals[used], values[used]
    if gradient_direction == "descent":
        faces = faces[:, ::-1]
    return verts, faces, normals, values
