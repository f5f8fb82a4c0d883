"""The device string is parsed in one place (src/core/device.cpp): a bad one
gives the same one-line error from vkiso.extract, vkiso.Extractor and the
CLI's extract and bench."""

import subprocess

import numpy as np
import pytest

import vkiso

WANT = "unknown device 'quantum'; expected auto, cpu, reference, lavapipe, gpu or gpu:K"


def test_a_bad_device_string_gives_one_message_everywhere(cli):
    a = np.zeros((4, 4, 4), np.float32)
    with pytest.raises(vkiso.Error) as e:
        vkiso.extract(a, 0.0, device="quantum")
    assert str(e.value) == WANT
    with pytest.raises(vkiso.Error) as e:
        vkiso.Extractor("quantum")
    assert str(e.value) == WANT
    for args in (["extract", "--object", "sphere", "--grid", "8", "--device", "quantum"],
                 ["bench", "--grid", "8", "--devices", "quantum", "--methods", "mc", "--repeat", "1"]):
        r = subprocess.run([cli, *args], capture_output=True, text=True)
        assert r.returncode != 0 and WANT in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


@pytest.mark.parametrize("device", ["cpu", "reference"])
def test_a_resident_volume_of_noise_gives_the_cold_bytes_at_every_iso(device):
    a = np.random.default_rng(7).standard_normal((13, 11, 17)).astype(np.float32)
    ex = vkiso.Extractor(device)
    vol = ex.upload(a, spacing=(0.5, 1, 2), origin=(1, -2, 3))
    assert vol.device_bytes == 0
    for method in vkiso.methods:
        for iso in (-1.0, -0.1, 0.0, 0.3, 2.5):
            want = vkiso.extract(a, iso, method=method, spacing=(0.5, 1, 2), origin=(1, -2, 3), device=device)
            got = vol.extract(iso, method)
            assert got == want and got.device == device
