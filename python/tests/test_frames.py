"""World frames (issue 28): a file's mesh lies where its header puts it.

ch2's samples under many headers written by nibabel (permutations, flips,
rotations about each axis, sform against qform, qform only, pixdim only),
and the same frames as NRRD and MetaImage in LPS: every vertex of `vkiso
extract FILE` is nibabel's apply_affine of the index-space mesh's vertex to
float precision, with the same triangles; area and enclosed volume do not
change under a rotation; a bright sphere's normals point out of it under
every frame.
"""
import json
import math
import os

import numpy as np
import pytest

from conftest import read_ply, run_cli

nib = pytest.importorskip("nibabel")
from nibabel.affines import apply_affine  # noqa: E402

CH2 = "/usr/share/mricron/templates/ch2.nii.gz"


def rotation(axis, degrees):
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    i, j = [a for a in range(3) if a != axis]
    r = np.eye(4)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def permutation(order, signs):
    m = np.zeros((4, 4))
    for index_axis, world_axis in enumerate(order):
        m[world_axis, index_axis] = signs[index_axis]
    m[3, 3] = 1
    return m


def headers():
    """(name, affine, how): how is "sform", "qform", "both" (a sform the
    qform disagrees with) or "pixdim"."""
    base = np.diag([1.0, 1.5, 2.0, 1.0])
    base[:3, 3] = (-90, -126, -72)
    out = [("ras", base, "sform")]
    # FreeSurfer's conformed LIA: i -> -x, j -> -z, k -> +y.
    lia = permutation((0, 2, 1), (-1, -1, 1)) @ np.diag([1.0, 1.0, 1.0, 1.0])
    lia[:3, 3] = (90, 54, -144)
    out.append(("lia", lia, "sform"))
    for order in [(0, 1, 2), (1, 0, 2), (2, 1, 0), (1, 2, 0), (2, 0, 1)]:
        for signs in [(1, 1, 1), (-1, 1, -1)]:
            if order == (0, 1, 2) and signs == (1, 1, 1):
                continue
            m = permutation(order, signs) @ np.diag([1.0, 1.5, 2.0, 1.0])
            m[:3, 3] = (10, -20, 30)
            out.append((f"perm{''.join(map(str, order))}{''.join('+' if s > 0 else '-' for s in signs)}", m, "sform"))
    for axis in range(3):
        for degrees in (30, 90, -135):
            out.append((f"rot{'xyz'[axis]}{degrees}", rotation(axis, degrees) @ base, "sform"))
    oblique = rotation(0, 20) @ rotation(1, -35) @ rotation(2, 50) @ base
    out += [("qform-oblique", oblique, "qform"), ("both", oblique, "both"), ("pixdim", np.diag([1.0, 1.5, 2.0, 1.0]), "pixdim")]
    sheared = base.copy()
    sheared[0, 1] = 0.4
    out.append(("sheared", sheared, "sform"))
    return out


@pytest.fixture(scope="module")
def samples():
    if not os.path.exists(CH2):
        pytest.skip(f"{CH2} is missing: install mricron-data")
    # Every other sample of ch2 along each axis: its samples, at an eighth of the work.
    return np.asarray(nib.load(CH2).dataobj)[::2, ::2, ::2].copy()


def write_nifti(path, data, affine, how):
    img = nib.Nifti1Image(data, None)
    hdr = img.header
    if how == "sform":
        hdr.set_sform(affine, code=2)
        hdr.set_qform(None, code=0)
    elif how == "qform":
        hdr.set_qform(affine, code=1)
        hdr.set_sform(None, code=0)
    elif how == "both":  # the sform wins; the qform says something else
        hdr.set_qform(np.diag([3.0, 3.0, 3.0, 1.0]), code=1)
        hdr.set_sform(affine, code=4)
    else:
        hdr.set_zooms(np.diag(affine)[:3])
        hdr.set_sform(None, code=0)
        hdr.set_qform(None, code=0)
    nib.save(nib.Nifti1Image(data, None, hdr), path)
    return nib.load(path).affine  # what nibabel makes of the header


def extract(cli, path, out, *extra):
    j = json.loads(run_cli(cli, "extract", path, "--iso", "49.5", "--device", "cpu", "-q", "--json", "-o", out, *extra))
    return j, read_ply(out)


def check_world_is_affine_of_index(world, index, affine):
    (wp, wn, wt), (ip, _, it) = world, index
    want = apply_affine(affine, ip.astype(np.float64))
    # To float precision. A frame the grid's spacing and origin can say
    # (axis-aligned, positive steps) is placed by the extractor in float, as
    # an object's grid is: within two ulps of nibabel's double; any other is
    # applied in double: the nearest float to it.
    aligned = np.all(affine[:3, :3] == np.diag(np.diag(affine[:3, :3]))) and np.all(np.diag(affine)[:3] > 0)
    if aligned:  # float sums of the origin and the steps: ulps of their size
        size = np.abs(ip.astype(np.float64)) @ np.abs(affine[:3, :3]).T + np.abs(affine[:3, 3])
        tolerance = 2 * np.spacing(size.astype(np.float32)).astype(np.float64)
    else:
        tolerance = 0.5 * np.spacing(np.abs(want).astype(np.float32)).astype(np.float64)
    assert np.all(np.abs(wp.astype(np.float64) - want) <= tolerance), np.max(np.abs(wp - want) / tolerance)
    flips = np.linalg.det(affine[:3, :3]) < 0
    np.testing.assert_array_equal(wt, it[:, [0, 2, 1]] if flips else it)
    lengths = np.linalg.norm(wn, axis=1)
    assert np.all((np.abs(lengths - 1) < 1e-6) | (lengths == 0))


def test_every_vertex_is_nibabels_apply_affine_of_the_index_space_vertex(cli, samples, tmp_path):
    cases = headers()
    assert len(cases) >= 20
    figures = {}
    for name, affine, how in cases:
        path = tmp_path / f"{name}.nii.gz"
        nib_affine = write_nifti(str(path), samples, affine, how)
        if how != "pixdim":
            np.testing.assert_allclose(nib_affine, affine, atol=1e-5)
        j, world = extract(cli, path, tmp_path / "world.ply")
        _, index = extract(cli, path, tmp_path / "index.ply", "--space", "index")
        np.testing.assert_allclose(np.array(j["frame"]["matrix"]), nib_affine, rtol=0, atol=1e-12, err_msg=name)
        assert j["frame"]["orientation"] == "".join(nib.aff2axcodes(nib_affine)), name
        check_world_is_affine_of_index(world, index, nib_affine)
        figures[name] = j
    # A rotation moves the surface and changes neither its area nor its volume.
    for name in figures:
        if name.startswith("rot"):
            assert figures[name]["triangles"] == figures["ras"]["triangles"]
            assert figures[name]["area"] == pytest.approx(figures["ras"]["area"], rel=1e-5), name
            assert figures[name]["volume_above_iso"] == pytest.approx(figures["ras"]["volume_above_iso"], rel=1e-6), name


def write_lps(path, data, affine):
    """The same frame as an NRRD (or MetaImage) in LPS: x and y rows negated."""
    lps = np.diag([-1.0, -1.0, 1.0, 1.0]) @ affine
    nx, ny, nz = data.shape
    raw = np.asfortranarray(data).tobytes(order="F")
    if str(path).endswith(".nrrd"):
        dirs = " ".join("(" + ",".join(repr(float(v)) for v in lps[:3, a]) + ")" for a in range(3))
        head = (f"NRRD0004\ntype: uint8\ndimension: 3\nsizes: {nx} {ny} {nz}\nencoding: raw\n"
                f"space: left-posterior-superior\nspace directions: {dirs}\n"
                f"space origin: ({','.join(repr(float(v)) for v in lps[:3, 3])})\n\n")
    else:
        spacing = np.linalg.norm(lps[:3, :3], axis=0)
        directions = lps[:3, :3] / spacing
        matrix = " ".join(repr(float(v)) for v in directions.T.reshape(9))  # each triplet an index axis
        head = (f"ObjectType = Image\nNDims = 3\nTransformMatrix = {matrix}\n"
                f"Offset = {' '.join(repr(float(v)) for v in lps[:3, 3])}\n"
                f"ElementSpacing = {' '.join(repr(float(v)) for v in spacing)}\nDimSize = {nx} {ny} {nz}\n"
                "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n")
    with open(path, "wb") as f:
        f.write(head.encode("ascii") + raw)


@pytest.mark.parametrize("ext", ["nrrd", "mha"])
def test_the_same_frames_in_lps_nrrd_and_metaimage_land_where_nibabel_puts_them(cli, samples, tmp_path, ext):
    # A few of the frames (the NIfTI test takes all): permuted, flipped, rotated about each axis, sheared.
    chosen = ("lia", "perm120-+-", "perm201+++", "rotx30", "roty90", "rotz-135", "sheared")
    for name, affine, how in headers():
        if name not in chosen or name == "sheared" and ext == "mha":
            continue
        path = tmp_path / f"{name}.{ext}"
        write_lps(path, samples, affine)
        _, world = extract(cli, path, tmp_path / "world.ply")
        _, index = extract(cli, path, tmp_path / "index.ply", "--space", "index")
        check_world_is_affine_of_index(world, index, affine)
        # --space lps: the LPS matrix's mesh (x and y negated).
        _, lps = extract(cli, path, tmp_path / "lps.ply", "--space", "lps")
        check_world_is_affine_of_index(lps, index, np.diag([-1.0, -1.0, 1.0, 1.0]) @ affine)


def test_a_bright_spheres_normals_point_out_of_it_under_every_frame(cli, tmp_path):
    n = 24
    g = np.indices((n, n, n)).astype(np.float64) - (n - 1) / 2
    ball = (100 * (8 - np.sqrt((g ** 2).sum(axis=0)))).clip(-100, 100).astype(np.int16)  # bright inside
    for name, affine, how in headers():
        path = tmp_path / f"{name}.nii"
        nib_affine = write_nifti(str(path), ball, affine, how)
        j = json.loads(run_cli(cli, "extract", path, "--iso", "0.5", "--device", "cpu", "-q", "--json", "-o",
                               tmp_path / "ball.ply"))
        assert j["inside"] == "above"
        p, normals, t = read_ply(tmp_path / "ball.ply")
        centre = apply_affine(nib_affine, [(n - 1) / 2] * 3)
        outward = p - centre
        assert np.all(np.einsum("ij,ij->i", normals, outward) > 0), name
        # The triangles' own normals too, and the signed volume is positive (trimesh's convention).
        a, b, c = p[t[:, 0]].astype(np.float64), p[t[:, 1]].astype(np.float64), p[t[:, 2]].astype(np.float64)
        face = np.cross(b - a, c - a)
        assert np.all(np.einsum("ij,ij->i", face, (a + b + c) / 3 - centre) > 0), name
        assert np.einsum("ij,ij->i", a, np.cross(b, c)).sum() > 0, name


def test_any_frame_gives_the_same_bytes_on_cpu_and_lavapipe(cli, samples, tmp_path):
    import vkiso
    if not any(d["lavapipe"] and d["usable"] for d in vkiso.devices()):
        pytest.skip("no usable lavapipe device (mesa-vulkan-drivers)")
    for name, affine, how in headers():
        if name not in ("lia", "rotz-135", "qform-oblique", "sheared"):
            continue
        path = tmp_path / f"{name}.nii"
        write_nifti(str(path), samples, affine, how)
        outputs = []
        for device in ("cpu", "lavapipe"):
            out = tmp_path / f"{name}-{device}.ply"
            run_cli(cli, "extract", path, "--iso", "49.5", "--method", "mt6", "--device", device, "-q", "-o", out)
            outputs.append(out.read_bytes())
        assert outputs[0] == outputs[1], name
