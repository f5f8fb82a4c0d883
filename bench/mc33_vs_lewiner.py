#!/usr/bin/python3
"""vkiso's mc33 beside scikit-image's marching_cubes(method="lewiner"), cell by
cell: which cells triangulate differently, and for each whether the difference
is only a tiling or a topology, and which side has the trilinear interpolant's
topology there. Prints Markdown tables; --csv writes the differing cells.

    PYTHONPATH=build/python /usr/bin/python3 bench/mc33_vs_lewiner.py
    /usr/bin/python3 bench/mc33_vs_lewiner.py --csv /tmp/cells.csv --examples 5 --transpose

About 3 minutes on ch2 (2 loaded cores): 300,000 differing cells, nearly all
a quad's other diagonal; the oracle samples only the ambiguous ones.

Both run on the same float32 array, in index space (spacing 1). vkiso puts a
sample inside where value >= iso, scikit-image where value > level; the two
agree where no sample equals the iso (ch2 is u8, 49.5 is no sample). Where one
does, the iso is nudged up to the next float32 and the script says so.

Method.
- Every vertex is named by the lattice edge it lies on (two integer
  coordinates) or, with no integer coordinate, is an interior vertex of the
  cell floor(v). A triangle belongs to the one cell that holds all three of its
  vertices (an edge vertex is in the 4 cells round its edge).
- A cell differs where the multisets of its triangles, as sets of vertex
  names, differ. Its class is Lewiner's case (scikit-image's own CASES table,
  0-14) and its number of ambiguous faces.
- Each side's triangles in a differing cell give its surface components: the
  cut edges each one meets, its boundary segments on the faces and its genus.
  Equal on both sides: a TILING difference. Otherwise TOPOLOGICAL, and the
  oracle decides: the face curves from the exact bilinear decider (float64),
  and the components from the interpolant sampled on (N+1)^3 points of the cell
  (--fine) and extracted there with skimage's lorensen (Etiene et al. 2012):
  which cut edges each fine component meets (genus 0: inside one cell a
  trilinear level set is disks and tubes). Topological verdicts, and a tiling
  the first sampling disagrees with, are checked at a second resolution
  (--fine2); where the two disagree the cell is "unclear". Where nothing is ambiguous (no ambiguous face, not case 4) the
  truth is one disk through every cut edge, without sampling. The margin of a
  cell is the smallest |value| of the interpolant at a face or body saddle
  inside the cell, over the largest |corner - iso|; where a face's saddle is
  exactly at the iso the cell is a "tie" (a cross on the face: each side is a
  limit of right, vkiso joins the inside corners there by its >= rule).
- For each topological cell the script replays scikit-image's own decision
  (the_big_switch, test_face, test_internal of _marching_cubes_lewiner_cy.pyx,
  with its tables) and names the test that chose the cell's tiling: "fell off
  the end" is the Cython port's test_internal reaching its end without a
  return for codes 5 and 10, where Lewiner's C code (mc_meta/MarchingCubes.cpp)
  returns s<0; "face tests only" is a branch that takes a tiling without an
  interior test.

The counts depend on the axis order: ch2 as nibabel gives it (--transpose),
lewiner 712,646 vertices and 1,416,592 triangles, mc33 712,166 and 1,415,076;
as vkiso.read_volume gives it, 712,644 and 1,416,520 against 712,179 and
1,415,094. Lewiner's tests are not symmetric under the cube's symmetries;
mc33's tilings of a few cells with an interior vertex, and of two cells with
two face saddles exactly at the iso, change with it.
"""

import argparse
import base64
import csv
import functools
import sys
import time
from collections import Counter, defaultdict

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
import skimage
import skimage.measure
from skimage.measure import _marching_cubes_lewiner_luts as lewiner_luts

import vkiso

CH2 = "/usr/share/mricron/templates/ch2.nii.gz"

# scikit-image's corner order (v0..v7) as offsets in array axes (i, j, k) = (z, y, x).
SK_CORNERS = [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0), (1, 0, 0), (1, 0, 1), (1, 1, 1), (1, 1, 0)]


def lewiner_cases():
    shape, text = lewiner_luts.CASES
    return np.frombuffer(base64.decodebytes(text.encode()), np.int8).reshape(shape)[:, 0]


# ---------------------------------------------------------------- cell geometry
# A cell's local edge: axis a, and its offsets (0/1) on the two other axes in
# increasing order: local id a*4 + o1 + 2*o2. 12 is the interior vertex.
def other_axes(a):
    return [b for b in range(3) if b != a]


def local_edge(axis, offs):
    return axis * 4 + offs[0] + 2 * offs[1]


def edge_on_face(e, fa, fs):
    """Whether local edge e lies on face (axis fa, side fs)."""
    a = e // 4
    if a == fa:
        return False
    o = {other_axes(a)[0]: e % 2, other_axes(a)[1]: (e // 2) % 2}
    return o[fa] == fs


FACE_EDGES = {(fa, fs): [e for e in range(12) if edge_on_face(e, fa, fs)] for fa in range(3) for fs in range(2)}


def corner_edges(corner):
    """The 3 local edges at a corner (d0, d1, d2)."""
    out = []
    for a in range(3):
        b, c = other_axes(a)
        out.append(local_edge(a, (corner[b], corner[c])))
    return out


def face_segments(w):
    """The interpolant's curves on the cell's faces, each as the pair of local
    cut edges it joins (the bilinear asymptotic decider, in float64), and the
    number of ambiguous faces and of ties (saddle exactly at the iso)."""
    segs, n_amb, ties, margins = [], 0, 0, []
    for fa in range(3):
        p, q = other_axes(fa)
        for fs in range(2):
            def corner(x, y):
                c = [0, 0, 0]
                c[fa], c[p], c[q] = fs, x, y
                return tuple(c)
            val = {(x, y): w[corner(x, y)] for x in (0, 1) for y in (0, 1)}
            ins = {k: v >= 0 for k, v in val.items()}

            def cedges(x, y):  # the face's two edges at its corner (x, y)
                return (local_edge(p, sorted_offs(p, {fa: fs, q: y})), local_edge(q, sorted_offs(q, {fa: fs, p: x})))
            cuts = [e for e in FACE_EDGES[(fa, fs)] if cut(w, e)]
            if len(cuts) == 2:
                segs.append(frozenset(cuts))
            elif len(cuts) == 4:
                n_amb += 1
                diag_in = [(0, 0), (1, 1)] if ins[(0, 0)] else [(1, 0), (0, 1)]
                diag_out = [(1, 0), (0, 1)] if ins[(0, 0)] else [(0, 0), (1, 1)]
                det = val[diag_in[0]] * val[diag_in[1]] - val[diag_out[0]] * val[diag_out[1]]
                denom = val[diag_in[0]] + val[diag_in[1]] - val[diag_out[0]] - val[diag_out[1]]
                margins.append(abs(det / denom))
                if det == 0:
                    ties += 1
                # Inside joined: each outside corner is cut off alone; else each inside corner.
                for c in (diag_out if det >= 0 else diag_in):
                    segs.append(frozenset(cedges(*c)))
    return segs, n_amb, ties, margins


def sorted_offs(axis, offs):
    b, c = other_axes(axis)
    return (offs[b], offs[c])


def cut(w, e):
    a = e // 4
    b, c = other_axes(a)
    lo = [0, 0, 0]
    lo[b], lo[c] = e % 2, (e // 2) % 2
    hi = list(lo)
    hi[a] = 1
    return (w[tuple(lo)] >= 0) != (w[tuple(hi)] >= 0)


def trilinear(w, x, y, z):
    return (w[0, 0, 0] * (1 - x) * (1 - y) * (1 - z) + w[1, 0, 0] * x * (1 - y) * (1 - z)
            + w[0, 1, 0] * (1 - x) * y * (1 - z) + w[0, 0, 1] * (1 - x) * (1 - y) * z
            + w[1, 1, 0] * x * y * (1 - z) + w[1, 0, 1] * x * (1 - y) * z
            + w[0, 1, 1] * (1 - x) * y * z + w[1, 1, 1] * x * y * z)


def body_saddles(w):
    """|value| of the interpolant at its critical points inside the cell (there are
    at most two; closed form after shifting away the quadratic terms)."""
    a0 = w[0, 0, 0]
    b, c, d = w[1, 0, 0] - a0, w[0, 1, 0] - a0, w[0, 0, 1] - a0
    e = w[1, 1, 0] - w[1, 0, 0] - w[0, 1, 0] + a0
    f = w[1, 0, 1] - w[1, 0, 0] - w[0, 0, 1] + a0
    g = w[0, 1, 1] - w[0, 1, 0] - w[0, 0, 1] + a0
    h = w[1, 1, 1] - w[1, 1, 0] - w[1, 0, 1] - w[0, 1, 1] + w[1, 0, 0] + w[0, 1, 0] + w[0, 0, 1] - a0
    if abs(h) < 1e-12:
        return []
    al, be, ga = g / h, f / h, e / h  # x = u - al, y = v - be, z = s - ga
    p, q, r = b - f * e / h, c - g * e / h, d - g * f / h
    if min(abs(p), abs(q), abs(r)) < 1e-12:
        return []
    m2 = -p * q * r / h ** 3
    if m2 <= 0:
        return []
    out = []
    for m in (np.sqrt(m2), -np.sqrt(m2)):
        x, y, z = -m * h / p - al, -m * h / q - be, -m * h / r - ga
        if 0 < x < 1 and 0 < y < 1 and 0 < z < 1:
            out.append(abs(trilinear(w, x, y, z)))
    return out


# ---------------------------------------------------------------- scikit-image's path
# Enough of scikit-image's lewiner decision (_marching_cubes_lewiner_cy.pyx:
# the_big_switch, test_face, test_internal) to say which of its tests chose a
# cell's triangles, on values v0..v7 - iso in its corner order.
@functools.lru_cache(maxsize=None)
def lut(name):
    shape, text = getattr(lewiner_luts, name)
    return np.frombuffer(base64.decodebytes(text.encode()), np.int8).reshape(shape)


FLT_EPSILON = float(np.finfo(np.float32).eps)
FACE_CORNERS = {1: (0, 4, 5, 1), 2: (1, 5, 6, 2), 3: (2, 6, 7, 3), 4: (3, 7, 4, 0), 5: (0, 3, 2, 1), 6: (4, 7, 6, 5)}
# test_internal's reference edges: the edge (a, b) cut at t, and the parallel edges giving Bt, Ct, Dt.
REF_EDGES = {0: ((0, 1), (3, 2), (7, 6), (4, 5)), 1: ((1, 2), (0, 3), (4, 7), (5, 6)), 2: ((2, 3), (1, 0), (5, 4), (6, 7)),
             3: ((3, 0), (2, 1), (6, 5), (7, 4)), 4: ((4, 5), (7, 6), (3, 2), (0, 1)), 5: ((5, 6), (4, 7), (0, 3), (1, 2)),
             6: ((6, 7), (5, 4), (1, 0), (2, 3)), 7: ((7, 4), (6, 5), (2, 1), (3, 0)), 8: ((0, 4), (3, 7), (2, 6), (1, 5)),
             9: ((1, 5), (0, 4), (3, 7), (2, 6)), 10: ((2, 6), (1, 5), (0, 4), (3, 7)), 11: ((3, 7), (2, 6), (1, 5), (0, 4))}


def sk_test_face(v, face):
    a, b, c, d = (v[i] for i in FACE_CORNERS[abs(face)])
    acbd = a * c - b * d
    if -FLT_EPSILON < acbd < FLT_EPSILON:
        return face >= 0
    return face * a * acbd >= 0


def sk_test_internal(v, case, config, s):
    """(result, how): how names the branch, "fell off the end" where the Cython
    port returns 0 and Lewiner's C code would reach its final `return s<0`."""
    if case in (4, 10):
        a = (v[4] - v[0]) * (v[6] - v[2]) - (v[7] - v[3]) * (v[5] - v[1])
        b = v[2] * (v[4] - v[0]) + v[0] * (v[6] - v[2]) - v[1] * (v[7] - v[3]) - v[3] * (v[5] - v[1])
        t = -b / (2 * a + FLT_EPSILON)
        if t < 0 or t > 1:
            return s > 0, "t outside [0, 1]"
        at, bt, ct, dt = (v[p] + (v[q] - v[p]) * t for p, q in ((0, 4), (3, 7), (2, 6), (1, 5)))
    else:
        name, col = {6: ("TEST6", 2), 7: ("TEST7", 4), 12: ("TEST12", 3)}[case]
        edge = int(lut(name)[config, col])
        (p0, q0), *rest = REF_EDGES[edge]
        t = v[p0] / (v[p0] - v[q0] + FLT_EPSILON)
        at = 0.0
        bt, ct, dt = (v[p] + (v[q] - v[p]) * t for p, q in rest)
    test = (at >= 0) + 2 * (bt >= 0) + 4 * (ct >= 0) + 8 * (dt >= 0)
    if test == 5 and not at * ct - bt * dt < FLT_EPSILON or test == 10 and not at * ct - bt * dt >= FLT_EPSILON:
        return False, f"code {test}, fell off the end"
    return (s < 0 if test in (7, 11, 13, 14, 15) else s > 0), f"code {test}"


def sk_path(v, case, config):
    """Which interior test scikit-image ran on the cell and how it came out."""
    if case == 4:
        s = int(lut("TEST4")[config])
    elif case == 6 and not sk_test_face(v, int(lut("TEST6")[config, 0])):
        s = int(lut("TEST6")[config, 1])
    elif case == 7 and all(sk_test_face(v, int(lut("TEST7")[config, i])) for i in range(3)):
        s = int(lut("TEST7")[config, 3])
    elif case in (10, 12) and not any(sk_test_face(v, int(lut(f"TEST{case}")[config, i])) for i in range(2)):
        s = int(lut(f"TEST{case}")[config, 2])
    elif case == 13:
        return "case 13 (not replicated)"
    else:
        name, cols = {3: ("TEST3", None), 6: ("TEST6", 1), 7: ("TEST7", 3), 10: ("TEST10", 2), 12: ("TEST12", 2)}.get(case, ("", 0))
        codes = [] if not name else [lut(name)[config]] if cols is None else lut(name)[config, :cols]
        return "face tests only: " + "".join("T" if sk_test_face(v, int(c)) else "F" for c in codes)
    result, how = sk_test_internal(v, case, config, s)
    return f"interior test {how} (s {s:+d}) -> {result}"


# ---------------------------------------------------------------- surfaces in a cell
def components(tris):
    """tris: list of triples of local vertex ids (0-11 edges, 12 interior).
    Returns (signature, info): signature a sorted tuple of components, each
    (cut edges, boundary segments, genus); info flags non-manifold edges and
    boundary edges off the faces."""
    parent = list(range(len(tris)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    edge_tris = defaultdict(list)
    for t, tri in enumerate(tris):
        for u, v in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            edge_tris[frozenset((u, v))].append(t)
    for ts in edge_tris.values():
        for t in ts[1:]:
            parent[find(t)] = find(ts[0])
    groups = defaultdict(list)
    for t in range(len(tris)):
        groups[find(t)].append(t)
    comps, nonmanifold, off_face = [], 0, 0
    for ts in groups.values():
        verts = set(v for t in ts for v in tris[t])
        edges = Counter(e for t in ts for e in (frozenset((tris[t][0], tris[t][1])), frozenset((tris[t][1], tris[t][2])),
                                                frozenset((tris[t][2], tris[t][0]))))
        nonmanifold += sum(1 for n in edges.values() if n > 2)
        boundary = [e for e, n in edges.items() if n == 1]
        for e in boundary:
            u, v = tuple(e)
            if 12 in e or not any(edge_on_face(u, fa, fs) and edge_on_face(v, fa, fs) for fa, fs in FACE_EDGES):
                off_face += 1
        chi = len(verts) - len(edges) + len(ts)
        loops = n_cycles(boundary)
        genus = (2 - chi - loops) / 2
        comps.append((tuple(sorted(v for v in verts if v < 12)), tuple(sorted(tuple(sorted(e)) for e in boundary)), genus))
    return tuple(sorted(comps)), {"nonmanifold": nonmanifold, "off_face": off_face}


def n_cycles(edges):
    parent = {}

    def find(i):
        parent.setdefault(i, i)
        while parent[i] != i:
            i = parent[i]
        return i
    for e in edges:
        u, v = tuple(e)
        parent[find(u)] = find(v)
    return len({find(v) for e in edges for v in e})


_BASES = {}


def oracle(w, n):
    """The interpolant's components in the cell, sampled on (n+1)^3 points:
    a sorted tuple of (cut edges met, boundary segments, 0), or None where
    the sampling is inconsistent (a cut edge met by no or two pieces)."""
    if n not in _BASES:
        t = np.linspace(0.0, 1.0, n + 1)
        x, y, z = np.meshgrid(t, t, t, indexing="ij")
        _BASES[n] = {c: (x if c[0] else 1 - x) * (y if c[1] else 1 - y) * (z if c[2] else 1 - z) for c in SK_CORNERS}
    fine = sum(w[c] * b for c, b in _BASES[n].items())
    fine[fine == 0] = 1e-30  # value == iso is inside, as in vkiso
    verts, faces, _, _ = skimage.measure.marching_cubes(fine, 0.0, method="lorensen")
    verts, weld = np.unique(verts, axis=0, return_inverse=True)  # scikit-image repeats some vertices on the last layer
    faces = weld.ravel()[faces]
    nv = len(verts)
    adj = scipy.sparse.coo_matrix((np.ones(3 * len(faces)), (faces.ravel(), np.roll(faces, 1, axis=1).ravel())),
                                  shape=(nv, nv))
    ncomp, label = scipy.sparse.csgraph.connected_components(adj, directed=False)
    on_bound = (verts == 0) | (verts == n)
    met = defaultdict(list)
    for vi in np.nonzero(on_bound.sum(1) == 2)[0]:
        a = int(np.argmin(on_bound[vi]))
        b, c = other_axes(a)
        met[local_edge(a, (int(verts[vi, b] / n), int(verts[vi, c] / n)))].append(int(label[vi]))
    cuts = [e for e in range(12) if cut(w, e)]
    if sorted(met) != cuts or any(len(v) != 1 for v in met.values()):
        return None
    segs, _, _, _ = face_segments(w)
    # A trilinear level set has no handle inside a cell (every component is a disk or a tube), so genus 0.
    by_comp = defaultdict(list)
    for e, labs in met.items():
        by_comp[labs[0]].append(e)
    out = []
    for es in by_comp.values():
        es = tuple(sorted(es))
        out.append((es, tuple(sorted(tuple(sorted(s)) for s in segs if set(s) <= set(es))), 0.0))
    return tuple(sorted(out))


# ---------------------------------------------------------------- whole meshes
def name_vertices(verts, shape):
    """Each vertex's name: 3 * lattice point + axis for an edge vertex,
    3 * prod(shape) + cell for an interior one; and its candidate cell ranges."""
    v = np.asarray(verts, np.float64)
    isint = v == np.round(v)
    nint = isint.sum(1)
    if (nint == 3).any():
        sys.exit(f"{int((nint == 3).sum())} vertices lie on samples: the iso equals a sample")
    base = np.floor(v).astype(np.int64)
    edge = nint == 2
    axis = np.argmin(isint, axis=1)
    lin = np.ravel_multi_index(base.T, shape)
    names = np.where(edge, 3 * lin + axis, 3 * int(np.prod(shape)) + lin)
    lo, hi = base.copy(), base.copy()
    lo[edge] -= isint[edge]  # an edge vertex: cells p - 1 and p across its edge's two integer axes
    return names, lo, hi, int((nint == 1).sum())


def triangles_by_cell(verts, faces, shape):
    """Each triangle's cell, its vertex names (sorted) and its vertices as the
    cell's local ids (0-11 edges, 12 the interior vertex)."""
    names, lo, hi, n_interior_1int = name_vertices(verts, shape)
    f = faces.astype(np.int64)
    tlo = np.maximum(np.maximum(lo[f[:, 0]], lo[f[:, 1]]), lo[f[:, 2]])
    thi = np.minimum(np.minimum(hi[f[:, 0]], hi[f[:, 1]]), hi[f[:, 2]])
    tlo = np.maximum(tlo, 0)
    thi = np.minimum(thi, np.asarray(shape) - 2)
    if (tlo > thi).any():
        sys.exit(f"{int((tlo > thi).any(1).sum())} triangles have no common cell")
    # A triangle whose three vertices lie on one face's edges lies in that face,
    # in both cells of it. Both meshes write a cell's triangles one after another,
    # so it goes to the cell of the triangle before or after it that is one of the two.
    in_face = np.nonzero((tlo != thi).any(1))[0]
    cell3 = tlo.copy()
    unresolved = 0
    for t in in_face:
        for u in (t - 1, t + 1, t - 2, t + 2):
            if 0 <= u < len(f) and not (tlo[u] != thi[u]).any() and (tlo[t] <= tlo[u]).all() and (tlo[u] <= thi[t]).all():
                cell3[t] = tlo[u]
                break
        else:
            unresolved += 1
    cell = np.ravel_multi_index(cell3.T, shape)
    n_all = int(np.prod(shape))
    vn = names[f]
    interior = vn >= 3 * n_all
    pt = np.stack(np.unravel_index(np.where(interior, 0, vn // 3), shape), axis=-1)  # m x 3 x 3
    axis = vn % 3
    off = pt - cell3[:, None, :]
    o1 = np.where(axis == 0, off[..., 1], off[..., 0])
    o2 = np.where(axis == 2, off[..., 1], off[..., 2])
    local = np.where(interior, 12, axis * 4 + o1 + 2 * o2)
    if (interior & (vn - 3 * n_all != cell[:, None])).any() or ((~interior) & ((o1 < 0) | (o1 > 1) | (o2 < 0) | (o2 > 1))).any():
        sys.exit("a triangle's vertex is not in its cell")
    keys = np.sort(vn, axis=1)
    n_int = int((names >= 3 * n_all).sum())
    return cell, keys, local, {"vertices": len(verts), "triangles": len(faces), "interior": n_int,
                               "in_face": len(in_face), "in_face_unresolved": unresolved,
                               "interior_1int": n_interior_1int}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--volume", default=CH2, help="a volume vkiso.read_volume reads (default ch2)")
    p.add_argument("--iso", type=float, default=49.5)
    p.add_argument("--device", default="cpu", help="vkiso device")
    p.add_argument("--transpose", action="store_true",
                   help="run both on the array's transpose (nibabel's x, y, z order; lewiner's counts change with it)")
    p.add_argument("--fine", type=int, default=48, help="oracle's samples per cell edge")
    p.add_argument("--fine2", type=int, default=67, help="second resolution to confirm topological verdicts")
    p.add_argument("--max-cells", type=int, help="look at only the first this many differing cells")
    p.add_argument("--csv", help="write the differing cells here")
    p.add_argument("--examples", type=int, default=3, help="cells to print per verdict where a side is wrong")
    args = p.parse_args()

    start = time.perf_counter()
    vol = vkiso.read_volume(args.volume)[0]
    a = np.ascontiguousarray(vol.T if args.transpose else vol, np.float32)
    iso = np.float32(args.iso)
    while (a == iso).any():
        iso = np.nextafter(iso, np.float32(np.inf))
    if iso != np.float32(args.iso):
        print(f"note: samples equal {args.iso}; iso nudged to {float(iso)!r}")
    shape = a.shape

    mesh = vkiso.extract(a, float(iso), method="mc33", device=args.device)
    v_verts, v_faces = np.asarray(mesh.positions)[:, ::-1], np.asarray(mesh.triangles)
    s_verts, s_faces, _, _ = skimage.measure.marching_cubes(a, float(iso), method="lewiner")
    sides = {}
    for side, (vv, ff) in (("vkiso mc33", (v_verts, v_faces)), ("skimage lewiner", (s_verts, s_faces))):
        sides[side] = triangles_by_cell(vv, ff, shape)
    (vc, vk, vl, vinfo), (sc, sk, sl, sinfo) = sides["vkiso mc33"], sides["skimage lewiner"]
    t_extract = time.perf_counter() - start

    rows = np.concatenate([np.column_stack([vc, vk]), np.column_stack([sc, sk])])
    uniq, inv = np.unique(rows, axis=0, return_inverse=True)
    inv = inv.ravel()
    cv = np.bincount(inv[:len(vc)], minlength=len(uniq))
    cs = np.bincount(inv[len(vc):], minlength=len(uniq))
    diff_cells = np.unique(uniq[cv != cs, 0])
    vk_edges = np.unique(vk[vk < 3 * a.size])
    sk_edges = np.unique(sk[sk < 3 * a.size])

    order_v, order_s = np.argsort(vc, kind="stable"), np.argsort(sc, kind="stable")
    vc_sorted, sc_sorted = vc[order_v], sc[order_s]
    cases = lewiner_cases()
    configs = lut("CASES")[:, 1]

    def cell_tris(cell, cs_sorted, order, local):
        lo, hi = np.searchsorted(cs_sorted, cell), np.searchsorted(cs_sorted, cell, side="right")
        return [tuple(int(x) for x in t) for t in local[order[lo:hi]]]

    print(f"{len(diff_cells):,} differing cells, {time.perf_counter() - start:.1f} s", file=sys.stderr)
    records = []
    for count, cell in enumerate(diff_cells[:args.max_cells]):
        if count % 500 == 0:
            print(f"  {count:,} cells, {time.perf_counter() - start:.1f} s", file=sys.stderr)
        c3 = np.unravel_index(int(cell), shape)
        w = a[c3[0]:c3[0] + 2, c3[1]:c3[1] + 2, c3[2]:c3[2] + 2].astype(np.float64) - float(iso)
        index = sum(1 << n for n, o in enumerate(SK_CORNERS) if w[o] > 0)
        tv = cell_tris(cell, vc_sorted, order_v, vl)
        ts = cell_tris(cell, sc_sorted, order_s, sl)
        sig_v, info_v = components(tv)
        sig_s, info_s = components(ts)
        _, n_amb, ties, fmargins = face_segments(w)
        margin = min(fmargins + body_saddles(w), default=float("inf")) / np.abs(w).max()
        rec = {"cell": tuple(int(x) for x in c3), "case": int(cases[index]), "index": index, "ambiguous_faces": n_amb,
               "face_ties": ties, "tris_vkiso": len(tv), "tris_lewiner": len(ts),
               "centre_vkiso": any(12 in t for t in tv), "centre_lewiner": any(12 in t for t in ts),
               "comps_vkiso": len(sig_v), "comps_lewiner": len(sig_s),
               "nonmanifold": info_v["nonmanifold"] + info_s["nonmanifold"], "off_face": info_v["off_face"] + info_s["off_face"],
               "margin": margin, "corners": [float(w[o]) + float(iso) for o in SK_CORNERS]}
        case = int(cases[index])
        if n_amb == 0 and case != 4:
            # No ambiguous face and no interior ambiguity: one disk through every cut edge.
            segs = face_segments(w)[0]
            truth = ((tuple(e for e in range(12) if cut(w, e)), tuple(sorted(tuple(sorted(x)) for x in segs)), 0.0),)
        else:
            truth = oracle(w, args.fine)
        if sig_v == sig_s:
            rec["kind"] = "tiling"
            if truth != sig_v and truth is not None and not (n_amb == 0 and case != 4):
                truth2 = oracle(w, args.fine2)
                truth = truth2 if truth2 == sig_v else (truth if truth == truth2 else None)
            if truth == sig_v:
                rec["verdict"] = "both right"
            elif ties or margin < 1e-9:
                rec["verdict"] = "tie"
            else:
                rec["verdict"] = "unclear" if truth is None else "both wrong"
        else:
            truth2 = oracle(w, args.fine2) if truth is not None and not (n_amb == 0 and case != 4) else truth
            rec["kind"] = "topological"
            if ties or margin < 1e-9:
                rec["verdict"] = "tie"  # a saddle exactly at the iso: either side is a limit of right
            elif truth is None or truth != truth2:
                rec["verdict"] = "unclear"
            else:
                ok_v, ok_s = sig_v == truth, sig_s == truth
                rec["verdict"] = {(True, False): "vkiso right", (False, True): "lewiner right",
                                  (False, False): "both wrong"}[(ok_v, ok_s)]
            rec["comps_truth"] = len(truth) if truth else None
            rec["lewiner_path"] = sk_path([w[o] for o in SK_CORNERS], case, int(configs[index]))
        records.append(rec)
    t_total = time.perf_counter() - start

    print(f"scikit-image {skimage.__version__}, numpy {np.__version__}; {args.volume} {shape} at iso {float(iso)}, "
          f"index space; vkiso device {args.device}; oracle {args.fine}^3 and {args.fine2}^3 per cell\n")
    print("| | vertices | interior vertices | triangles | triangles in a face | cells with an interior vertex |")
    print("|---|---:|---:|---:|---:|---:|")
    for side, (c, k, _, info) in sides.items():
        centre_cells = len(np.unique(c[(k >= 3 * a.size).any(1)]))
        print(f"| {side} | {info['vertices']:,} | {info['interior']:,} | {info['triangles']:,} | "
              f"{info['in_face']} | {centre_cells:,} |")
    same_edges = np.array_equal(vk_edges, sk_edges)
    print(f"\nEdge vertices: {'the same lattice edges on both sides' if same_edges else 'DIFFER'} "
          f"({len(vk_edges):,}). Cells whose triangles differ: {len(diff_cells):,} of "
          f"{len(np.union1d(vc, sc)):,} cut cells. Triangles in a face: "
          f"{vinfo['in_face'] + sinfo['in_face']}, each given to the cell of a triangle written beside it "
          f"({vinfo['in_face_unresolved'] + sinfo['in_face_unresolved']} left unresolved).\n")

    def table(key_fn, title, rows=records):
        groups = defaultdict(list)
        for r in rows:
            groups[key_fn(r)].append(r)
        verdicts = ["both right", "vkiso right", "lewiner right", "both wrong", "tie", "unclear"]
        print(f"| {title} | cells | tiling | topological | Δ triangles (vkiso − lewiner) | interior vertex vkiso / lewiner | "
              + " | ".join(verdicts) + " |")
        print("|---|---:|---:|---:|---:|---:|" + "---:|" * len(verdicts))
        for key in sorted(groups):
            g = groups[key]
            vc_ = Counter(r["verdict"] for r in g)
            kinds = Counter(r["kind"] for r in g)
            dt = sum(r["tris_vkiso"] - r["tris_lewiner"] for r in g)
            cen = f"{sum(r['centre_vkiso'] for r in g)} / {sum(r['centre_lewiner'] for r in g)}"
            print(f"| {key} | {len(g)} | {kinds['tiling']} | {kinds['topological']} | {dt:+d} | {cen} | "
                  + " | ".join(str(vc_[v]) for v in verdicts) + " |")
        g = rows
        vc_ = Counter(r["verdict"] for r in g)
        kinds = Counter(r["kind"] for r in g)
        print(f"| all | {len(g)} | {kinds['tiling']} | {kinds['topological']} | "
              f"{sum(r['tris_vkiso'] - r['tris_lewiner'] for r in g):+d} | "
              f"{sum(r['centre_vkiso'] for r in g)} / {sum(r['centre_lewiner'] for r in g)} | "
              + " | ".join(str(vc_[v]) for v in verdicts) + " |\n")

    table(lambda r: f"case {r['case']:2d}, {r['ambiguous_faces']} ambiguous faces", "class")
    bad = Counter(r["verdict"] for r in records if r["nonmanifold"] or r["off_face"])
    if bad:
        print(f"Cells with a non-manifold edge or a boundary edge off the faces (either side): {dict(bad)}\n")
    table(lambda r: f"case {r['case']:2d}: {r['lewiner_path']}", "topological cells by scikit-image's interior test",
          [r for r in records if r["kind"] == "topological"])
    margins = [r["margin"] for r in records if r["kind"] == "topological"]
    if margins:
        print(f"Topological cells' margin (saddle |value| / max |corner - iso|): min {min(margins):.3g}, "
              f"median {np.median(margins):.3g}; differing cells with a face saddle exactly at the iso: "
              f"{sum(r['face_ties'] > 0 for r in records)} cells\n")
    for verdict in ("lewiner right", "both wrong", "unclear", "tie", "vkiso right"):
        ex = [r for r in records if r["verdict"] == verdict][:args.examples]
        if ex:
            print(f"Examples, {verdict} (cell (i, j, k) = a[i:i+2, j:j+2, k:k+2]; corners in scikit-image's v0..v7 order):")
            for r in ex:
                print(f"- cell {r['cell']} case {r['case']} (index {r['index']}), {r['ambiguous_faces']} ambiguous faces, "
                      f"corners {[int(c) if c == int(c) else c for c in r['corners']]}: triangles {r['tris_vkiso']} / "
                      f"{r['tris_lewiner']}, components {r['comps_vkiso']} / {r['comps_lewiner']} "
                      f"(interpolant {r.get('comps_truth')}), margin {r['margin']:.3g}")
            print()
    print(f"{t_extract:.1f} s to extract and name, {t_total:.1f} s in all")

    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            fields = ["cell", "case", "index", "ambiguous_faces", "face_ties", "tris_vkiso", "tris_lewiner",
                      "centre_vkiso", "centre_lewiner", "comps_vkiso", "comps_lewiner", "comps_truth", "kind",
                      "verdict", "lewiner_path", "margin", "corners"]
            wr = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore")
            wr.writeheader()
            for r in records:
                wr.writerow({**r, "cell": " ".join(map(str, r["cell"])), "corners": " ".join(f"{c:g}" for c in r["corners"])})


if __name__ == "__main__":
    main()
