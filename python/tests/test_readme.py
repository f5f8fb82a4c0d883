"""The README's Python flow (issue 32: read, extract, smooth, hand to VTK,
save, in 15 lines) runs as written, and says what it claims."""

import os
import re
import subprocess
import sys

import pytest

README = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "README.md")


def test_the_readme_flow_runs(tmp_path):
    pytest.importorskip("vtkmodules", reason="VTK (Debian python3-vtk9) is not installed")
    blocks = re.findall(r"```python\n(.*?)```", open(README).read(), re.S)
    assert len(blocks) == 1, "the README has one Python block"
    code = blocks[0]
    assert len(code.strip().splitlines()) <= 15
    for step in ("read_volume", "extract", "smooth", "to_vtk", "save"):
        assert step in code, step
    import vkiso  # the one under test, wherever it is: the child imports it too
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(vkiso.__file__)))
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "extracting (mc) 1.0" in r.stdout, r.stdout
    triangles, vtk_area, area = r.stdout.strip().splitlines()[-1].split()
    assert int(triangles) > 100000 and abs(float(vtk_area) - float(area)) < 1e-3 * float(area), r.stdout
    assert (tmp_path / "head.ply").stat().st_size > 24 * int(triangles) // 2
