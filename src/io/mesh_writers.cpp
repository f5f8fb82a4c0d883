// write_mesh: the writer is picked by the output's extension.
#include "mesh_writers.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace vkiso::io {

void write_mesh(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".ply") return write_ply(mesh, path, progress);
    if (ext == ".obj") return write_obj(mesh, path, progress);
    if (ext == ".stl") return write_stl(mesh, path, progress);
    if (ext == ".glb") return write_glb(mesh, path, progress);
    throw Error("cannot write '" + path.string() + "': unknown mesh format '" + path.extension().string() +
                "' (expected .ply, .obj, .stl or .glb)");
}

}  // namespace vkiso::io
