#!/usr/bin/python3
"""Checks that every #include follows the arrows of docs/internals.md ("Layers"):
each source file belongs to a layer by its folder, and may include only the
layers its row below allows. Prints each include that breaks an arrow and
exits 1; exits 0 when there is none. Usage: scripts/check-layers.py [ROOT]"""
import pathlib
import re
import sys

ROOT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)

# A file's layer: the first prefix of its path (relative to ROOT) that matches.
LAYER_OF_PATH = [
    ("include/vkiso/", "public"),
    ("src/core/", "core"),
    ("src/tables/", "tables"),
    ("src/lattice/", "lattice"),
    ("shaders/lattice_math.h", "lattice"),  # the lattice arithmetic, C++ and GLSL
    ("reference/", "reference"),
    ("src/cpu/", "cpu"),
    ("src/vk/", "vk"),
    ("src/gpu/", "gpu"),
    ("shaders/", "shaders"),
    ("src/backend/", "backend"),
    ("src/extract.cpp", "library"),
    ("src/geometry/", "geometry"),
    ("src/post/", "post"),
    ("src/io/", "io"),
    ("src/objects/", "objects"),
    ("src/measure/", "measure"),
    ("src/render/", "render"),
    ("src/study/", "study"),
    ("src/cli/", "cli"),
    ("src/mpi/", "mpi"),
    ("python/", "python"),
    ("bench/", "bench"),
    ("examples/", "examples"),
    ("tests/", "tests"),
]

# What each layer may include besides itself. The engine (core up to
# library) is what the vkiso target holds; above it, the tools and the
# programs reach the engine through the public headers only, and the
# generated tables only where they read them as data.
ENGINE_BASE = {"public", "core"}
ALLOWED = {
    "public": set(),
    "core": {"public"},
    "tables": ENGINE_BASE | {"lattice"},
    "lattice": ENGINE_BASE | {"shaders"},
    "reference": ENGINE_BASE | {"tables", "lattice", "shaders"},
    "cpu": ENGINE_BASE | {"tables", "lattice", "shaders"},
    "vk": ENGINE_BASE,
    "gpu": ENGINE_BASE | {"tables", "lattice", "shaders", "vk"},
    "shaders": {"tables", "lattice"},
    "backend": ENGINE_BASE | {"reference", "cpu", "gpu"},
    "library": ENGINE_BASE | {"backend", "reference", "tables"},
    "geometry": ENGINE_BASE,
    "post": ENGINE_BASE | {"geometry"},
    "io": ENGINE_BASE,
    "objects": ENGINE_BASE,
    "measure": ENGINE_BASE | {"objects", "geometry"},
    "render": ENGINE_BASE | {"vk", "io", "shaders"},
    "study": ENGINE_BASE | {"io", "measure", "objects", "render"},
    "cli": ENGINE_BASE | {"io", "measure", "objects", "render", "study"},
    "mpi": ENGINE_BASE | {"cli", "io", "measure", "objects"},
    "python": ENGINE_BASE | {"tables", "io", "measure", "objects", "study", "render"},
    "bench": ENGINE_BASE | {"io", "measure", "objects"},
    "examples": {"public"},
    "tests": None,  # the tests reach every layer
}

# Generated headers (the build tree's) by the layer that generates them.
GENERATED = {"vkiso/methods.hpp": "public", "vkiso/tables.hpp": "tables", "vkiso/spirv.hpp": "shaders",
             "config.h": "shaders"}

SOURCES = (".hpp", ".h", ".cpp", ".glsl", ".comp", ".vert", ".frag")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def layer_of(path):
    rel = path.as_posix()
    for prefix, layer in LAYER_OF_PATH:
        if rel == prefix or rel.startswith(prefix):
            return layer
    return None


def target_layer(includer, quote, name):
    """The layer an include names, or None for a system or third-party header."""
    if quote == '"':
        local = (ROOT / includer).parent / name
        if local.exists():
            return layer_of(local.resolve().relative_to(ROOT.resolve()))
    if name in GENERATED:
        return GENERATED[name]
    if name.startswith("vkiso/"):
        return "public" if (ROOT / "include" / name).exists() else None
    for base in ("src", "", "shaders"):
        candidate = ROOT / base / name
        if "/" in name and candidate.exists():
            return layer_of(candidate.resolve().relative_to(ROOT.resolve()))
    return None


def main():
    broken = []
    for path in sorted(ROOT.rglob("*")):
        rel = path.relative_to(ROOT)
        if path.suffix not in SOURCES or not path.is_file() or rel.parts[0].startswith("build"):
            continue
        layer = layer_of(rel)
        if layer is None or ALLOWED[layer] is None:
            continue
        for match in INCLUDE.finditer(path.read_text(errors="replace")):
            target = target_layer(rel, match.group(1), match.group(2))
            if target is None or target == layer or target in ALLOWED[layer]:
                continue
            line = path.read_text(errors="replace").count("\n", 0, match.start()) + 1
            broken.append(f"{rel}:{line}: {layer} includes {match.group(2)} ({target}), which is not below it")
    for b in broken:
        print(b)
    if broken:
        print(f"{len(broken)} includes break the layer arrows (docs/internals.md, Layers)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
