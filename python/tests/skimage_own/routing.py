# Copied as conftest.py beside scikit-image's test_marching_cubes.py by
# test_skimage_own_tests.py (not a conftest here: it would route every test).
# Serves scikit-image's default, method="lewiner", by vkiso's mc33 in
# scikit-image's own test_marching_cubes.py (its other methods stay its own).
import skimage.measure
import vkiso

_theirs = skimage.measure.marching_cubes


def _routed(volume, level=None, *args, method="lewiner", **kwargs):
    if method == "lewiner":
        _routed.calls = getattr(_routed, "calls", 0) + 1
        return vkiso.marching_cubes(volume, level, *args, method="lewiner", device="cpu", **kwargs)
    return _theirs(volume, level, *args, method=method, **kwargs)


def pytest_collection_modifyitems(session, config, items):
    for item in items:
        item.module.marching_cubes = _routed


def pytest_sessionfinish(session, exitstatus):
    print(f"\nvkiso mc33 served {getattr(_routed, 'calls', 0)} lewiner calls")
