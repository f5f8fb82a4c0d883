"""vkiso.Mesh's steps after extracting (issue 30): the CLI's bytes from
Mesh.postprocess, components as vkiso measure lists them, and clear errors."""

import json

import numpy as np
import pytest

import vkiso
from conftest import read_ply, run_cli

STEPS = ["--largest", "--min-component", "10", "--smooth-sinc", "12", "--decimate", "0.3", "--optimize"]


def test_postprocess_gives_the_clis_bytes(cli, tmp_path):
    out = tmp_path / "cli.ply"
    j = json.loads(run_cli(cli, "extract", "--object", "noisedsph", "--method", "mc", "--device", "cpu", "-q", "--json",
                           *STEPS, "-o", out))
    a = vkiso.sample_object("noisedsph")
    mesh = vkiso.extract(a, 0.0, "mc", device="cpu")
    post, info = mesh.postprocess(largest=True, min_component=10, smooth_sinc=12, decimate=0.3, optimize=True,
                                  grid_box=((0, 0, 0), (63, 63, 63)))
    positions, normals, triangles = read_ply(out)
    assert post.positions.tobytes() == positions.astype("=f4").tobytes()
    assert post.normals.tobytes() == normals.astype("=f4").tobytes()
    assert post.triangles.tobytes() == triangles.astype("=u4").tobytes()
    assert info["decimation_error"] == j["post"]["decimate"]["error"]
    for key in ("max_deviation", "deviation_met", "passes", "locked_vertices", "pieces"):
        assert info["decimation_" + key] == j["post"]["decimate"][key], key
    assert info["acmr_after"] == j["post"]["optimize"]["acmr_after"] < info["acmr_before"]
    assert info["components_after"] == 1 < info["components_before"]


def test_components_are_measures_list(cli, tmp_path):
    mesh = vkiso.extract(vkiso.sample_object("noisedsph"), 0.0, "ccl", device="cpu")
    path = tmp_path / "m.ply"
    mesh.save(path)
    listed = json.loads(run_cli(cli, "measure", path, "--json"))["components"]
    ours = mesh.components()
    assert [c["triangles"] for c in ours] == [c["triangles"] for c in listed]
    assert sum(c["triangles"] for c in ours) == mesh.triangle_count
    largest = mesh.keep_largest_component()
    assert len(largest.components()) == 1
    assert largest.triangle_count == max(ours, key=lambda c: c["area"])["triangles"]
    assert len(mesh.drop_small_components(50).components()) == sum(c["triangles"] >= 50 for c in ours)
    assert len(mesh.fill_cavities().components()) <= len(ours)


def test_clean_smooth_decimate_is_nii2meshs_default():
    mesh = vkiso.extract(vkiso.sample_object("noisedsph"), 0.0, "mc", device="cpu")
    one = mesh.clean_smooth_decimate(0.25)
    steps, _ = mesh.postprocess(largest=True, smooth_sinc=20, decimate=0.25)
    assert one == steps
    assert one.triangle_count <= mesh.keep_largest_component().triangle_count // 4 + 1
    acmr, atvr = vkiso.vertex_cache_figures(one)
    assert 0.5 <= acmr <= 3.0 and 1.0 <= atvr <= 6.0


@pytest.mark.parametrize("kwargs", [{"decimate": 0.0}, {"decimate": 1.5}, {"smooth": 3, "smooth_sinc": 3},
                                    {"pass_band": 2.0, "smooth_sinc": 3}, {"max_error": -1.0},
                                    {"decimate": 0.5, "max_deviation": -1.0},
                                    {"decimate": 0.5, "max_deviation": float("nan")},
                                    {"decimate": 0.5, "max_deviation": "sometimes"}])
def test_bad_options_are_errors(kwargs):
    mesh = vkiso.extract(vkiso.sample_object("sphere:r=5", 16), 0.0, "mc", device="cpu")
    with pytest.raises(vkiso.Error):
        mesh.postprocess(**kwargs)


def test_save_quantized_writes_khr_mesh_quantization(tmp_path):
    mesh = vkiso.extract(vkiso.sample_object("torus"), 0.0, "mc", device="cpu")
    mesh.save(tmp_path / "q.glb", quantize=True)
    mesh.save(tmp_path / "f.glb")
    data = (tmp_path / "q.glb").read_bytes()
    assert b'"extensionsRequired":["KHR_mesh_quantization"]' in data
    assert len(data) < (tmp_path / "f.glb").stat().st_size
    with pytest.raises(vkiso.Error, match="glb"):
        mesh.save(tmp_path / "q.ply", quantize=True)
