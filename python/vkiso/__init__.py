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
With progress= (a callable progress(stage, fraction) or a tqdm-style
object), the long calls report each stage as it starts and the fraction the
readers and writers report; the callable runs with the GIL, so what it
raises, a KeyboardInterrupt meanwhile included, stops a read or write
within 1 %.

Meshes. A Mesh's positions, normals and triangles are read-only views of its
memory: measure, compare, save and drop_degenerate read them in C++ without
the GIL and trust what Mesh(...) checked (indices in range, finite values).
To edit a mesh, copy the arrays and make a new one:
``vkiso.Mesh(m.positions * 2, m.triangles, m.normals)``.
"""

import os as _os
import warnings as _warnings

import numpy as _np

from . import _interop, _vkiso
from ._vkiso import Error, Mesh, ResidentVolume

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


def _reporter(progress):
    """The progress(stage, fraction) callable the C++ side calls, or None.

    A callable is used as it is; an object with update() and
    set_description() (tqdm's, or one like it) shows each stage as its
    description and its fraction as 100 steps, reset at each stage."""
    if progress is None or (callable(progress) and not hasattr(progress, "set_description")):
        return progress
    if hasattr(progress, "update") and hasattr(progress, "set_description"):
        return _TqdmReporter(progress)
    raise TypeError(f"progress: a callable progress(stage, fraction) or a tqdm-style object with update() and "
                    f"set_description(), not {type(progress).__name__}")


class _TqdmReporter:
    def __init__(self, bar):
        self._bar, self._stage, self._shown = bar, None, 0

    def __call__(self, stage, fraction):
        if stage != self._stage:
            self._stage, self._shown = stage, 0
            self._bar.set_description(stage)
            if hasattr(self._bar, "reset"):
                self._bar.reset(total=100)
        if fraction is not None:
            n = min(100, int(fraction * 100))
            if n > self._shown:
                self._bar.update(n - self._shown)
                self._shown = n


_PROGRESS_DOC = """progress : callable or tqdm-like, optional
        Called as ``progress(stage, fraction)`` with the stage's name (the
        CLI's progress line's: "reading ch2.nii.gz", "extracting (mc)",
        "writing head.ply") and its fraction done, None at its start where
        unknown and 1.0 at its end; or an object with ``update(n)`` and
        ``set_description(s)`` (``tqdm.tqdm()``), stepped 0 to 100 per stage.
        An exception it raises stops the call and propagates."""


def _doc(f):
    """Fills {progress} in f's docstring (one text for every call that takes it)."""
    f.__doc__ = f.__doc__.replace("{progress}", _PROGRESS_DOC)
    return f


@_doc
def extract(volume, iso, method="mc", spacing=(1, 1, 1), origin=(0, 0, 0), device="auto",
            drop_degenerate=False, order="zyx", affine=None, inside="below", progress=None):
    """The iso-surface of a 3-D array at one value, as a Mesh.

    The mesh is vkiso's, byte for byte the CLI's (``vkiso extract``), on
    every device.

    Parameters
    ----------
    volume : numpy.ndarray, 3-D
        The samples: ``a[z, y, x]`` C-contiguous (``order="zyx"``) or
        ``a[x, y, z]`` Fortran-contiguous (``order="xyz"``). uint8, int8,
        uint16, int16 and float32 are read in place; other dtypes are
        converted by the rules of the module's docstring (``help(vkiso)``).
    iso : float
        The iso-value.
    method : str, default "mc"
        "mc", "mc33", "mt5", "mt6" or "ccl" (``vkiso.methods``).
    spacing, origin : sequence of 3 floats, default (1, 1, 1), (0, 0, 0)
        (x, y, z), world units: sample (i, j, k) lies at
        ``origin + spacing * (i, j, k)``.
    device : str, default "auto"
        "cpu" (all cores), "reference" (the one-thread oracle), "lavapipe",
        "gpu", "gpu:K" or "auto" (a real GPU, else lavapipe, else "cpu").
        Each call on a Vulkan device makes its own context: use an
        Extractor for many.
    drop_degenerate : bool, default False
        Collapse the zero-area triangles that samples equal to the iso make
        (the mesh stays closed).
    order : {"zyx", "xyz"}, default "zyx"
        The array's axis order (see ``volume``).
    affine : array_like, 4 x 4, optional
        Instead of spacing and origin: the index-to-world matrix (a NIfTI's,
        as nibabel or read_volume gives it) of the index (i, j, k) =
        (x, y, z), whatever ``order``.
    inside : {"below", "above"}, default "below"
        The object's side of the iso; triangles and normals face out of it.
    {progress}

    Returns
    -------
    Mesh
        positions (n x 3 float32, x y z), normals (n x 3 float32, unit,
        toward increasing values) and triangles (m x 3 uint32,
        counter-clockwise seen from higher values); ``mesh.device``,
        ``mesh.seconds`` say where and how fast it ran.

    Raises
    ------
    Error
        A NaN or infinite sample (named as (x, y, z)), an unknown method or
        device, an array not contiguous in ``order``.
    ValueError, TypeError
        A volume that is not 3-D, a dtype that cannot be converted exactly.
    KeyboardInterrupt
        Ctrl-C, raised when the running stage returns.

    Examples
    --------
    >>> import vkiso
    >>> field = vkiso.sample_object("sphere:r=10", grid=32)  # float32 [z, y, x]
    >>> mesh = vkiso.extract(field, 0.0, device="cpu")
    >>> mesh.vertex_count, mesh.triangle_count, mesh.triangles.dtype
    (1896, 3788, dtype('uint32'))
    """
    a = _as_volume(volume, order)
    return _noted(_vkiso.extract(a, float(iso), str(method), _triple(spacing, "spacing"), _triple(origin, "origin"),
                                 str(device), bool(drop_degenerate), order, _affine(affine, spacing, origin),
                                 _inside(inside), _reporter(progress)))


@_doc
def extract_labels(volume, labels=None, spacing=(1, 1, 1), origin=(0, 0, 0), device="cpu", shared_faces=True,
                   order="zyx", progress=None):
    """One closed surface per label of a label map, from one pass.

    Discrete Marching Cubes on each label's indicator, vertices at edge
    midpoints, triangles facing into the label; where a cell holds two
    labels their triangles coincide exactly (docs/labels.md).

    Parameters
    ----------
    volume : numpy.ndarray, 3-D
        Integer labels, ``a[z, y, x]`` (``order="zyx"``) or ``a[x, y, z]``
        (``order="xyz"``): uint8, int8, uint16, int16 read in place; other
        integers, and floats holding whole numbers below 2**24, as float32.
    labels : None, "all" or iterable of int, optional
        None or "all": every label present but 0 (the background); else
        the labels to extract, each of which must be present.
    spacing, origin : sequence of 3 floats
        (x, y, z), as for extract().
    device : str, default "cpu"
        As for extract(); every device gives the same bytes.
    shared_faces : bool, default True
        False: every label its own Marching Cubes case everywhere, as VTK's
        vtkDiscreteFlyingEdges3D.
    order : {"zyx", "xyz"}, default "zyx"
    {progress}

    Returns
    -------
    dict of int to Mesh
        {label: mesh}, ascending.

    Raises
    ------
    Error
        A label that is not present, a float that is no whole number.
    ValueError
        An empty list of labels.

    Examples
    --------
    >>> import vkiso
    >>> import numpy as np
    >>> a = np.zeros((8, 8, 8), np.uint8); a[2:4, 2:6, 2:6] = 1; a[4:6, 2:6, 2:6] = 2
    >>> meshes = vkiso.extract_labels(a)
    >>> sorted(meshes), meshes[1].triangles.shape[1]
    ([1, 2], 3)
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
                                 bool(shared_faces), order, _reporter(progress))


def labels_present(volume, order="zyx"):
    """Every distinct value of a label map, ascending.

    Parameters
    ----------
    volume : numpy.ndarray, 3-D
        As for extract_labels(), ``a[z, y, x]`` or ``a[x, y, z]``.
    order : {"zyx", "xyz"}, default "zyx"

    Returns
    -------
    list of int

    Raises
    ------
    Error
        A float sample that is no whole number (as extract_labels).

    Examples
    --------
    >>> import vkiso
    >>> import numpy as np
    >>> vkiso.labels_present(np.array([[[0, 3], [7, 3]]] * 2, np.uint8))
    [0, 3, 7]
    """
    return _vkiso.labels_present(_as_volume(volume, order), order)


def _noted(mesh):
    """The mesh, after each of its notes (mesh.notes: a pipeline cache file
    that was skipped, say) is raised as a UserWarning: vkiso's CLI prints
    them as "vkiso: note: ..." on stderr."""
    for note in mesh.notes:
        _warnings.warn(note, stacklevel=3)
    return mesh


class Extractor:
    """One device for many extractions.

    The Vulkan context and pipelines are made once, and upload() keeps a
    volume on the device (samples and their min/max structure) for any
    number of iso-values and methods. One Extractor runs one extraction at
    a time; threads that share it wait.

    Parameters
    ----------
    device : str, default "auto"
        As for extract(); "cpu" and "reference" need no Vulkan (upload then
        keeps a copy of the samples).
    validation : bool, default False
        Enable the Vulkan validation layers.

    Attributes
    ----------
    device : str
        The device chosen ("cpu", "lavapipe", a GPU's name).
    fallback : str
        For "auto" on the CPU: why no Vulkan device was used.
    setup_seconds : float
        The time making the device took.

    Raises
    ------
    Error
        A device that does not exist or cannot run vkiso.

    Examples
    --------
    >>> import vkiso
    >>> ex = vkiso.Extractor("cpu")
    >>> vol = ex.upload(vkiso.sample_object("sphere:r=10", grid=32))
    >>> [vol.extract(iso).triangle_count for iso in (-2.0, 0.0, 2.0)]
    [2492, 3788, 5372]
    """

    def __init__(self, device="auto", validation=False):
        self._ex = _vkiso.Extractor(str(device), bool(validation))

    @property
    def device(self):
        """The device chosen (str)."""
        return self._ex.device

    @property
    def fallback(self):
        """For "auto" on the CPU: why no Vulkan device was used (str)."""
        return self._ex.fallback

    @property
    def setup_seconds(self):
        """The time making the device took (float, seconds)."""
        return self._ex.setup_seconds

    @_doc
    def upload(self, volume, spacing=(1, 1, 1), origin=(0, 0, 0), order="zyx", affine=None, progress=None):
        """Keeps a volume on this device for many extractions.

        Parameters
        ----------
        volume : numpy.ndarray, 3-D
            As for extract(): ``a[z, y, x]`` or ``a[x, y, z]``, any dtype it takes.
        spacing, origin, order, affine
            As for extract().
        {progress}

        Returns
        -------
        ResidentVolume
            Its samples on the device; it keeps this Extractor's device alive.

        Raises
        ------
        Error
            As extract() does; a volume too large for the device.

        Examples
        --------
        >>> import vkiso
        >>> vol = vkiso.Extractor("cpu").upload(vkiso.sample_object("sphere:r=10", grid=32))
        >>> vol.dims, vol.dtype
        ((32, 32, 32), dtype('float32'))
        """
        return self._ex.upload(_as_volume(volume, order), _triple(spacing, "spacing"), _triple(origin, "origin"),
                               order, _affine(affine, spacing, origin), _reporter(progress))

    def prepare(self, method="mc", dtype=_np.float32):
        """Builds the pipelines an extraction needs now, not in the first one.

        Parameters
        ----------
        method : str, default "mc"
        dtype : numpy dtype, default float32
            One of uint8, int8, uint16, int16, float32.

        Raises
        ------
        Error
            An unknown method, or a dtype vkiso does not read in place.

        Examples
        --------
        >>> import vkiso
        >>> vkiso.Extractor("cpu").prepare("mt5", "uint8")
        """
        self._ex.prepare(str(method), _np.dtype(dtype))

    @_doc
    def extract(self, volume, iso, method="mc", spacing=(1, 1, 1), origin=(0, 0, 0), drop_degenerate=False,
                order="zyx", affine=None, inside="below", progress=None):
        """As vkiso.extract(), on this device.

        Parameters
        ----------
        volume : numpy.ndarray (3-D) or ResidentVolume
            An array as for extract(), or an upload() of this Extractor (then
            spacing, origin, affine and order are the upload's).
        iso, method, spacing, origin, drop_degenerate, order, affine, inside
            As for extract().
        {progress}

        Returns
        -------
        Mesh

        Raises
        ------
        Error, ValueError, TypeError
            As extract().

        Examples
        --------
        >>> import vkiso
        >>> ex = vkiso.Extractor("cpu")
        >>> ex.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0).triangle_count
        3788
        """
        if isinstance(volume, ResidentVolume):
            return volume.extract(iso, method, drop_degenerate, inside, progress)
        return _noted(self._ex.extract_array(_as_volume(volume, order), float(iso), str(method),
                                             _triple(spacing, "spacing"), _triple(origin, "origin"),
                                             bool(drop_degenerate), order, _affine(affine, spacing, origin),
                                             _inside(inside), _reporter(progress)))


@_doc
def _resident_extract(self, iso, method="mc", drop_degenerate=False, inside="below", progress=None):
    """The iso-surface of this resident volume, uploading nothing again.

    Parameters
    ----------
    iso, method, drop_degenerate, inside
        As for vkiso.extract().
    {progress}

    Returns
    -------
    Mesh

    Raises
    ------
    Error
        An unknown method.

    Examples
    --------
    >>> import vkiso
    >>> vol = vkiso.Extractor("cpu").upload(vkiso.sample_object("sphere:r=10", grid=32))
    >>> vol.extract(0.0, "mt6").triangle_count > vol.extract(0.0, "mc").triangle_count
    True
    """
    return _noted(self._extract(float(iso), str(method), bool(drop_degenerate), _inside(inside),
                                _reporter(progress)))


@_doc
def read_volume(path, order="zyx", raw_dims=None, raw_type=None, raw_spacing=(1, 1, 1), big_endian=False,
                volume=None, progress=None):
    """Reads a volume file as vkiso extract reads it.

    NIfTI-1/2 (.nii, .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha,
    .mhd), TIFF stacks, DICOM series, or a headerless raw file given
    raw_dims and raw_type.

    Parameters
    ----------
    path : str or os.PathLike
    order : {"zyx", "xyz"}, default "zyx"
        The returned array's axes: ``a[z, y, x]`` C-contiguous, or
        ``a[x, y, z]``, a Fortran-order view of the same memory.
    raw_dims : sequence of 3 ints, optional
        (x, y, z) of a raw file.
    raw_type : str, optional
        A raw file's samples: "u8", "i8", "u16", "i16", "u32", "i32",
        "f32" or "f64".
    raw_spacing : sequence of 3 floats, default (1, 1, 1)
        (x, y, z) of a raw file.
    big_endian : bool, default False
        A raw file's byte order.
    volume : int, optional
        Of a time series (a 4-D NIfTI, a NRRD with a non-spatial axis), the
        volume to read (0-based); a 3-D file is volume 0.
    {progress}

    Returns
    -------
    array : numpy.ndarray
        The samples in their own type where it is uint8, int8, uint16,
        int16 or float32, else float32; shaped by ``order``; it owns the
        file's samples (no copy).
    spacing, origin : tuple of 3 floats
        (x, y, z), world units, where the affine is axis-aligned with
        positive steps (then spacing=spacing, origin=origin give the same
        mesh as affine=affine); else (1, 1, 1) and (0, 0, 0). For
        marching_cubes() on a "zyx" array pass ``spacing=spacing[::-1]``.
    affine : list of 4 tuples of 4 floats
        The index-to-world matrix (RAS, as nibabel's ``img.affine``) of the
        index (x, y, z), ready for ``extract(array, iso, affine=affine)``.

    Raises
    ------
    Error
        A missing, truncated or malformed file (naming it), NaN or infinite
        samples, a time series without ``volume``.
    ValueError
        A negative or fractional ``volume``.

    Examples
    --------
    >>> import vkiso
    >>> vol, spacing, origin, affine = vkiso.read_volume("/usr/share/mricron/templates/ch2.nii.gz")
    >>> vol.shape, vol.dtype, spacing
    ((181, 217, 181), dtype('uint8'), (1.0, 1.0, 1.0))
    """
    dims = None if raw_dims is None else tuple(int(n) for n in raw_dims)
    if volume is not None:
        if isinstance(volume, bool) or int(volume) != volume or volume < 0:
            raise ValueError(f"volume must be a whole number >= 0, not {volume!r}")
        volume = int(volume)
    return _vkiso.read_volume(_os.fspath(path), order, dims, "" if raw_type is None else str(raw_type),
                              _triple(raw_spacing, "raw_spacing"), bool(big_endian), volume, _reporter(progress))


@_doc
def read_mesh(path, progress=None):
    """Reads a binary PLY file (vkiso's own, or any of triangles) as a Mesh.

    Parameters
    ----------
    path : str or os.PathLike
    {progress}

    Returns
    -------
    Mesh
        Its vertices' normals where the file has them, else zero.

    Raises
    ------
    Error
        A missing or malformed file, or one that is not .ply.

    Examples
    --------
    >>> import vkiso
    >>> import os, tempfile
    >>> mesh = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> path = os.path.join(tempfile.mkdtemp(), "sphere.ply")
    >>> mesh.save(path)
    >>> vkiso.read_mesh(path) == mesh
    True
    """
    return _vkiso.read_mesh(_os.fspath(path), _reporter(progress))


def measure(mesh, object=None, grid=64):
    """``vkiso measure --json`` as a dict.

    Parameters
    ----------
    mesh : Mesh
    object : str, optional
        A paper object ("sphere:r=25", "torus:c=20,a=8", ...) sampled on
        ``grid``: adds P_ERR and the errors against its exact area and volume.
    grid : int or sequence of 3 ints, default 64
        N, or (x, y, z) samples.

    Returns
    -------
    dict
        triangles, vertices (also without degenerate triangles), area,
        closed and its edge counts, components, and the volume of the side
        of the iso a closed, consistently oriented mesh encloses:
        enclosed_side "below_iso" (volume_below_iso set, volume_above_iso
        None) or "above_iso"; both None for an open mesh.

    Raises
    ------
    Error
        An unknown object.
    ValueError
        A grid of fewer than 2 samples along an axis.

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> figures = vkiso.measure(m)
    >>> figures["closed"], figures["enclosed_side"], round(figures["area"])
    (True, 'below_iso', 1253)
    """
    return _vkiso.measure(mesh, "" if object is None else str(object), _grid(grid))


@_doc
def compare(a, b, samples_per_area=0.0, threads=0, progress=None):
    """``vkiso compare A B --json``: Metro's distances both ways.

    Builds a BVH of each mesh (a second or two each for millions of
    triangles), then samples each surface against the other; Ctrl-C stops
    it within about 20 ms (on the main thread).

    Parameters
    ----------
    a, b : Mesh
    samples_per_area : float, default 0.0
        Samples per unit area; 0: Metro's default, 10 per face of the
        larger mesh.
    threads : int, default 0
        Worker threads; 0: one per hardware thread (the figures do not
        depend on it).
    {progress}

    Returns
    -------
    dict
        hausdorff (the larger maximum) and forward, backward: dicts of max,
        mean, rms and the sample counts of each direction.

    Raises
    ------
    Error
        A negative samples_per_area.
    ValueError
        A negative or fractional threads.
    KeyboardInterrupt
        Ctrl-C.

    Examples
    --------
    >>> import vkiso
    >>> field = vkiso.sample_object("sphere:r=10", grid=32)
    >>> a, b = vkiso.extract(field, 0.0, device="cpu"), vkiso.extract(field, 0.0, "mt6", device="cpu")
    >>> vkiso.compare(a, a)["hausdorff"] < 1e-9, 0.01 < vkiso.compare(a, b)["hausdorff"] < 0.5
    (True, True)
    """
    return _vkiso.compare(a, b, float(samples_per_area), _count(threads, "threads"), _reporter(progress))


def devices():
    """The Vulkan devices vkiso sees, as ``vkiso devices --json`` lists them.

    Returns
    -------
    list of dict
        index, name, type, driver, api_version, lavapipe, usable and
        why_unusable, select_as (the ``device=`` that picks it),
        subgroup_size, memory figures.

    Examples
    --------
    >>> import vkiso
    >>> all(isinstance(d["select_as"], str) for d in vkiso.devices())
    True
    """
    return _vkiso.devices()


def vertex_cache_figures(mesh):
    """How well the mesh's order suits a GPU's vertex cache.

    Parameters
    ----------
    mesh : Mesh

    Returns
    -------
    tuple of 2 floats
        (ACMR, ATVR) for a 16-entry FIFO cache: vertices transformed per
        triangle and per vertex (lower is better; 0.5 and 1.0 are ideal).

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> acmr, atvr = vkiso.vertex_cache_figures(m)
    >>> optimized, info = m.postprocess(optimize=True)
    >>> vkiso.vertex_cache_figures(optimized)[0] < acmr
    True
    """
    return _vkiso.vertex_cache_figures(mesh)


def sample_object(spec, grid=64):
    """A paper object sampled as ``vkiso extract --object`` samples it.

    Parameters
    ----------
    spec : str
        The object and its parameters: "sphere:r=25", "torus:c=20,a=8", ...
    grid : int or sequence of 3 ints, default 64
        N, or (x, y, z) samples.

    Returns
    -------
    numpy.ndarray
        float32, shaped [z, y, x] (C order), the object's field: negative
        inside; extract at 0.

    Raises
    ------
    Error
        An unknown object or parameter.
    ValueError
        A grid of fewer than 2 samples along an axis.

    Examples
    --------
    >>> import vkiso
    >>> f = vkiso.sample_object("sphere:r=10", grid=(32, 24, 16))
    >>> f.shape, f.dtype
    ((16, 24, 32), dtype('float32'))
    """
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
    """scikit-image's ``skimage.measure.marching_cubes``, on vkiso.

    Same signature and return; its rule, not vkiso's: a sample is inside
    where it is greater than ``level`` (vkiso.extract and the CLI count
    ``>= iso``), so a 0/1 array has a surface at level 0 and none at 1.

    Parameters
    ----------
    volume : array_like, 3-D
        Any axis order: verts come back in the array's own axis order.
        Any real dtype (converted as extract() does); a non-contiguous
        array is copied, as scikit-image does, not refused.
    level : float, optional
        None: the mean of the volume's min and max, as scikit-image
        computes it. Outside them: ValueError.
    spacing : sequence of 3 floats, default (1, 1, 1)
        In the array's axis order, scaling verts.
    gradient_direction : {"descent", "ascent"}, default "descent"
        With "descent", a face's (b - a) x (c - a), in the array's axis
        frame, points toward increasing values; "ascent" the other way.
    step_size : int, default 1
        s > 1 extracts ``a[::s, ::s, ::s]`` with spacing s times larger.
    allow_degenerate : bool, default True
        False removes the degenerate faces as scikit-image does, and any
        other zero-area face: none is left.
    method : str, default "mc"
        vkiso's "mc", "mc33", "mt5", "mt6", "ccl"; scikit-image's "lewiner"
        is vkiso's "mc33" (the trilinear interpolant's topology in every
        cell), "lorensen" vkiso's "mc".
    mask : array_like of bool, optional
        The volume's shape: keeps the triangles of the cells whose upper
        corner is True ("mc", "mc33", "mt5", "mt6"; "ccl"'s triangles cross
        cells: ValueError).
    device : str, default "auto"
        As for extract().

    Returns
    -------
    verts : numpy.ndarray, V x 3 float32
        In the array's axis order (``a[z, y, x]`` gives (z, y, x)), scaled
        by spacing, the first sample at 0.
    faces : numpy.ndarray, F x 3 int32
        Wound by gradient_direction.
    normals : numpy.ndarray, V x 3 float32
        Unit, toward decreasing values, in index space (whatever the
        spacing), in the array's axis order, as scikit-image's.
    values : numpy.ndarray, V float32
        scikit-image's: for each vertex, the largest range (max - min, 0
        included, of the samples minus the level) of the 8 samples of a
        cell whose triangles use it.

    Raises
    ------
    ValueError
        A volume that is not 3-D or smaller than 2 x 2 x 2, a level outside
        the data, an unknown method or gradient_direction, a mask of
        another shape.
    RuntimeError
        No surface (also where the mask keeps none).

    Notes
    -----
    A denormal sample is taken as zero (vkiso's rule on every device),
    where scikit-image compares it exactly.

    Examples
    --------
    >>> import vkiso
    >>> import numpy as np
    >>> z, y, x = np.mgrid[:20, :24, :28]
    >>> ball = ((x - 14) ** 2 + (y - 12) ** 2 + (z - 10) ** 2 < 64).astype(np.float32)
    >>> verts, faces, normals, values = vkiso.marching_cubes(ball, 0.5, device="cpu")
    >>> verts.dtype, faces.dtype, np.allclose(verts.mean(0), (10, 12, 14), atol=0.1)
    (dtype('float32'), dtype('int32'), True)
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


# --- vkiso.Mesh: its documentation and its Python methods -----------------

Mesh.__module__ = "vkiso"  # help() and doctest find its methods under vkiso
Mesh.__doc__ = """A welded, indexed triangle mesh.

    Made by extract() and the other calls, or from anyone's arrays by
    ``Mesh(positions, triangles, normals=None)``, which copies them (for
    measure, compare, save, the hand-offs).

    Parameters
    ----------
    positions : array_like, n x 3
        Vertex positions, columns (x, y, z), world units; converted to
        float32.
    triangles : array_like of int, m x 3
        Vertex indices, counter-clockwise seen from outside (from higher
        values for extract()'s meshes).
    normals : array_like, n x 3, optional
        Unit vertex normals (x, y, z); zero where None (no normal known).

    Attributes
    ----------
    positions : numpy.ndarray, n x 3 float32
        Rows are vertices, columns (x, y, z) in world units: a read-only
        view of the mesh's own memory (never copied).
    normals : numpy.ndarray, n x 3 float32
        Unit normals (x, y, z) toward increasing values; zero where the
        gradient vanishes. A read-only view.
    triangles : numpy.ndarray, m x 3 uint32
        Vertex indices of each triangle, counter-clockwise seen from higher
        values (outside). A read-only view.
    vertex_count, triangle_count : int
    device : str
        The device that extracted it ("" for a mesh made here or read).
    fallback : str
        For "auto" on the CPU: why no Vulkan device was used.
    seconds, setup_seconds : float
        The extraction's time, and the part of it setting up the device.
    notes : list of str
        What the extraction noted (also raised as UserWarning).

    Raises
    ------
    ValueError
        An array that is not n x 3, an index out of range, a NaN or
        infinite value, normals of another length than positions.

    Notes
    -----
    The arrays are read-only because measure, compare, save and the steps
    after extracting read them in C++ without the GIL and trust what
    Mesh(...) checked. To edit a mesh, copy the arrays and make a new one:
    ``vkiso.Mesh(m.positions * 2, m.triangles, m.normals)``.

    Examples
    --------
    >>> import vkiso
    >>> import numpy as np
    >>> tetra = vkiso.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                    [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> tetra.positions.dtype, tetra.triangles.shape, vkiso.measure(tetra)["closed"]
    (dtype('float32'), (4, 3), True)
    """

ResidentVolume.__module__ = "vkiso"
ResidentVolume.__doc__ = """A volume kept by an Extractor (made by Extractor.upload()).

    On a Vulkan device its samples and their min/max structure live in
    device memory; on the CPU a copy of its samples. extract() uploads
    nothing again. It keeps its Extractor's device alive.

    Attributes
    ----------
    dims : tuple of 3 ints
        (x, y, z) samples.
    spacing, origin : tuple of 3 floats
        (x, y, z), world units.
    frame : list of 4 tuples of 4 floats
        The index-to-world matrix, row by row.
    dtype : numpy.dtype
        The samples' type on the device.
    device_bytes : int
        Device memory it holds.

    Examples
    --------
    >>> import vkiso
    >>> vol = vkiso.Extractor("cpu").upload(vkiso.sample_object("sphere:r=10", grid=32), spacing=(2, 2, 2))
    >>> vol.spacing, vol.extract(0.0).triangle_count
    ((2.0, 2.0, 2.0), 3788)
    """
ResidentVolume.extract = _resident_extract

Error.__module__ = "vkiso"
Error.__doc__ = """vkiso's own failures, with vkiso's one-line message.

    Both a ValueError (most are bad input: a volume, a file, a method name)
    and a RuntimeError (a device that failed), so either except clause
    catches it.

    Examples
    --------
    >>> import vkiso
    >>> try:
    ...     vkiso.extract(vkiso.sample_object("sphere", grid=8), 0.0, method="nope")
    ... except vkiso.Error as e:
    ...     print(isinstance(e, ValueError) and isinstance(e, RuntimeError))
    True
    """


def _count(value, what):
    """A whole number >= 0 for the C++ side's unsigned arguments, or ValueError naming it."""
    if isinstance(value, bool) or int(value) != value or value < 0:
        raise ValueError(f"{what} must be a whole number >= 0, not {value!r}")
    return int(value)


def _method(f):
    f.__qualname__ = "Mesh." + f.__name__
    setattr(Mesh, f.__name__, _doc(f))
    return f


@_method
def save(self, path, quantize=False, progress=None):
    """Writes the mesh, atomically: the file is complete or absent.

    Parameters
    ----------
    path : str or os.PathLike
        Its extension chooses the format: .ply (binary), .obj, .stl
        (binary) or .glb (glTF binary).
    quantize : bool, default False
        A .glb only: 16-bit positions and 8-bit normals with
        KHR_mesh_quantization, as ``vkiso extract --quantize``.
    {progress}

    Raises
    ------
    Error
        An unknown extension, a file that cannot be written.

    Examples
    --------
    >>> import vkiso
    >>> import os, tempfile
    >>> mesh = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> folder = tempfile.mkdtemp()
    >>> mesh.save(os.path.join(folder, "sphere.glb"))
    >>> mesh.save(os.path.join(folder, "small.glb"), quantize=True)
    >>> os.path.getsize(os.path.join(folder, "small.glb")) < os.path.getsize(os.path.join(folder, "sphere.glb"))
    True
    """
    self._save(_os.fspath(path), bool(quantize), _reporter(progress))


@_method
def drop_degenerate(self):
    """A new mesh without its zero-area triangles, still closed.

    The edges whose ends coincide are collapsed and their zero-area
    triangles dropped where that keeps a closed 2-manifold
    (``vkiso extract --drop-degenerate``).

    Returns
    -------
    Mesh

    Examples
    --------
    >>> import vkiso
    >>> import numpy as np
    >>> a = np.zeros((6, 6, 6), np.uint8); a[1:5, 1:5, 1:5] = 1; a[2:4, 2:4, 2:4] = 2
    >>> m = vkiso.extract(a, 1, device="cpu")  # samples equal to the iso: degenerate triangles
    >>> m.triangle_count, m.drop_degenerate().triangle_count, vkiso.measure(m)["triangles_nondegenerate"]
    (188, 108, 108)
    """
    return self._drop_degenerate()


@_method
def components(self):
    """The connected components, in the order of their first triangles.

    Returns
    -------
    list of dict
        first_triangle, triangles, vertices, area, closed, volume (signed;
        None where open), lo and hi (the bounding box, (x, y, z)).

    Examples
    --------
    >>> import vkiso
    >>> f = vkiso.sample_object("sphere:r=10", grid=32)
    >>> [c["closed"] for c in vkiso.extract(f, 0.0, device="cpu").components()]
    [True]
    """
    return self._components()


@_method
def keep_largest_component(self):
    """A new mesh of the component with the largest area.

    Returns
    -------
    Mesh

    Examples
    --------
    >>> import vkiso
    >>> f = vkiso.sample_object("sphere:r=10", grid=32)
    >>> m = vkiso.extract(f, 0.0, device="cpu")
    >>> m.keep_largest_component() == m
    True
    """
    return self._keep_largest_component()


@_method
def drop_small_components(self, min_triangles):
    """A new mesh without the components of fewer than min_triangles triangles.

    Parameters
    ----------
    min_triangles : int

    Returns
    -------
    Mesh

    Raises
    ------
    ValueError
        A negative or fractional min_triangles.

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> m.drop_small_components(10000).triangle_count
    0
    """
    return self._drop_small_components(_count(min_triangles, "min_triangles"))


@_method
def fill_cavities(self):
    """A new mesh without the components inside a closed component.

    Returns
    -------
    Mesh

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> m.fill_cavities().triangle_count == m.triangle_count
    True
    """
    return self._fill_cavities()


@_method
def postprocess(self, largest=False, min_component=0, fill_cavities=False, smooth=0, smooth_sinc=0, pass_band=0.1,
                decimate=1.0, max_error=0.0, max_deviation="auto", optimize=False, grid_box=None, unit_scale=1.0,
                threads=0, progress=None):
    """The steps vkiso extract's flags name, in its one fixed order.

    Components, smoothing, decimation, optimize; the same bytes as the
    CLI's (docs/postprocess.md).

    Parameters
    ----------
    largest : bool, default False
        Keep the component with the largest area.
    min_component : int, default 0
        Drop the components of fewer triangles.
    fill_cavities : bool, default False
        Drop the components inside a closed component.
    smooth : int, default 0
        Taubin smoothing iterations.
    smooth_sinc : int, default 0
        Windowed-sinc smoothing iterations (not with smooth).
    pass_band : float, default 0.1
        The windowed-sinc filter's pass band.
    decimate : float, default 1.0
        The fraction of triangles to keep (meshoptimizer).
    max_error : float, default 0.0
        Decimation's largest error, in the mesh's units times unit_scale; 0:
        none.
    max_deviation : float, "auto", "off" or None, default "auto"
        The farthest an input vertex may end from the decimated mesh, in
        max_error's units: "auto", the mesh's mean edge length (it gives way
        to the ratio: info's decimation_deviation_met says whether it held);
        "off" or None, no bound (meshoptimizer's error alone).
    optimize : bool, default False
        Reorder for the vertex cache and vertex fetch.
    grid_box : pair of 3 floats, optional
        ((x0, y0, z0), (x1, y1, z1)), the grid's box: smoothing keeps the
        vertices on its faces there.
    unit_scale : float, default 1.0
    threads : int, default 0
        0: one per hardware thread.
    {progress}

    Returns
    -------
    mesh : Mesh
    info : dict
        components_before, components_after, smooth, decimated, the
        triangles before and after decimation, decimation_error (and
        relative), decimation_max_deviation, decimation_deviation_met,
        decimation_passes, decimation_locked_vertices and
        decimation_pieces, ACMR and ATVR
        before and after optimize, seconds.

    Raises
    ------
    Error
        Options out of range (both smoothings, decimate outside (0, 1],
        max_deviation not a distance > 0, "auto", "off" or None).
    ValueError
        A negative or fractional count (min_component, smooth, smooth_sinc,
        threads).

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> smoothed, info = m.postprocess(smooth_sinc=20, decimate=0.5)
    >>> info["smooth"], smoothed.triangle_count <= m.triangle_count // 2 + 2
    ('windowed_sinc', True)
    """
    return self._postprocess(bool(largest), _count(min_component, "min_component"), bool(fill_cavities),
                             _count(smooth, "smooth"), _count(smooth_sinc, "smooth_sinc"), float(pass_band),
                             float(decimate), float(max_error), max_deviation, bool(optimize), grid_box,
                             float(unit_scale),
                             _count(threads, "threads"), _reporter(progress))


@_method
def clean_smooth_decimate(self, ratio=0.25, grid_box=None):
    """nii2mesh's default in one call.

    The largest component, 20 windowed-sinc iterations, decimation to ratio.

    Parameters
    ----------
    ratio : float, default 0.25
        The fraction of triangles kept.
    grid_box : pair of 3 floats, optional
        As for postprocess().

    Returns
    -------
    Mesh

    Raises
    ------
    Error
        A ratio outside (0, 1].

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> m.clean_smooth_decimate(0.25).triangle_count <= m.triangle_count // 4 + 2
    True
    """
    return self._clean_smooth_decimate(float(ratio), grid_box)


@_method
def to_vtk(self):
    """The mesh as a vtkPolyData, sharing its memory.

    Points (float32, (x, y, z)) and the triangles' connectivity (int32) are
    VTK arrays over the mesh's own memory, and the normals are its point
    data's Normals; only the cells' offsets are new. The VTK arrays keep
    the mesh alive. Needs Debian's python3-vtk9.

    Returns
    -------
    vtkmodules.vtkCommonDataModel.vtkPolyData

    Raises
    ------
    ImportError
        VTK's Python bindings are missing (naming python3-vtk9).

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> pd = m.to_vtk()
    >>> pd.GetNumberOfPoints(), pd.GetNumberOfCells()
    (1896, 3788)
    >>> vkiso.Mesh.from_vtk(pd) == m
    True
    """
    return _interop.to_vtk(self)


@_method
def to_meshio(self):
    """The mesh as a meshio.Mesh, sharing its memory.

    points (n x 3 float32), one "triangle" cell block (m x 3 uint32) and
    point_data["Normals"] are the mesh's read-only arrays, not copies.
    Needs Debian's python3-meshio.

    Returns
    -------
    meshio.Mesh

    Raises
    ------
    ImportError
        meshio is missing (naming python3-meshio).

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> mm = m.to_meshio()
    >>> mm.points.shape, mm.cells[0].type
    ((1896, 3), 'triangle')
    >>> vkiso.Mesh.from_meshio(mm) == m
    True
    """
    return _interop.to_meshio(self)


@_method
def to_open3d(self):
    """The mesh as an open3d.geometry.TriangleMesh (a copy).

    Open3D keeps float64 vertices and vertex_normals and int32 triangles of
    its own, so they are copied. Needs Debian's python3-open3d.

    Returns
    -------
    open3d.geometry.TriangleMesh

    Raises
    ------
    ImportError
        Open3D is missing (naming python3-open3d).

    Examples
    --------
    >>> import vkiso
    >>> m = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    >>> tm = m.to_open3d()
    >>> len(tm.vertices), len(tm.triangles), tm.is_watertight()
    (1896, 3788, True)
    >>> vkiso.Mesh.from_open3d(tm) == m
    True
    """
    return _interop.to_open3d(self)


def _from_vtk(polydata):
    """A Mesh copied from a vtkPolyData of triangles.

    Parameters
    ----------
    polydata : vtkPolyData
        Points (any float type, (x, y, z)) and triangle polys; its point
        data's Normals, if any, become the normals.

    Returns
    -------
    Mesh

    Raises
    ------
    TypeError
        Not a vtkPolyData.
    ValueError
        Polygons of more than 3 points, strips, lines or vertex cells
        (vtkTriangleFilter makes triangles); as Mesh(...) refuses.
    ImportError
        VTK's Python bindings are missing (naming python3-vtk9).

    Examples
    --------
    >>> import vkiso
    >>> from vtkmodules.vtkFiltersSources import vtkSphereSource
    >>> source = vtkSphereSource(); source.Update()
    >>> vkiso.Mesh.from_vtk(source.GetOutput()).triangle_count
    96
    """
    return _interop.from_vtk(polydata)


def _from_meshio(mesh):
    """A Mesh copied from a meshio.Mesh of triangles.

    Parameters
    ----------
    mesh : meshio.Mesh
        points (n x 3) and "triangle" cell blocks (concatenated in order);
        point_data "Normals" (or "normals"), if any, become the normals.

    Returns
    -------
    Mesh

    Raises
    ------
    ValueError
        A cell block of any other type; as Mesh(...) refuses.
    ImportError
        meshio is missing (naming python3-meshio).

    Examples
    --------
    >>> import vkiso
    >>> import meshio
    >>> square = meshio.Mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [("triangle", [[0, 1, 2], [0, 2, 3]])])
    >>> vkiso.measure(vkiso.Mesh.from_meshio(square))["area"]
    1.0
    """
    return _interop.from_meshio(mesh)


def _from_open3d(mesh):
    """A Mesh copied from an open3d.geometry.TriangleMesh.

    Parameters
    ----------
    mesh : open3d.geometry.TriangleMesh
        vertices (float64, rounded to float32), triangles, and
        vertex_normals where it has them.

    Returns
    -------
    Mesh

    Raises
    ------
    TypeError
        Not a TriangleMesh.
    ImportError
        Open3D is missing (naming python3-open3d).

    Examples
    --------
    >>> import vkiso
    >>> import open3d
    >>> box = open3d.geometry.TriangleMesh.create_box(1.0, 2.0, 3.0)
    >>> round(vkiso.measure(vkiso.Mesh.from_open3d(box))["volume_below_iso"], 6)
    6.0
    """
    return _interop.from_open3d(mesh)


for _f in (_from_vtk, _from_meshio, _from_open3d):
    _f.__name__ = _f.__name__[1:]
    _f.__qualname__ = "Mesh." + _f.__name__
    setattr(Mesh, _f.__name__, staticmethod(_f))
_resident_extract.__name__, _resident_extract.__qualname__ = "extract", "ResidentVolume.extract"
