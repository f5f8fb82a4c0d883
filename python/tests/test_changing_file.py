"""A file that shrinks while vkiso.read_volume reads it gives vkiso.Error
naming the file, never a SIGBUS that kills the interpreter (the samples were
read through a memory map; now they are read with pread and checked)."""

import subprocess
import sys
import textwrap

import pytest

from conftest import SANITIZED

SCRIPT = textwrap.dedent("""
    import os, sys, threading, time
    import vkiso
    path, delay = sys.argv[1], float(sys.argv[2])
    def shrink():
        time.sleep(delay)
        os.truncate(path, 1 << 20)
    t = threading.Thread(target=shrink)
    t.start()
    try:
        vkiso.read_volume(path, raw_dims=(512, 512, 128), raw_type="f32")
        print("read")
    except vkiso.Error as e:
        print("error:", e)
    t.join()
""")


@pytest.mark.skipif(SANITIZED, reason="timing-dependent; the unsanitized build runs it")
def test_a_raw_file_truncated_during_read_volume_is_an_error_not_a_crash(tmp_path):
    path = tmp_path / "v.raw"
    size = 512 * 512 * 128 * 4  # 128 MiB: long enough to be cut into
    seen = set()
    for delay in (0.0, 0.002, 0.01, 0.03, 0.08):
        with open(path, "wb") as f:
            f.truncate(size)
        r = subprocess.run([sys.executable, "-c", SCRIPT, str(path), str(delay)], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 0, f"read_volume died (rc {r.returncode}) with the file cut after {delay} s: {r.stderr}"
        out = r.stdout.strip()
        assert out == "read" or (out.startswith("error:") and str(path) in out), out
        seen.add(out.split(":")[0])
    # At least one cut came while the samples were being read.
    assert "error" in seen, seen
