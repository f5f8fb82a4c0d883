"""scikit-image's own test_marching_cubes.py, its default method="lewiner"
served by vkiso's mc33 (issue 29; skimage_own/conftest.py routes it)."""
import os
import shutil
import subprocess
import sys

import pytest

import vkiso

skimage = pytest.importorskip("skimage")


def test_scikit_images_marching_cubes_tests_pass_with_lewiner_served_by_mc33(tmp_path):
    theirs = os.path.join(os.path.dirname(skimage.__file__), "measure", "tests", "test_marching_cubes.py")
    if not os.path.exists(theirs):
        pytest.skip(f"{theirs} is absent (Debian's python3-skimage ships it)")
    shutil.copy(theirs, tmp_path / "test_marching_cubes.py")
    shutil.copy(os.path.join(os.path.dirname(__file__), "skimage_own", "routing.py"), tmp_path / "conftest.py")
    env = dict(os.environ)  # the vkiso under test, wherever the run found it
    env["PYTHONPATH"] = os.pathsep.join([os.path.dirname(os.path.dirname(os.path.abspath(vkiso.__file__)))] +
                                        ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-s", "-p", "no:cacheprovider", str(tmp_path)],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    served = [line for line in r.stdout.splitlines() if line.startswith("vkiso mc33 served")]
    assert served and int(served[0].split()[3]) > 0, r.stdout[-2000:]
