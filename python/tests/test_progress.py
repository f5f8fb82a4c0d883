"""progress= (issue 32): the stages and fractions the CLI's progress line
hears, handed to a callable or a tqdm-style object; what the callable raises
(a Ctrl-C meanwhile included) stops the call."""

import os
import signal

import numpy as np
import pytest
import vkiso

from conftest import CH2


def recorder():
    calls = []
    return calls, lambda stage, fraction: calls.append((stage, fraction))


def check_stage(calls, name):
    """One stage `name`: None first, fractions rising in [0, 1], 1.0 last."""
    assert calls and all(stage == name for stage, _ in calls), calls
    assert calls[0][1] is None and calls[-1][1] == 1.0, calls
    fractions = [f for _, f in calls[1:]]
    assert fractions == sorted(fractions) and all(0.0 <= f <= 1.0 for f in fractions), fractions


def test_read_reports_its_fraction():
    calls, fn = recorder()
    vol = vkiso.read_volume(CH2, progress=fn)[0]
    check_stage(calls, "reading ch2.nii.gz")
    assert len(calls) > 10, "the gzip reader reports its fraction as it inflates"
    assert len(calls) <= 102, "at most one call per 1 %"
    assert np.array_equal(vol, vkiso.read_volume(CH2)[0])


@pytest.mark.parametrize("name", ["out.ply", "out.obj", "out.stl", "out.glb"])
def test_save_reports_its_fraction(tmp_path, name):
    mesh = vkiso.extract(vkiso.sample_object("sphere:r=20", grid=48), 0.0, device="cpu")
    calls, fn = recorder()
    mesh.save(tmp_path / name, progress=fn)
    check_stage(calls, "writing " + name)
    # The PLY and glTF writers report as they write; OBJ and STL only end.
    if name.endswith((".ply", ".glb")):
        assert len(calls) > 2, "the writer reports fractions between its start and end"
    assert vkiso.read_mesh(tmp_path / name) == mesh if name.endswith(".ply") else (tmp_path / name).stat().st_size


def test_every_long_call_reports_its_stage(tmp_path):
    field = vkiso.sample_object("sphere:r=10", grid=32)
    mesh = vkiso.extract(field, 0.0, device="cpu")
    mesh.save(tmp_path / "m.ply")
    ex = vkiso.Extractor("cpu")
    resident = ex.upload(field)
    labels = (field < 0).astype(np.uint8)
    runs = [
        ("extracting (mt5)", lambda p: vkiso.extract(field, 0.0, "mt5", device="cpu", progress=p)),
        ("extracting labels", lambda p: vkiso.extract_labels(labels, progress=p)),
        ("uploading", lambda p: ex.upload(field, progress=p)),
        ("extracting (mc)", lambda p: ex.extract(field, 0.0, progress=p)),
        ("extracting (mt6)", lambda p: ex.extract(resident, 0.0, "mt6", progress=p)),
        ("extracting (ccl)", lambda p: resident.extract(0.0, "ccl", progress=p)),
        ("reading m.ply", lambda p: vkiso.read_mesh(tmp_path / "m.ply", progress=p)),
        ("comparing", lambda p: vkiso.compare(mesh, mesh, progress=p)),
        ("post-processing", lambda p: mesh.postprocess(smooth=5, progress=p)),
    ]
    for name, run in runs:
        calls, fn = recorder()
        run(fn)
        check_stage(calls, name)


def test_a_tqdm_style_object_steps_to_100_per_stage(tmp_path):
    class Bar:
        def __init__(self):
            self.n, self.descriptions, self.resets = 0, [], 0

        def update(self, n):
            self.n += n

        def set_description(self, desc):
            self.descriptions.append(desc)

        def reset(self, total=None):
            assert total == 100
            self.n, self.resets = 0, self.resets + 1

    bar = Bar()
    vkiso.read_volume(CH2, progress=bar)
    assert (bar.n, bar.descriptions, bar.resets) == (100, ["reading ch2.nii.gz"], 1)


def test_tqdm_itself(tmp_path):
    tqdm = pytest.importorskip("tqdm", reason="tqdm (Debian python3-tqdm) is not installed")
    with open(os.devnull, "w") as sink:
        bar = tqdm.tqdm(file=sink)
        vkiso.read_volume(CH2, progress=bar)
        assert bar.n == 100 and bar.total == 100 and bar.desc.startswith("reading ch2.nii.gz")
        bar.close()


def test_what_is_no_progress_is_refused():
    with pytest.raises(TypeError, match="progress: a callable"):
        vkiso.extract(vkiso.sample_object("sphere", grid=8), 0.0, device="cpu", progress=42)


class Stop(Exception):
    pass


def test_the_callables_exception_stops_a_read_and_a_write(tmp_path):
    seen = []

    def stop_midway(stage, fraction):
        seen.append(fraction)
        if fraction is not None and fraction > 0.3:
            raise Stop(stage)

    with pytest.raises(Stop, match="reading ch2.nii.gz"):
        vkiso.read_volume(CH2, progress=stop_midway)
    assert 1.0 not in seen, "the read stopped before its end"
    mesh = vkiso.extract(vkiso.sample_object("sphere:r=20", grid=48), 0.0, device="cpu")
    seen.clear()
    with pytest.raises(Stop, match="writing out.ply"):
        mesh.save(tmp_path / "out.ply", progress=stop_midway)
    assert 1.0 not in seen
    assert list(tmp_path.iterdir()) == [], "a stopped write leaves no file (atomic)"


def test_ctrl_c_during_a_read_stops_it():
    """SIGINT while C++ reads: Python's handler runs when the reader next
    reports (the callable runs with the GIL), and the read stops there."""
    seen = []

    def interrupt_once(stage, fraction):
        seen.append(fraction)
        if len(seen) == 3:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        vkiso.read_volume(CH2, progress=interrupt_once)
    assert 1.0 not in seen and len(seen) <= 5, seen


def test_counts_are_refused_by_name():
    """The unsigned arguments of the steps after extracting: a clear error
    naming the argument, not pybind11's list of overloads."""
    mesh = vkiso.extract(vkiso.sample_object("sphere:r=10", grid=32), 0.0, device="cpu")
    with pytest.raises(ValueError, match="min_triangles must be a whole number >= 0, not -1"):
        mesh.drop_small_components(-1)
    with pytest.raises(ValueError, match="smooth_sinc must be a whole number >= 0, not 2.5"):
        mesh.postprocess(smooth_sinc=2.5)
    with pytest.raises(ValueError, match="threads must be a whole number >= 0, not -2"):
        vkiso.compare(mesh, mesh, threads=-2)
