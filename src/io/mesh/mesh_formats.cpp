// The one table of mesh formats: write_mesh and read_mesh pick the writer or
// reader by the path's extension (any case), and the command line's help and
// the errors list the extensions from it.
#include "mesh_readers.hpp"
#include "mesh_writers.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace vkiso::io {

namespace {

struct Format {
    std::string_view extension;
    void (*write)(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress,
                  const MeshFileNotes& notes);
    Mesh (*read)(const std::filesystem::path& path);  // null: written, not read back
};
constexpr Format kFormats[] = {
    {".ply", write_ply, read_ply},
    {".obj", write_obj, nullptr},
    {".stl", write_stl, nullptr},
    {".glb", write_glb, nullptr},
};

const Format* format_of(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const Format& f : kFormats)
        if (f.extension == ext) return &f;
    return nullptr;
}

// "a, b or c" of the extensions that can be written (or read).
std::string extensions(bool readable) {
    std::vector<std::string_view> list;
    for (const Format& f : kFormats)
        if (!readable || f.read) list.push_back(f.extension);
    std::string s;
    for (std::size_t i = 0; i < list.size(); ++i)
        s += (i == 0 ? "" : i + 1 == list.size() ? " or " : ", ") + std::string(list[i]);
    return s;
}

}  // namespace

std::string mesh_writer_extensions() { return extensions(false); }
std::string mesh_reader_extensions() { return extensions(true); }

void write_mesh(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress,
                const MeshFileNotes& notes) {
    if (const Format* f = format_of(path)) {
        if (notes.quantize && f->extension != ".glb")
            throw Error("cannot write '" + path.string() +
                        "' quantized: integer positions and normals (KHR_mesh_quantization) are a .glb's");
        return f->write(mesh, path, progress, notes);
    }
    throw Error("cannot write '" + path.string() + "': unknown mesh format '" + path.extension().string() +
                "' (expected " + mesh_writer_extensions() + ")");
}

Mesh read_mesh(const std::filesystem::path& path) {
    if (const Format* f = format_of(path); f && f->read) return f->read(path);
    throw Error("cannot read '" + path.string() + "': unknown mesh format '" + path.extension().string() +
                "' (expected " + mesh_reader_extensions() + ")");
}

}  // namespace vkiso::io
