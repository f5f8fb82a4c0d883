"""Iso-surfaces of chunked Dask arrays, extracted chunk by chunk on Dask's workers.

``vkiso.dask.extract(dask_array, iso)`` gives the mesh ``vkiso.extract`` gives
on the whole array, byte for byte: the same vertices and triangles in the same
order. Each chunk is one task: a worker reads the chunk's samples with a halo
of ``vkiso._vkiso.piece_margin`` (4) samples on every side, taken from the
neighbouring chunks, extracts it on the fast CPU path (one thread per task;
Dask's workers give the parallelism) and keeps only the share of the mesh that
the chunk's own grid points own (SPEC section 3). The client then joins the
shares in the one-machine order with a few vectorised numpy passes.

Any chunking works: every axis may be cut, unevenly, down to chunks of a single
plane, since the halo is sliced from the array rather than required of each
chunk. Arrays from zarr (``dask.array.from_zarr``) are read lazily, by the
workers, chunk by chunk; nothing gathers the array on the client. The
computation runs on whatever scheduler Dask would use: a
``distributed.Client``'s cluster where one is active, else Dask's default.

See docs/dask.md for the numbering argument and the figures.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

import dask
import dask.array as da

from . import _affine, _as_volume, _inside, _triple, Error, Mesh, methods
from . import _vkiso

__all__ = ["extract"]

_MARGIN: int = int(_vkiso.piece_margin)
_MAX_SAMPLE: float = 2.0**124


class _Piece(NamedTuple):
    """What a worker sent back for one chunk: its share of the mesh, laid
    out for the join (vkiso::MeshPiece, include/vkiso/vkiso.hpp)."""

    positions: npt.NDArray[np.float32]  # n x 3, in the grid's order
    normals: npt.NDArray[np.float32]  # n x 3
    # m x 3: an own vertex (< n), or n + f for the vertex of key
    # foreign_keys[f], which another chunk owns
    corners: npt.NDArray[np.uint32]
    foreign_keys: npt.NDArray[np.uint64]
    # How many vertices and triangles each own x-row (y, z) holds, z slowest.
    vertex_rows: npt.NDArray[np.uint32]
    triangle_rows: npt.NDArray[np.uint32]
    # The keys and indices of the own vertices other chunks' triangles may
    # name (those of points on the chunk's faces).
    face_keys: npt.NDArray[np.uint64]
    face_vertices: npt.NDArray[np.uint32]
    lo: float  # the samples' range over the chunk and its halo
    hi: float


def _extract_chunk(box: np.ndarray, iso: float, method: str, spacing: tuple[float, float, float],
                   origin: tuple[float, float, float], affine: list[float] | None, inside: str, on_grid: bool,
                   grid: tuple[int, int, int], first: tuple[int, int, int], begin: tuple[int, int, int],
                   end: tuple[int, int, int]) -> tuple[Any, ...]:
    """One chunk's piece, on a worker, as _Piece's values. `box`: the
    samples [first, first + box's shape) as [z, y, x]; own points [begin,
    end); all (x, y, z). A plain tuple of arrays: distributed sends each
    array as its buffer, where an object of ours would go through pickle."""
    try:
        samples = np.ascontiguousarray(_as_volume(box, "zyx"))
    except ValueError as e:
        raise ValueError(f"{e} (in the box of samples from (x, y, z) = {first})") from None
    return _vkiso.extract_piece(samples, iso, method, spacing, origin, affine, inside, grid, first, begin, end, 1,
                                on_grid)


def _cuts(chunks: Sequence[int]) -> list[int]:
    """Chunk boundaries along an axis: 0, then each chunk's end."""
    out = [0]
    for c in chunks:
        out.append(out[-1] + int(c))
    return out


def _destinations(rows: npt.NDArray[np.uint32], starts: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """Where each item of a piece goes in the joined array: its rows' items
    are consecutive there from starts[r], as they are in the piece."""
    rows = rows.astype(np.int64)
    total = int(rows.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    local_starts = np.cumsum(rows) - rows
    dest = np.repeat(starts - local_starts, rows)
    dest += _counting(total)
    return dest


_COUNT: npt.NDArray[np.int64] = np.arange(0, dtype=np.int64)


def _counting(n: int) -> npt.NDArray[np.int64]:
    """0 .. n - 1, from one array kept for every call: a fresh one per
    piece was most of the join's time in page faults."""
    global _COUNT
    if len(_COUNT) < n:
        _COUNT = np.arange(max(n, 2 * len(_COUNT)), dtype=np.int64)
    return _COUNT[:n]


def _row_starts(counts: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """counts[k, j, c]: the items of x-chunk c in grid row (j, k); the first
    index of each in the joined order (rows z slowest, x-chunks in order)."""
    flat = counts.ravel()
    return (np.cumsum(flat) - flat).reshape(counts.shape)


def _check_input(dask_array: Any, iso: Any, method: Any, order: str) -> tuple[da.Array, float]:
    if not isinstance(dask_array, da.Array):
        raise TypeError(f"dask_array: expected a dask.array.Array, got {type(dask_array).__name__} "
                        "(vkiso.extract takes numpy arrays)")
    if dask_array.ndim != 3:
        raise ValueError(f"dask_array: expected a 3-D array, got a {dask_array.ndim}-D array of shape "
                         f"{dask_array.shape}")
    if any(math.isnan(n) for n in dask_array.shape):
        raise ValueError("dask_array: its shape is unknown (nan); call compute_chunk_sizes() first")
    dt = dask_array.dtype
    if not (dt == np.bool_ or dt.kind in "iuf"):
        raise TypeError(f"dask_array: dtype {dt} is not supported (integers, floats or bool)")
    if order not in ("zyx", "xyz"):
        raise ValueError(f'order must be "zyx" or "xyz", not {order!r}')
    if min(dask_array.shape) < 2:
        raise ValueError(f"dask_array: shape {dask_array.shape}: every axis needs at least 2 samples")
    if method not in methods:
        raise ValueError(f"method: {method!r} is none of {', '.join(methods)}")
    try:
        value = float(iso)
    except (TypeError, ValueError):
        raise TypeError(f"iso: expected a number, got {iso!r}") from None
    if not math.isfinite(value) or abs(value) > _MAX_SAMPLE:
        raise ValueError(f"iso: {iso!r} is not a finite number within +-2^124")
    return (dask_array if order == "zyx" else dask_array.transpose(2, 1, 0)), value


def _grid_spacing(spacing: tuple[float, float, float], affine: list[float] | None) -> tuple[float, float, float]:
    """The spacing the extractors divide by: an axis-aligned affine's steps,
    else (for any other affine) 1, as Volume::set_index_to_world places it."""
    if affine is None:
        return spacing
    m = np.asarray(affine).reshape(4, 4)[:3, :3]
    if np.count_nonzero(m - np.diag(np.diag(m))) == 0 and (np.diag(m) > 0).all():
        return tuple(float(np.float32(x)) for x in np.diag(m))  # type: ignore[return-value]
    return (1.0, 1.0, 1.0)


_Box = tuple[int, tuple[int, int, int], tuple[int, int, int]]  # (x-chunk, own begin, own end), (x, y, z)


def _tasks(arr: da.Array, iso: float, method: str, spacing: tuple[float, float, float],
           origin: tuple[float, float, float], affine: list[float] | None, inside: str,
           on_grid: bool) -> tuple[list[_Box], list[Any]]:
    """One delayed _extract_chunk per chunk of `arr` ([z, y, x]), each on
    the chunk's box: its samples and the halo, sliced from the array (so
    from the neighbouring chunks, on the workers)."""
    nz, ny, nx = (int(n) for n in arr.shape)
    grid = (nx, ny, nz)
    zc, yc, xc = (_cuts(c) for c in arr.chunks)
    boxes: list[_Box] = []
    tasks = []
    extract_chunk = dask.delayed(_extract_chunk, pure=True)
    for cz in range(len(zc) - 1):
        for cy in range(len(yc) - 1):
            for cx in range(len(xc) - 1):
                begin = (xc[cx], yc[cy], zc[cz])
                end = (xc[cx + 1], yc[cy + 1], zc[cz + 1])
                first = tuple(max(0, b - _MARGIN) for b in begin)
                last = tuple(min(n, e + _MARGIN) for e, n in zip(end, grid))
                box = arr[first[2]:last[2], first[1]:last[1], first[0]:last[0]]
                tasks.append(extract_chunk(box, iso, method, spacing, origin, affine, inside, on_grid, grid, first,
                                           begin, end))
                boxes.append((cx, begin, end))
    return boxes, tasks


def _check_range(pieces: list[_Piece], spacing: tuple[float, float, float], affine: list[float] | None) -> None:
    """The grid's gradient bound, over every chunk's range (each chunk
    checked only its own), as VolumeView::validate words it."""
    lo = min(float(p.lo) for p in pieces)
    hi = max(float(p.hi) for p in pieces)
    for a, s in enumerate(_grid_spacing(spacing, affine)):
        if not (hi - lo) / s <= 2.0**60:
            raise Error(f"volume: samples span {hi - lo:g} and the spacing along {'xyz'[a]} is {s:g}, so gradients "
                        "could reach beyond 2^60; at most 2^60 keeps normals finite")


def _rows(a: np.ndarray) -> np.ndarray:
    """An n x 3 array of 4-byte values as n items of 12 bytes (a view)."""
    return np.ascontiguousarray(a).view(np.dtype((np.void, 12))).reshape(len(a))


def _join(shape: tuple[int, ...], chunks: tuple[tuple[int, ...], ...], boxes: list[_Box],
          pieces: list[_Piece]) -> Mesh:
    """The pieces as one mesh, in the one-machine order: grid row by grid
    row (z slowest), x-chunk by x-chunk within a row, each piece's run of
    the row's vertices and triangles, scattered straight into the Mesh's
    own memory."""
    nz, ny, _ = (int(n) for n in shape)
    chunks_x = len(chunks[2])
    # Each grid x-row's items, chunk by chunk along x: the joined order.
    vertex_counts = np.zeros((nz, ny, chunks_x), dtype=np.int64)
    triangle_counts = np.zeros((nz, ny, chunks_x), dtype=np.int64)
    for (cx, begin, end), p in zip(boxes, pieces):
        own_rows = (end[2] - begin[2], end[1] - begin[1])
        vertex_counts[begin[2]:end[2], begin[1]:end[1], cx] = p.vertex_rows.reshape(own_rows)
        triangle_counts[begin[2]:end[2], begin[1]:end[1], cx] = p.triangle_rows.reshape(own_rows)
    vertex_starts = _row_starts(vertex_counts)
    triangle_starts = _row_starts(triangle_counts)
    n_vertices = int(vertex_counts.sum())
    n_triangles = int(triangle_counts.sum())
    if n_vertices >= 2**32:
        raise Error("the mesh has more than 2^32 vertices; 32-bit indices cannot hold it")

    mesh, positions, normals, triangles = _vkiso.mesh_for_join(n_vertices, n_triangles)
    # Rows as single 12-byte items: a 1-D scatter of items, much faster
    # than numpy's 2-D fancy indexing.
    positions, normals = _rows(positions), _rows(normals)
    where: list[npt.NDArray[np.int64]] = []
    face_keys, face_at = [], []
    for (cx, begin, end), p in zip(boxes, pieces):
        dest = _destinations(p.vertex_rows, vertex_starts[begin[2]:end[2], begin[1]:end[1], cx].ravel())
        positions[dest] = _rows(p.positions)
        normals[dest] = _rows(p.normals)
        where.append(dest)
        face_keys.append(p.face_keys)
        face_at.append(dest[p.face_vertices])
    keys = np.concatenate(face_keys)
    at = np.concatenate(face_at)
    by_key = np.argsort(keys)
    keys, at = keys[by_key], at[by_key]

    triangles = _rows(triangles)
    for (cx, begin, end), p, dest in zip(boxes, pieces, where):
        slot = np.searchsorted(keys, p.foreign_keys)
        if len(p.foreign_keys) and not (slot.max() < len(keys) and np.array_equal(keys[slot], p.foreign_keys)):
            raise Error("vkiso.dask: a chunk's triangle names a vertex no chunk owns (internal error)")
        # Own corners to their joined index, foreign ones through the keys.
        resolve = np.concatenate([dest, at[slot]]).astype(np.uint32)
        rows = _destinations(p.triangle_rows, triangle_starts[begin[2]:end[2], begin[1]:end[1], cx].ravel())
        corners = resolve[p.corners]
        if len(corners) and corners.max() >= n_vertices:
            raise Error("vkiso.dask: a joined triangle names a vertex past the mesh (internal error)")
        triangles[rows] = _rows(corners)
    return mesh


def extract(dask_array: da.Array, iso: float, method: str = "mc", spacing: Sequence[float] = (1, 1, 1),
            origin: Sequence[float] = (0, 0, 0), drop_degenerate: bool = False, order: str = "zyx",
            affine: npt.ArrayLike | None = None, inside: str = "below") -> Mesh:
    """The iso-surface of a chunked Dask array, extracted chunk by chunk on
    Dask's workers, as one vkiso.Mesh.

    Parameters
    ----------
    dask_array : dask.array.Array
        A 3-D array, chunked any way on any axis (chunks of one plane and
        uneven chunks included), of any dtype vkiso.extract takes; each
        chunk is read by the worker that extracts it (an array from
        ``dask.array.from_zarr`` is read lazily there).
    iso : float
        The iso-value; a sample is inside where ``value >= iso``.
    method : str
        One of ``vkiso.methods``: "mc", "mt5", "mt6", "ccl", "mc33".
    spacing, origin : sequence of 3 floats
        (x, y, z), world units, as for vkiso.extract.
    drop_degenerate : bool
        Collapse the zero-area triangles of samples equal to the iso, as
        vkiso.extract does. A global step: it runs on the client, on the
        joined mesh.
    order : {"zyx", "xyz"}
        The array's axis order, as for vkiso.extract (the memory layout of
        the chunks does not matter: each is made contiguous on its worker).
    affine : array_like, optional
        A 4 x 4 index-to-world matrix instead of spacing and origin.
    inside : {"below", "above"}
        The object's side of the iso; the triangles face out of it.

    Returns
    -------
    vkiso.Mesh
        ``vkiso.extract(dask_array.compute(), iso, method, ...)``'s mesh,
        byte for byte: positions, normals and triangles in the same order.

    Raises
    ------
    TypeError
        `dask_array` is not a Dask array or its dtype holds no numbers.
    ValueError
        A wrong number of axes, an axis of fewer than 2 samples, an unknown
        method or order, a NaN or infinite iso; vkiso.Error (a ValueError)
        for a NaN or infinite sample, named by its (x, y, z) grid index.

    Notes
    -----
    Every chunk is one task, extracted on one thread of the worker that runs
    it, from the chunk and a halo of 4 samples on every side (or the grid's
    border); halos are sliced from the neighbouring chunks, so a chunk may
    be smaller than its halo. Only the chunk's share of the mesh comes
    back: its vertices and triangles and what the join needs (counts per
    x-row and the keys of the vertices on its faces).

    Examples
    --------
    >>> import numpy as np, dask.array as da, vkiso, vkiso.dask
    >>> z, y, x = np.mgrid[:40, :36, :32]
    >>> field = np.sqrt((x - 15.5)**2 + (y - 17.5)**2 + (z - 19.5)**2).astype(np.float32)
    >>> chunked = da.from_array(field, chunks=(7, 11, 16))
    >>> mesh = vkiso.dask.extract(chunked, 12.0, method="mc")
    >>> mesh == vkiso.extract(field, 12.0, method="mc", device="cpu")
    True
    >>> mesh.triangle_count > 0
    True
    """
    arr, iso_value = _check_input(dask_array, iso, method, order)
    spacing3 = _triple(spacing, "spacing")
    origin3 = _triple(origin, "origin")
    matrix = _affine(affine, spacing, origin)
    side = _inside(inside)
    on_grid = bool(drop_degenerate)  # the frame and facing then come after the global drop

    boxes, tasks = _tasks(arr, iso_value, str(method), spacing3, origin3, matrix, side, on_grid)
    pieces = [_Piece(*values) for values in dask.compute(*tasks)]
    _check_range(pieces, spacing3, matrix)
    mesh = _join(arr.shape, arr.chunks, boxes, pieces)
    if on_grid:
        mesh = _vkiso.finish_joined(mesh, True, spacing3, origin3, matrix, side)
    return mesh
