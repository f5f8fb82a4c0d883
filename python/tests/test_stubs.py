"""The type stubs and the documentation (issue 32): vkiso/__init__.pyi
matches the runtime's signatures, typing_sample.py uses every public name,
runs, and passes `mypy --strict` (Debian's mypy), and every public function,
class and method has a numpydoc docstring with an example."""

import ast
import inspect
import os
import shutil
import subprocess
import sys
import tempfile

import pytest
import vkiso

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE = os.path.join(HERE, "typing_sample.py")
STUB = os.path.join(os.path.dirname(vkiso.__file__), "__init__.pyi")
CLASSES = ("Mesh", "Extractor", "ResidentVolume")


def stub_tree():
    assert os.path.exists(STUB), f"{STUB}: the stubs are not installed beside the package"
    assert os.path.exists(os.path.join(os.path.dirname(STUB), "py.typed")), "py.typed is not installed"
    return ast.parse(open(STUB).read())


def stub_signatures():
    """{name or Class.name: [(parameter, kind, has default)]} of the stub."""
    out = {}

    def params(f):
        a = f.args
        rows = [(p.arg, "positional_only", False) for p in a.posonlyargs]
        n_def = len(a.defaults)
        plain = a.args
        for i, p in enumerate(plain):
            rows.append((p.arg, "positional_or_keyword", i >= len(plain) - n_def))
        for p, d in zip(a.kwonlyargs, a.kw_defaults):
            rows.append((p.arg, "keyword_only", d is not None))
        return [r for r in rows if r[0] != "self"]

    for node in stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            out[node.name] = params(node)
        elif isinstance(node, ast.ClassDef) and node.name in CLASSES:
            for f in node.body:
                if isinstance(f, ast.FunctionDef) and not any(
                        isinstance(d, ast.Name) and d.id == "property" for d in f.decorator_list):
                    out[f"{node.name}.{f.name}"] = params(f)
    return out


def public_callables():
    """{name: object} of every public function and method at runtime."""
    out = {}
    for name in vkiso.__all__:
        obj = getattr(vkiso, name)
        if inspect.isfunction(obj):
            out[name] = obj
    for cls in CLASSES:
        c = getattr(vkiso, cls)
        for name, obj in vars(c).items():
            if not name.startswith("_") and (inspect.isfunction(obj) or isinstance(obj, staticmethod)):
                out[f"{cls}.{name}"] = getattr(c, name)
    return out


def runtime_params(f):
    kinds = {inspect.Parameter.POSITIONAL_ONLY: "positional_only",
             inspect.Parameter.POSITIONAL_OR_KEYWORD: "positional_or_keyword",
             inspect.Parameter.KEYWORD_ONLY: "keyword_only"}
    return [(p.name, kinds[p.kind], p.default is not inspect.Parameter.empty)
            for p in inspect.signature(f).parameters.values() if p.name != "self"]


def test_the_stubs_match_the_runtime():
    stubs, runtime = stub_signatures(), public_callables()
    missing = sorted(set(runtime) - set(stubs))
    assert not missing, f"public but not in the stubs: {missing}"
    for name, f in runtime.items():
        assert stubs[name] == runtime_params(f), name
    # The C++ constructors and properties, by name.
    tree = stub_tree()
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in CLASSES:
            stubbed = {f.name for f in node.body if isinstance(f, ast.FunctionDef)}
            cls = getattr(vkiso, node.name)
            public = {n for n in dir(cls) if not n.startswith("_")}
            assert public <= stubbed, (node.name, sorted(public - stubbed))
    names = {n.targets[0].id if isinstance(n, ast.Assign) else getattr(n, "name", None) for n in tree.body
             if isinstance(n, (ast.Assign, ast.FunctionDef, ast.ClassDef))}
    names |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)}
    assert set(vkiso.__all__) <= names, sorted(set(vkiso.__all__) - names)


def test_the_sample_uses_every_public_name():
    used = {n.attr for n in ast.walk(ast.parse(open(SAMPLE).read())) if isinstance(n, ast.Attribute)}
    wanted = set(vkiso.__all__)
    for cls in CLASSES:
        wanted |= {n for n in dir(getattr(vkiso, cls)) if not n.startswith("_")}
    assert not wanted - used, f"typing_sample.py does not use {sorted(wanted - used)}"


def test_the_sample_runs(tmp_path):
    r = subprocess.run([sys.executable, SAMPLE, str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def mypy(script, tmp_path):
    """mypy --strict on `script` against the vkiso this interpreter imports:
    its folder on MYPYPATH, so the package's own stubs are checked too."""
    exe = shutil.which("mypy")
    if exe is None:
        pytest.skip("mypy (Debian mypy) is not installed")
    # A build tree's package is found through MYPYPATH (so its stubs are
    # checked as sources too); an installed one as mypy finds installed
    # packages, by py.typed (PEP 561), through the interpreter.
    env = dict(os.environ)
    folder = os.path.dirname(os.path.dirname(vkiso.__file__))
    if not folder.endswith(("site-packages", "dist-packages")):
        env["MYPYPATH"] = folder
    env.pop("LD_PRELOAD", None)  # mypy is not the module: no sanitizer runtime for it
    return subprocess.run([exe, "--strict", "--no-incremental", "--cache-dir", os.devnull,
                           "--python-executable", sys.executable, script],
                          capture_output=True, text=True, env=env, cwd=tmp_path)


def test_mypy_strict_passes_the_sample(tmp_path):
    r = mypy(SAMPLE, tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr


def test_mypy_strict_catches_wrong_calls(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text('import vkiso\n'
                   'm = vkiso.extract(vkiso.sample_object("sphere"), "zero", order="yxz")\n'
                   'n: int = m.positions\n'
                   'm.save(3)\n')
    r = mypy(str(bad), tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    for line in (2, 3, 4):
        assert f"bad.py:{line}: error" in r.stdout, r.stdout
    assert 'expected "Literal[\'zyx\', \'xyz\']"' in r.stdout


def documented():
    objs = {name: getattr(vkiso, name) for name in vkiso.__all__ if name != "methods"}
    objs.update(public_callables())
    return objs


@pytest.mark.parametrize("name", sorted(documented()))
def test_numpydoc_docstring_with_an_example(name):
    obj = documented()[name]
    doc = inspect.getdoc(obj) or ""
    params = [p for p in inspect.signature(obj).parameters if p != "self"] if callable(obj) and not \
        inspect.isclass(obj) else []
    if params:
        assert "Parameters\n----------" in doc, name
        for p in params:
            assert p in doc.split("Returns\n")[0] if "Returns\n" in doc else p in doc, (name, p)
    assert "Examples\n--------\n>>> " in doc, name
    if name not in ("Extractor.prepare", "Mesh.save") and not inspect.isclass(obj):  # those return None
        assert "Returns\n-------" in doc, name
    # Those that raise nothing of their own (a Mesh is valid once made).
    if name not in ("Error", "ResidentVolume", "devices", "vertex_cache_figures", "Mesh.components",
                    "Mesh.keep_largest_component",
                    "Mesh.fill_cavities", "Mesh.drop_degenerate"):
        assert "Raises\n------" in doc, name


def test_help_says_every_arrays_axis_order_and_dtype():
    mesh_doc = inspect.getdoc(vkiso.Mesh)
    for line in ("positions : numpy.ndarray, n x 3 float32", "normals : numpy.ndarray, n x 3 float32",
                 "triangles : numpy.ndarray, m x 3 uint32"):
        assert line in mesh_doc
    assert "(x, y, z)" in mesh_doc
    assert "a[z, y, x]" in inspect.getdoc(vkiso.extract) and "a[x, y, z]" in inspect.getdoc(vkiso.extract)
    assert "float32, shaped [z, y, x]" in inspect.getdoc(vkiso.sample_object)
    mc = inspect.getdoc(vkiso.marching_cubes)
    assert "V x 3 float32" in mc and "F x 3 int32" in mc and "array's axis order" in mc
    stub = open(STUB).read()
    for alias in ("PositionsN3Float32", "NormalsN3Float32", "TrianglesM3UInt32", "FieldZYXFloat32"):
        assert f"-> {alias}" in stub, alias
