"""vkiso.marching_cubes against skimage.measure.marching_cubes on the same
arrays: vertices in the same axis order and frame (bounding boxes agree to a
cell), areas within 0.5 %, the same winding and normal directions, and ours
closed where the surface stays inside the grid."""

import os

import numpy as np
import pytest
import skimage.measure

import vkiso
from conftest import CH2


def sphere(shape=(40, 48, 56), r=15.0):
    z, y, x = np.meshgrid(*(np.arange(n, dtype=np.float64) for n in shape), indexing="ij")
    c = [(n - 1) / 2 + 0.3 for n in shape]
    return (np.sqrt((z - c[0]) ** 2 + (y - c[1]) ** 2 + (x - c[2]) ** 2) - r).astype(np.float32)


def edges_only_on_box_faces(verts, faces, hi):
    """True when every edge in one triangle only lies on a face of the box
    [0, hi] (where the grid cuts the surface), every other edge in exactly two."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]).astype(np.int64), axis=1)
    e = e[e[:, 0] != e[:, 1]]
    keys, counts = np.unique(e[:, 0] * len(verts) + e[:, 1], return_counts=True)
    if (counts > 2).any():
        return False
    open_keys = keys[counts == 1]
    open_edges = np.stack([open_keys // len(verts), open_keys % len(verts)], axis=1)
    a, b = verts[open_edges[:, 0]], verts[open_edges[:, 1]]
    on_face = ((a == 0) & (b == 0)) | ((a == hi) & (b == hi))
    return bool(on_face.any(axis=1).all())


def geometric_normals(verts, faces):
    v = verts.astype(np.float64)
    return np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])


def check_against_skimage(a, level, spacing, cell, expect_closed, skimage_method="lewiner"):
    ours = vkiso.marching_cubes(a, level, spacing=spacing, device="cpu")
    theirs = skimage.measure.marching_cubes(a, level, spacing=spacing, method=skimage_method)
    (v, f, n, val), (sv, sf, sn, sval) = ours, theirs
    # scikit-image's verts become float64 when it scales them by a spacing
    # other than 1; vkiso's are float32 (vkiso applies the spacing itself).
    assert v.dtype == np.float32 and sv.dtype in (np.float32, np.float64)
    assert n.dtype == sn.dtype == np.float32
    assert f.dtype == sf.dtype and val.dtype == sval.dtype == np.float32
    assert v.shape[1] == f.shape[1] == n.shape[1] == 3 and len(val) == len(v) and len(n) == len(v)
    # The same frame: the boxes agree to a cell along each of the array's axes.
    np.testing.assert_array_less(np.abs(v.min(0) - sv.min(0)), np.asarray(cell))
    np.testing.assert_array_less(np.abs(v.max(0) - sv.max(0)), np.asarray(cell))
    area, sarea = skimage.measure.mesh_surface_area(v, f), skimage.measure.mesh_surface_area(sv, sf)
    assert abs(area - sarea) / sarea < 0.005, (area, sarea)
    # Winding and normals as scikit-image's: each side's normals agree with
    # its faces' geometric normals the same way.
    def agreement(verts, faces, normals):
        g = geometric_normals(verts, faces)
        nn = normals[faces].sum(axis=1)
        return np.mean(np.sum(g * nn, axis=1) > 0)
    # (Noise in a scan makes a few faces disagree with their vertices.)
    ours_agree, theirs_agree = agreement(v, f, n), agreement(sv, sf, sn)
    assert min(ours_agree, 1 - ours_agree) < 0.05 and min(theirs_agree, 1 - theirs_agree) < 0.05
    assert (ours_agree > 0.5) == (theirs_agree > 0.5)
    # Normals point the same way (toward decreasing values) at nearby vertices.
    idx = np.linspace(0, len(v) - 1, 200).astype(int)
    nearest = np.array([np.argmin(((sv - v[i]) ** 2).sum(-1)) for i in idx])
    assert np.mean(np.sum(n[idx] * sn[nearest], axis=1) > 0.5) > 0.95
    # values: the same measure as scikit-image's, of the same magnitude.
    assert abs(np.median(val) - np.median(sval)) <= 0.25 * np.median(sval)
    hi = (np.asarray(a.shape) - 1) * np.asarray(spacing, dtype=np.float32)
    if expect_closed:
        m = vkiso.Mesh(v, f)
        figures = vkiso.measure(m)
        assert figures["closed"] and figures["misoriented_edges"] == 0
    assert edges_only_on_box_faces(v, f, hi.astype(np.float32))
    return ours, theirs


def test_sphere_matches_skimage():
    a = sphere()
    (v, f, n, val), (sv, sf, sn, sval) = check_against_skimage(a, 0.0, (1.0, 1.0, 1.0), (1, 1, 1),
                                                               expect_closed=True)
    # No ambiguous cell on a sphere: the same vertices (one per cut edge),
    # so, matched by position, the same values and nearly the same normals.
    assert len(v) == len(sv)
    ours, theirs = np.lexsort(v.T[::-1]), np.lexsort(sv.T[::-1])
    np.testing.assert_allclose(v[ours], sv[theirs], atol=1e-5)
    np.testing.assert_array_equal(val[ours], sval[theirs])
    assert np.sum(n[ours] * sn[theirs], axis=1).min() > 0.99


def test_sphere_with_spacing_matches_skimage():
    a = sphere()
    spacing = (2.0, 0.5, 1.5)  # in the array's axis order
    (v, f, _, _), _ = check_against_skimage(a, 0.0, spacing, spacing, expect_closed=True)
    # The sphere's centre, in the array's axis order and scaled.
    centre = np.array([(n - 1) / 2 + 0.3 for n in a.shape]) * spacing
    np.testing.assert_allclose((v.min(0) + v.max(0)) / 2, centre, atol=0.5 * max(spacing))


@pytest.mark.parametrize("method", ["mt5", "mt6", "ccl"])
def test_other_methods_close_to_skimage(method):
    a = sphere()
    v, f, _, _ = vkiso.marching_cubes(a, 0.0, method=method, device="cpu")
    sv, sf, _, _ = skimage.measure.marching_cubes(a, 0.0)
    area, sarea = skimage.measure.mesh_surface_area(v, f), skimage.measure.mesh_surface_area(sv, sf)
    assert abs(area - sarea) / sarea < 0.02
    assert vkiso.measure(vkiso.Mesh(v, f))["closed"]


def test_options_that_map():
    a = sphere()
    level = None  # the mean of min and max, as scikit-image takes it
    ours = vkiso.marching_cubes(a, level, device="cpu", method="lewiner", allow_degenerate=False)
    theirs = skimage.measure.marching_cubes(a, level)
    assert abs(skimage.measure.mesh_surface_area(ours[0], ours[1]) /
               skimage.measure.mesh_surface_area(theirs[0], theirs[1]) - 1) < 0.005
    # gradient_direction flips the winding only.
    asc = vkiso.marching_cubes(a, 0.0, gradient_direction="ascent", device="cpu")
    desc = vkiso.marching_cubes(a, 0.0, device="cpu")
    np.testing.assert_array_equal(asc[1], desc[1][:, ::-1])
    np.testing.assert_array_equal(asc[2], desc[2])
    # step_size: coarser, still the same surface.
    v, f, _, _ = vkiso.marching_cubes(a, 0.0, step_size=2, device="cpu")
    sv, sf, _, _ = skimage.measure.marching_cubes(a, 0.0, step_size=2)
    assert len(f) < 0.4 * len(desc[1])
    assert abs(skimage.measure.mesh_surface_area(v, f) / skimage.measure.mesh_surface_area(sv, sf) - 1) < 0.02
    # mask: the cells scikit-image keeps (upper corner True): half a sphere.
    mask = np.zeros(a.shape, dtype=bool)
    mask[: a.shape[0] // 2] = True
    v, f, _, _ = vkiso.marching_cubes(a, 0.0, mask=mask, device="cpu")
    sv, sf, _, _ = skimage.measure.marching_cubes(a, 0.0, mask=mask)
    assert abs(v[:, 0].max() - sv[:, 0].max()) <= 1.0
    assert abs(skimage.measure.mesh_surface_area(v, f) / skimage.measure.mesh_surface_area(sv, sf) - 1) < 0.01
    assert len(np.unique(f)) == len(v), "the mask leaves no unused vertex"


@pytest.mark.skipif(not os.path.exists(CH2), reason=f"{CH2} is missing: install mricron-data")
def test_ch2_matches_skimage():
    """The ch2 MRI at 49.5 (bench/compare_vtk.py's level); the head reaches
    the grid's faces, so its mesh is open there and only there."""
    a, spacing, origin, _ = vkiso.read_volume(CH2)
    assert a.dtype == np.uint8 and a.shape == (181, 217, 181)
    # Against Lorensen's Marching Cubes, the algorithm vkiso's mc is: every
    # check, area within 0.5 % (0.08 % measured; the same triangle count).
    (v, f, _, _), (sv, sf, _, _) = check_against_skimage(a, 49.5, spacing[::-1], spacing[::-1], expect_closed=False,
                                                         skimage_method="lorensen")
    assert abs(len(f) - len(sf)) <= 0.001 * len(sf)
    # Against scikit-image's default, Lewiner's MC33, which resolves the
    # scan's many ambiguous cells by the trilinear interior instead: 0.67 %
    # apart on this scan (docs/performance.md's table), so within 1 %.
    lv, lf, _, _ = skimage.measure.marching_cubes(a, 49.5, spacing=spacing[::-1])
    area, larea = skimage.measure.mesh_surface_area(v, f), skimage.measure.mesh_surface_area(lv, lf)
    assert abs(area - larea) / larea < 0.01
