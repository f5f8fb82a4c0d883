"""vkiso.marching_cubes follows scikit-image's own rules, checked against
skimage.measure.marching_cubes on the same arrays: a sample is inside when
it is > level; values and mask take the cell that made each triangle; normals
are the index-space gradient's; allow_degenerate=False leaves no zero-area
face; an all-False mask and "_lorensen" raise as scikit-image (0.20) does."""

import numpy as np
import pytest
import skimage.measure

import vkiso


def row_order(a, *last):
    """Rows sorted by position rounded to 1e-4 (so that float32 rounding of
    the same vertex cannot reorder them), then by `last`."""
    r = np.round(np.asarray(a, dtype=np.float64), 4)
    return np.lexsort(tuple(last) + (r[:, 2], r[:, 1], r[:, 0]))


def sorted_rows(a):
    return np.asarray(a, dtype=np.float64)[row_order(a)]


def same_vertices(ours, theirs):
    """The same vertex set (one per cut edge on both sides), positions within
    float32 rounding: equal cut edges, so an equal inside test."""
    assert len(ours) == len(theirs), (len(ours), len(theirs))
    np.testing.assert_allclose(sorted_rows(ours), sorted_rows(theirs), atol=2e-5)


def blob(shape=(7, 8, 9)):
    """A 0/1 block with a notch, away from the grid's faces."""
    a = np.zeros(shape, np.uint8)
    a[2:5, 2:6, 3:7] = 1
    a[3, 2, 3] = 0
    return a


DTYPES = [np.uint8, np.int8, np.uint16, np.int16, np.float32, np.int32, np.int64, np.float64, np.bool_]


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_binary_array_at_level_0_has_scikit_images_surface(dtype):
    a = blob().astype(dtype)
    sv, sf, _, _ = skimage.measure.marching_cubes(a, 0, method="lorensen")
    v, f, _, _ = vkiso.marching_cubes(a, 0, method="lorensen", device="cpu")
    same_vertices(v, sv)
    assert len(f) == len(sf)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_binary_array_at_level_1_has_no_surface_as_in_scikit_image(dtype):
    a = blob().astype(dtype)
    with pytest.raises(RuntimeError, match="No surface found"):
        skimage.measure.marching_cubes(a, 1)
    with pytest.raises(RuntimeError, match="No surface found"):
        vkiso.marching_cubes(a, 1, device="cpu")


@pytest.mark.parametrize("dtype", [np.uint8, np.int16, np.float32, np.float64])
def test_label_volume_with_level_none_is_scikit_images_octahedron(dtype):
    # 0 outside, 1 a block, 2 one sample: the mean of min and max is 1, and
    # only the 2 is > 1 (scikit-image's octahedron), not the block of >= 1.
    a = np.zeros((9, 9, 9), dtype)
    a[2:7, 2:7, 2:7] = 1
    a[4, 4, 4] = 2
    sv, sf, _, _ = skimage.measure.marching_cubes(a, None, method="lorensen")
    v, f, _, _ = vkiso.marching_cubes(a, None, method="lorensen", device="cpu")
    assert len(sf) == 8
    same_vertices(v, sv)
    assert len(f) == len(sf)


@pytest.mark.parametrize("level", [-1.0, 0.0, 1.0, 0.25, 1e-40, -1e-40])
def test_levels_equal_to_samples_and_near_zero_match_scikit_image(level):
    # Samples on the level, -0 and 0 against levels of denormal size. (No
    # samples below about 1e-16 of the level: scikit-image weighs the ends
    # of an edge by 1 / (2.2e-16 + |sample - level|), which is no longer the
    # linear interpolation there.)
    rng = np.random.default_rng(3)
    a = rng.integers(-2, 3, size=(10, 11, 12)).astype(np.float32)
    a[rng.random(a.shape) < 0.1] = 0.25
    a[rng.random(a.shape) < 0.05] = -0.0
    a[rng.random(a.shape) < 0.05] = 1e-6
    sv, sf, _, _ = skimage.measure.marching_cubes(a, level, method="lorensen")
    v, f, _, _ = vkiso.marching_cubes(a, level, method="lorensen", device="cpu")
    same_vertices(v, sv)
    assert len(f) == len(sf)


def test_vertex_on_a_cell_face_takes_the_cell_that_made_it():
    # A sample of 1e-8 at level 0: its vertices lie within 1e-8 of it, so on
    # it in float32, and on the faces of the cells around it.
    a = np.full((2, 2, 4), -1.0, np.float32)
    a[:, :, 3] = 5.0
    a[0, 0, 1] = 1e-8
    sv, sf, _, sval = skimage.measure.marching_cubes(a, 0.0, method="lorensen")
    v, f, _, val = vkiso.marching_cubes(a, 0.0, method="lorensen", device="cpu")
    same_vertices(v, sv)
    ours, theirs = row_order(v), row_order(sv)
    np.testing.assert_allclose(val[ours], sval[theirs], rtol=1e-6)
    # The mask keeps the cells whose upper corner is True: only the first.
    mask = np.zeros(a.shape, bool)
    mask[1, 1, 1] = True
    _, smf, _, _ = skimage.measure.marching_cubes(a, 0.0, method="lorensen", mask=mask)
    _, mf, _, _ = vkiso.marching_cubes(a, 0.0, method="lorensen", mask=mask, device="cpu")
    assert len(mf) == len(smf) > 0


def by_position_then_value(v, val):
    order = row_order(v, val)
    return v[order], val[order]


@pytest.mark.parametrize("seed", [5, 6])
def test_mask_and_values_match_scikit_image_where_vertices_round_onto_samples(seed):
    # Samples of 1e-8 at level 0 put their vertices on them in float32, on
    # the faces and corners of the cells around: each triangle must still
    # count for the cell that made it.
    rng = np.random.default_rng(seed)
    a = rng.choice(np.array([-1.0, 1e-8, 2.0, 7.0], np.float32), size=(6, 7, 8))
    sv, sf, _, sval = skimage.measure.marching_cubes(a, 0.0, method="lorensen")
    v, f, _, val = vkiso.marching_cubes(a, 0.0, method="lorensen", device="cpu")
    assert len(f) == len(sf)
    (pv, pval), (psv, psval) = by_position_then_value(v, val), by_position_then_value(sv, sval)
    np.testing.assert_allclose(pv, psv, atol=2e-5)
    np.testing.assert_allclose(pval, psval, rtol=1e-6)
    for _ in range(4):
        mask = rng.random(a.shape) < 0.5
        _, smf, _, _ = skimage.measure.marching_cubes(a, 0.0, method="lorensen", mask=mask)
        _, mf, _, _ = vkiso.marching_cubes(a, 0.0, method="lorensen", mask=mask, device="cpu")
        assert len(mf) == len(smf)


@pytest.mark.parametrize("method", ["mt5", "mt6"])
def test_tetrahedra_triangle_cells_are_the_cells_that_made_them(method):
    # Each cell alone (the others' samples pushed far outside) makes the
    # triangles the whole grid's extraction names that cell for.
    rng = np.random.default_rng(8)
    a = rng.choice(np.array([-1.0, 1e-8, 2.0], np.float32), size=(4, 4, 5))
    m = vkiso.extract(a, 0.0, method, device="cpu")
    cells = vkiso._vkiso.triangle_cells(m, a, "zyx", (1, 1, 1), (0, 0, 0), 0.0, method)
    counts = {}
    for c in map(tuple, cells):
        counts[c] = counts.get(c, 0) + 1
    checked = 0
    for k in range(a.shape[0] - 1):
        for j in range(a.shape[1] - 1):
            for i in range(a.shape[2] - 1):
                if method == "mt5" and (i + j + k) % 2:
                    continue  # alone, a cell has even parity: mt5's other split
                cell = np.ascontiguousarray(a[k:k + 2, j:j + 2, i:i + 2])
                assert counts.get((i, j, k), 0) == vkiso.extract(cell, 0.0, method, device="cpu").triangle_count
                checked += counts.get((i, j, k), 0)
    assert checked > 0


def test_normals_with_anisotropic_spacing_are_scikit_images():
    z, y, x = np.mgrid[:30, :32, :34].astype(np.float64)
    a = (np.sqrt(((z - 14.7) / 1.3) ** 2 + (y - 15.2) ** 2 + ((x - 16.1) / 0.8) ** 2) - 9).astype(np.float32)
    spacing = (2.0, 0.5, 1.5)
    sv, _, sn, _ = skimage.measure.marching_cubes(a, 0.0, spacing=spacing, method="lorensen")
    v, _, n, _ = vkiso.marching_cubes(a, 0.0, spacing=spacing, method="lorensen", device="cpu")
    same_vertices(v, sv)
    ours, theirs = row_order(v), row_order(sv)
    dots = np.sum(n[ours] * sn[theirs], axis=1)
    assert dots.mean() > 0.995 and dots.min() > 0.9


def zero_area_faces(verts, faces):
    v = verts.astype(np.float64)
    cross = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
    return int((~cross.any(axis=1)).sum())


@pytest.mark.parametrize("method", ["mc", "mt6", "ccl"])
def test_allow_degenerate_false_leaves_no_zero_area_face(method):
    rng = np.random.default_rng(7)
    a = rng.integers(-1, 2, size=(12, 13, 14)).astype(np.float32)  # many samples on the level
    v, f, _, _ = vkiso.marching_cubes(a, 0.0, method=method, device="cpu")
    assert zero_area_faces(v, f) > 0  # the field has them to remove
    dv, df, dn, dval = vkiso.marching_cubes(a, 0.0, method=method, allow_degenerate=False, device="cpu")
    assert zero_area_faces(dv, df) == 0
    assert len(dv) == len(dn) == len(dval) and df.max() < len(dv)
    area = skimage.measure.mesh_surface_area(v, f)
    assert abs(skimage.measure.mesh_surface_area(dv, df) - area) <= 1e-6 * area
    if method == "mc":
        # scikit-image's removal leaves none either, and keeps its own area
        # (its table splits this noise's ambiguous faces otherwise: 0.5 % apart).
        sv, sf, _, _ = skimage.measure.marching_cubes(a, 0.0, method="lorensen")
        dsv, dsf, _, _ = skimage.measure.marching_cubes(a, 0.0, method="lorensen", allow_degenerate=False)
        assert zero_area_faces(sv, sf) > 0 and zero_area_faces(dsv, dsf) == 0
        sarea = skimage.measure.mesh_surface_area(sv, sf)
        assert abs(skimage.measure.mesh_surface_area(dsv, dsf) - sarea) <= 1e-5 * sarea
        assert abs(area - sarea) <= 0.01 * sarea


def test_all_false_mask_raises_runtime_error():
    a = blob().astype(np.float32)
    mask = np.zeros(a.shape, bool)
    with pytest.raises(RuntimeError):
        skimage.measure.marching_cubes(a, 0.5, mask=mask)
    with pytest.raises(RuntimeError, match="No surface found"):
        vkiso.marching_cubes(a, 0.5, mask=mask, device="cpu")


def test_underscore_lorensen_is_refused_as_scikit_image_0_20_does():
    a = blob().astype(np.float32)
    with pytest.raises(ValueError, match="_lorensen"):
        vkiso.marching_cubes(a, 0.5, method="_lorensen", device="cpu")
    with pytest.raises(ValueError, match="_lorensen"):
        vkiso.marching_cubes(a, 0.5, method="_lorensen", mask=np.ones(a.shape, bool), device="cpu")


def test_nan_sample_with_level_none_names_the_sample():
    a = blob().astype(np.float32)
    a[3, 2, 1] = np.nan  # z = 3, y = 2, x = 1
    with pytest.raises(vkiso.Error, match=r"\(1, 2, 3\).*NaN"):
        vkiso.marching_cubes(a, device="cpu")
    a[3, 2, 1] = -np.inf
    with pytest.raises(vkiso.Error, match=r"\(1, 2, 3\).*infinite"):
        vkiso.marching_cubes(a, None, device="cpu")


def test_returned_arrays_are_the_callers_to_write():
    v, f, n, val = vkiso.marching_cubes(blob(), 0.5, device="cpu")
    for x in (v, f, n, val):
        assert x.flags.writeable
    v += 1
    f[0, 0] = 0


def test_extract_keeps_vkisos_rule():
    # vkiso.extract (and the CLI) count >= iso: the 0/1 array at iso 1 has
    # the block's surface, at iso 0 none.
    a = blob()
    assert vkiso.extract(a, 1.0, device="cpu").triangle_count > 0
    assert vkiso.extract(a, 0.0, device="cpu").triangle_count == 0
