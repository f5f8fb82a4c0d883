#include "atomic_file.hpp"
#include "mesh_writers.hpp"

#include <bit>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes a little-endian host");

namespace vkiso::io {

void write_ply(const Mesh& mesh, const std::filesystem::path& path) {
    if (mesh.normals.size() != mesh.positions.size()) throw Error("mesh has a normal count unlike its vertex count");
    write_atomically(path, [&](std::ostream& out) {
        out << "ply\nformat binary_little_endian 1.0\n"
            << "element vertex " << mesh.vertex_count() << "\n"
            << "property float x\nproperty float y\nproperty float z\n"
            << "property float nx\nproperty float ny\nproperty float nz\n"
            << "element face " << mesh.triangle_count() << "\n"
            << "property list uchar uint vertex_indices\nend_header\n";
        std::vector<float> vertex(6 * mesh.vertex_count());
        for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
            std::memcpy(&vertex[6 * v], &mesh.positions[v], 12);
            std::memcpy(&vertex[6 * v + 3], &mesh.normals[v], 12);
        }
        out.write(reinterpret_cast<const char*>(vertex.data()), std::streamsize(vertex.size() * 4));
        std::vector<char> faces(13 * mesh.triangle_count());
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            faces[13 * t] = 3;
            std::memcpy(&faces[13 * t + 1], &mesh.indices[3 * t], 12);
        }
        out.write(faces.data(), std::streamsize(faces.size()));
    });
}

}  // namespace vkiso::io
