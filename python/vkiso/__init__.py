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
instead of carrying on. An extraction, upload, read or write is one stage
(ch2 takes ~0.1 s on "cpu"); it cannot be stopped halfway without leaving a
device's state undefined. compare() is the exception, being long (36 s on two
meshes of 2.7 M triangles): it builds a BVH of each mesh (a second or two
each, not interruptible), then measures the distances of each direction,
asking for a pending Ctrl-C every 20 ms, so a KeyboardInterrupt stops it
within about that (on the main thread, where Python handles signals).

Meshes. A Mesh's positions, normals and triangles are read-only views of its
memory: measure, compare, save and drop_degenerate read them in C++ without
the GIL and trust what Mesh(...) checked (indices in range, finite values).
To edit a mesh, copy the arrays and make a new one:
``vkiso.Mesh(m.positions * 2, m.triangles, m.normals)``.
"""

import warnings as _warnings

import numpy as _np

from . import _vkiso
from ._vkiso import Error, Mesh, ResidentVolume, compare, devices, read_mesh, vertex_cache_figures

__all__ = [
    "Error", "Mesh", "ResidentVolume", "Extractor", "extract", "marching_cubes", "devices", "read_volume",
    "read_mesh", "measure", "compare", "sample_object", "methods", "extract_labels", "labels_present",
    "vertex_cache_figures",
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
            # Beyond 2**24 some integers have no float32; check each one. A
            # float32 is exact when it converts back to the same integer; one
            # rounded beyond the dtype's range (2**63 from 2**63 - 1) has no
            # integer to convert back to, so the range is checked first
            # (-2**63 and, for uint64, 2**63 are in it and exact).
            back = f.astype(_np.float64)
            info = _np.iinfo(dt)
            exact = (back >= float(info.min)) & (back < 2.0 ** (info.bits if info.min == 0 else info.bits - 1))
            exact[exact] = back[exact].astype(dt) == a[exact]
            if not exact.all():
                bad = tuple(int(i) for i in _np.argwhere(~exact)[0])
                raise ValueError(f"volume: sample {bad} = {a[bad]} of dtype {dt} "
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


def _affine(affine, spacing, origin):
    """The 16 numbers of a 4x4 index-to-world matrix, row by row, or None."""
    if affine is None:
        return None
    if tuple(spacing) != (1, 1, 1) or tuple(origin) != (0, 0, 0):
        raise ValueError("give affine, or spacing and origin, not both (the affine holds them)")
    m = _np.asarray(affine, dtype=_np.float64)
    if m.shape != (4, 4):
        raise ValueError(f"affine must be 4 x 4, got {m.shape}")
    return [float(x) for x in m.reshape(16)]


def _inside(inside):
    if inside not in ("below", "above"):
        raise ValueError(f"inside must be 'below' or 'above', not {inside!r}")
    return inside


def extract(volume, iso, method="mc", spacing=(1, 1, 1), origin=(0, 0, 0), device="auto",
            drop_degenerate=False, order="zyx", affine=None, inside="below"):
    """The iso-surface of `volume` at `iso` as a vkiso.Mesh.

    `volume`: a 3-D array (see the module's docstring for axis order and
    dtypes). `method`: "mc", "mt5", "mt6" or "ccl". `spacing` and `origin`:
    (x, y, z), world units; a sample's position is origin + spacing * (i, j, k).
    `affine`, instead of them: a 4 x 4 index-to-world matrix (a NIfTI's, as
    nibabel gives it, or read_volume's), for the index (i, j, k) = (x, y, z)
    whatever `order`; the surface is extracted on the grid and then mapped, so
    any rotation, permutation or flip moves it and never changes it.
    `inside`: the object's side of the iso, "below" (the default) or "above"
    (a bright object: a scan's head); the triangles and normals face out of it.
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
    return _noted(_vkiso.extract(a, float(iso), str(method), _triple(spacing, "spacing"), _triple(origin, "origin"),
                                 str(device), bool(drop_degenerate), order, _affine(affine, spacing, origin),
                                 _inside(inside)))


def extract_labels(volume, labels=None, spacing=(1, 1, 1), origin=(0, 0, 0), device="cpu", shared_faces=True,
                   order="zyx"):
    """One closed surface per label of a label map, as {label: vkiso.Mesh}.

    `volume`: a 3-D array of integer labels (uint8, int8, uint16, int16 read in
    place; other integers, and floats holding whole numbers below 2**24, as
    float32; a float that is no whole number is refused). `labels`: None or
    "all" for every label present but 0 (the background), else an iterable of
    ints, each of which must be present. Every label comes from one pass over
    the volume: discrete Marching Cubes on each label's indicator, vertices at
    edge midpoints, triangles facing into the label, and where a cell holds
    two labels their triangles coincide exactly (docs/labels.md).
    `shared_faces=False`: every label its own Marching Cubes case everywhere,
    as VTK's vtkDiscreteFlyingEdges3D. `device`: "cpu" (all cores),
    "reference" (the oracle), "lavapipe", "gpu", "gpu:K" or "auto", every one
    the same bytes (a Vulkan device keeps the volume resident for all labels).
    """
    a = _as_volume(volume, order)
    if labels is None or (isinstance(labels, str) and labels == "all"):
        chosen = []
    elif isinstance(labels, str):
        raise ValueError(f'labels: None, "all" or an iterable of ints, not {labels!r}')
    else:
        chosen = [int(x) for x in labels]
        if not chosen:
            raise ValueError("labels: an empty list names no label (None or \"all\" takes every label but 0)")
    return _vkiso.extract_labels(a, chosen, _triple(spacing, "spacing"), _triple(origin, "origin"), str(device),
                                 bool(shared_faces), order)


def labels_present(volume, order="zyx"):
    """Every distinct value of a label map, ascending (refused as extract_labels refuses)."""
    return _vkiso.labels_present(_as_volume(volume, order), order)


def _noted(mesh):
    """The mesh, after each of its notes (mesh.notes: a pipeline cache file
    that was skipped, say) is raised as a UserWarning: vkiso's CLI prints
    them as "vkiso: note: ..." on stderr."""
    for note in mesh.notes:
        _warnings.warn(note, stacklevel=3)
    return mesh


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

    def upload(self, volume, spacing=(1, 1, 1), origin=(0, 0, 0), order="zyx", affine=None):
        """`volume` resident on this device, as a vkiso.ResidentVolume."""
        return self._ex.upload(_as_volume(volume, order), _triple(spacing, "spacing"), _triple(origin, "origin"),
                               order, _affine(affine, spacing, origin))

    def prepare(self, method="mc", dtype=_np.float32):
        """Builds the pipelines an extraction of `method` on `dtype` samples
        needs now, rather than during the first one."""
        self._ex.prepare(str(method), _np.dtype(dtype))

    def extract(self, volume, iso, method="mc", spacing=(1, 1, 1), origin=(0, 0, 0), drop_degenerate=False,
                order="zyx", affine=None, inside="below"):
        """As vkiso.extract, on this device; `volume` may be a ResidentVolume
        (then spacing, origin, affine and order are the upload's)."""
        if isinstance(volume, ResidentVolume):
            return _noted(volume.extract(float(iso), str(method), bool(drop_degenerate), _inside(inside)))
        return _noted(self._ex.extract_array(_as_volume(volume, order), float(iso), str(method),
                                             _triple(spacing, "spacing"), _triple(origin, "origin"),
                                             bool(drop_degenerate), order, _affine(affine, spacing, origin),
                                             _inside(inside)))


def read_volume(path, order="zyx", raw_dims=None, raw_type=None, raw_spacing=(1, 1, 1), big_endian=False,
                volume=None):
    """Reads a NIfTI-1/2 (.nii, .nii.gz), NRRD (.nrrd, .nhdr) or MetaImage
    (.mha, .mhd) file, or a headerless raw one given raw_dims=(x, y, z) and
    raw_type ("u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64").

    Returns (array, spacing, origin, affine): the samples in their own type
    where it is one of the five, else float32 (as `vkiso extract FILE` reads
    them), shaped [z, y, x] (order="zyx") or [x, y, z] (order="xyz", a
    Fortran-order view of the same memory), as stored in the file; affine the
    4 x 4 index-to-world matrix (RAS, as nibabel's img.affine), ready for
    extract(array, iso, affine=affine, order=order). Where the affine is
    axis-aligned with positive steps, spacing and origin hold it as (x, y,
    z) in world units (spacing=spacing, origin=origin give the same mesh);
    else they are (1, 1, 1) and (0, 0, 0) and only the affine places the
    samples. For marching_cubes on a "zyx" array, pass spacing=spacing[::-1].

    A time series (a 4-D NIfTI, a NRRD with a non-spatial axis) holds T
    volumes on one grid: volume=t (0-based) reads volume t; without it such a
    file is refused, naming T. A 3-D file is volume 0.
    """
    dims = None if raw_dims is None else tuple(int(n) for n in raw_dims)
    if volume is not None:
        if isinstance(volume, bool) or int(volume) != volume or volume < 0:
            raise ValueError(f"volume must be a whole number >= 0, not {volume!r}")
        volume = int(volume)
    return _vkiso.read_volume(str(path), order, dims, "" if raw_type is None else str(raw_type),
                              _triple(raw_spacing, "raw_spacing"), bool(big_endian), volume)


def measure(mesh, object=None, grid=64):
    """`vkiso measure` as a dict: counts (also without degenerate triangles),
    area, closed and its edge counts, and the volume of the side of the iso a
    closed, consistently oriented mesh encloses: enclosed_side "below_iso"
    (volume_below_iso set, volume_above_iso None) or "above_iso" (a bright
    object; the other way round); both None for an open mesh. With `object`
    (a paper object, e.g. "sphere:r=25", sampled on `grid`: N or (x, y, z)),
    also P_ERR and the errors against the object's exact area and volume."""
    return _vkiso.measure(mesh, "" if object is None else str(object), _grid(grid))


def sample_object(spec, grid=64):
    """A paper object (e.g. "torus:c=20,a=8") sampled as `vkiso extract
    --object` samples it, as a float32 array [z, y, x]; grid: N or (x, y, z)."""
    return _vkiso.sample_object(str(spec), _grid(grid))


def _grid(grid):
    """An object's grid, N or (x, y, z), checked as the CLI's --grid is."""
    g = (int(grid),) * 3 if _np.isscalar(grid) else tuple(int(n) for n in grid)
    if len(g) != 3 or min(g) < 2:
        raise ValueError(f"grid {grid!r}: expected N or (x, y, z), every axis at least 2 samples")
    return g


# scikit-image 0.20 removed "_lorensen" (0.19's old implementation, which
# returned two values), so it is refused here too.
_SKIMAGE_METHODS = {"lewiner": "mc33", "lorensen": "mc"}

_FLT_MIN = float(_np.finfo(_np.float32).tiny)


def _strictly_above(a, level):
    """`a` and a float32 iso at which vkiso's rule (inside: sample >= iso)
    gives scikit-image's (inside: float32(sample) > level, in double), with
    every vertex where scikit-image puts it to within an ulp of the level.

    vkiso flushes denormal samples and isos to zero (SPEC section 3), and -0
    >= 0, so the iso is the smallest float32 at or above the level, and the
    samples its rule would count wrongly (those equal to the level; with a
    level in the flush range, all flush-range samples at or below it) are set
    just below it, in a float32 copy. Their vertices move by less than an
    ulp of the level: they sit on the sample, as scikit-image's do."""
    iso = _np.float32(level)
    if float(iso) < level:
        iso = _np.nextafter(iso, _np.float32(_np.inf))
    if abs(float(iso)) >= _FLT_MIN:
        wrong, below = (a == level), _np.nextafter(iso, _np.float32(-_np.inf))
    else:
        iso = _np.float32(0.0)
        wrong, below = (_np.abs(a) < _FLT_MIN) & (a <= level), _np.float32(-_FLT_MIN)
    if wrong.any():
        a = a.astype(_np.float32)
        a[wrong] = below
    return a, float(iso)


def _remove_degenerate(verts, faces, *per_vertex):
    """scikit-image's remove_degenerate_faces: the vertices of a face's
    coinciding corners are merged (into the lowest index) and the face
    dropped; then, beyond it, any face left with no area (three distinct but
    collinear corners, or corners that the merge made equal) is dropped too,
    so that none remains. Merged vertices go; the others keep their order."""
    f = faces.astype(_np.int64)
    p = verts[f]  # F x 3 corners x 3
    same = _np.stack([(p[:, 0] == p[:, 1]).all(1), (p[:, 0] == p[:, 2]).all(1), (p[:, 1] == p[:, 2]).all(1)], 1)
    parent = _np.arange(len(verts))

    def root(v):
        while parent[v] != v:
            v = parent[v]
        return v

    # Sequential, as scikit-image's loop (only the faces with coinciding
    # corners, usually few); every root is the lowest index of its set.
    for t, pair in zip(*_np.nonzero(same)):
        a, b = ((0, 1), (0, 2), (1, 2))[pair]
        ra, rb = root(f[t, a]), root(f[t, b])
        parent[max(ra, rb)] = min(ra, rb)
    while True:  # each vertex to its root, by pointer jumping
        jumped = parent[parent]
        if _np.array_equal(jumped, parent):
            break
        parent = jumped
    f = parent[f]
    v64 = verts.astype(_np.float64)
    area2 = _np.cross(v64[f[:, 1]] - v64[f[:, 0]], v64[f[:, 2]] - v64[f[:, 0]])
    keep = ~same.any(1) & (f[:, 0] != f[:, 1]) & (f[:, 0] != f[:, 2]) & (f[:, 1] != f[:, 2]) & area2.any(1)
    kept = parent == _np.arange(len(verts))
    new_index = _np.cumsum(kept) - 1
    out_faces = new_index[f[keep]].astype(faces.dtype)
    return (verts[kept], out_faces) + tuple(x[kept] for x in per_vertex)


def marching_cubes(volume, level=None, *, spacing=(1.0, 1.0, 1.0), gradient_direction="descent", step_size=1,
                   allow_degenerate=True, method="mc", mask=None, device="auto"):
    """scikit-image's ``skimage.measure.marching_cubes``, same signature and
    return, on vkiso: ``verts, faces, normals, values``.

    Its rule, not vkiso's: a sample is inside where it is greater than
    `level` (scikit-image's ``> level``; vkiso.extract and the CLI count
    ``>= iso``), so a sample equal to the level is outside, and a 0/1 array
    has a surface at level 0 and none at level 1, as in scikit-image.

    - verts (V x 3 float32): in the array's axis order, scaled by `spacing`
      (also in the array's axis order), the first sample at 0 (float32 with
      any spacing: scikit-image's become float64 where it scales them);
    - faces (F x 3 int32): wound as scikit-image winds them: with
      "descent", a face's (b - a) x (c - a), in the array's axis frame,
      points toward increasing values; with "ascent", toward decreasing;
    - normals (V x 3 float32): unit, pointing toward decreasing values, in
      index space whatever the spacing, as scikit-image's are;
    - values (V float32): scikit-image's: for each vertex, the largest range
      (max - min, 0 included, of the samples minus the level) of the 8
      samples of a cell whose triangles use it.

    `level`: None takes the mean of the volume's min and max, computed as
    scikit-image computes it; one outside them raises ValueError, as in
    scikit-image. `method`: vkiso's "mc", "mc33", "mt5", "mt6" or "ccl";
    scikit-image's "lewiner" (its default) gives vkiso's "mc33", Marching
    Cubes 33 with the trilinear interpolant's topology in every cell, and
    "lorensen" vkiso's "mc" (its crack-free table keeps the inside corners of
    an ambiguous face apart, as scikit-image's "lorensen" does);
    "_lorensen", which scikit-image 0.20 removed, raises ValueError. `step_size` s > 1 extracts
    the array subsampled as a[::s, ::s, ::s] with spacing s times larger (the
    cells scikit-image's steps visit). `allow_degenerate=False` removes the
    degenerate faces as scikit-image does (merging the vertices of a face's
    coinciding corners), and any other zero-area face: none is left.
    `mask` (boolean, the volume's shape): keeps the triangles of the cells
    whose upper corner is True, scikit-image's rule, for "mc", "mc33", "mt5"
    and "mt6", whose triangles lie in one cell (each triangle's cell is the one
    that made it, wherever rounding puts its vertices; "ccl"'s cross cells:
    ValueError). `device`: as for vkiso.extract.

    Unlike vkiso.extract, and like scikit-image, a non-contiguous array is
    copied rather than refused; so is one where samples equal the level (or
    lie in the denormal range around a level there), set just below it for
    vkiso's rule. Raises RuntimeError where there is no surface (also where
    the mask keeps none). A denormal sample is taken as zero (vkiso's rule
    on every device), where scikit-image compares it exactly.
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
    # scikit-image's arithmetic: the float32 min and max, summed in float32.
    lo, hi = _np.float32(a.min()), _np.float32(a.max())
    if not (_np.isfinite(lo) and _np.isfinite(hi)):
        _vkiso.extract(a, 0.0, "mc", (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), "cpu", False, "zyx", None, "below")  # names the sample
    if level is None:
        level = float(0.5 * (lo + hi))
    else:
        level = float(level)
        if level < lo or level > hi:
            raise ValueError("Surface level must be within volume data range.")
    spacing = _triple(spacing, "spacing")
    if gradient_direction not in ("descent", "ascent"):
        raise ValueError(f"Incorrect input {gradient_direction} in `gradient_direction`, see docstring.")
    step = int(step_size)
    if step < 1:
        raise ValueError("step_size must be at least one.")
    name = _SKIMAGE_METHODS.get(method, method)
    if name not in methods:
        removed = " (scikit-image 0.20 removed '_lorensen'; use 'lorensen')" if method == "_lorensen" else ""
        raise ValueError(f"method should be one of {', '.join(methods)} (vkiso's) or 'lewiner', 'lorensen' "
                         f"(scikit-image's, both vkiso's mc); got {method!r}{removed}")
    if mask is not None:
        mask = _np.asarray(mask, dtype=bool)
        if mask.shape != a.shape:
            raise ValueError("volume and mask must have the same shape.")
        if name == "ccl":
            raise ValueError("mask: ccl's tetrahedra join the centres of neighbouring cells, so its triangles "
                             "belong to no one cell; use mc, mc33, mt5 or mt6 with a mask")
    if step > 1:
        full_shape = a.shape
        a = _np.ascontiguousarray(a[::step, ::step, ::step])
        if mask is not None:
            mask = mask[::step, ::step, ::step]
        if min(a.shape) < 2:
            raise ValueError(f"step_size {step} leaves fewer than 2 samples along an axis of {full_shape}")
    # In index space (times the step), as scikit-image computes, so that the
    # normals are the index-space gradient's; the spacing scales the
    # vertices afterwards.
    g, iso = _strictly_above(a, level)
    steps = (float(step),) * 3
    mesh = _vkiso.extract(g, iso, name, steps, (0.0, 0.0, 0.0), str(device), False, "zyx", None, "below")
    if mesh.triangle_count == 0:
        raise RuntimeError("No surface found at the given iso value.")
    cells = _vkiso.triangle_cells(mesh, g, "zyx", steps, (0.0, 0.0, 0.0), iso, name)  # (i, j, k) = (x, y, z)
    values = _vkiso.vertex_values(mesh, cells, a, "zyx", level)
    # Reversing the axes mirrors the frame, which turns vkiso's winding
    # (counter-clockwise toward higher values) into scikit-image's "ascent".
    faces = mesh.triangles.astype(_np.int32 if mesh.vertex_count < 2**31 else _np.int64)
    verts = (mesh.positions[:, ::-1] * _np.asarray(spacing)).astype(_np.float32)
    normals = _np.ascontiguousarray(-mesh.normals[:, ::-1])
    if mask is not None:
        keep = mask[cells[:, 2] + 1, cells[:, 1] + 1, cells[:, 0] + 1]
        if not keep.any():
            raise RuntimeError("No surface found at the given iso value.")
        used, inverse = _np.unique(faces[keep], return_inverse=True)
        faces = inverse.reshape(-1, 3).astype(faces.dtype)
        verts, normals, values = verts[used], normals[used], values[used]
    if gradient_direction == "descent":
        faces = _np.ascontiguousarray(faces[:, ::-1])
    if not allow_degenerate:
        verts, faces, normals, values = _remove_degenerate(verts, faces, normals, values)
    return verts, faces, normals, values
