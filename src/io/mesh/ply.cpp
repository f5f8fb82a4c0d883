#include <io/atomic_file.hpp>
#include "mesh_writers.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes a little-endian host");

namespace vkiso::io {

std::string ply_header(std::size_t vertices, std::size_t triangles, const MeshFileNotes& notes) {
    return "ply\nformat binary_little_endian 1.0\n" +
           (notes.space.empty() ? std::string() : "comment vkiso space " + notes.space + "\n") + "element vertex " + std::to_string(vertices) +
           "\nproperty float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\n"
           "element face " + std::to_string(triangles) + "\nproperty list uchar uint vertex_indices\nend_header\n";
}

void write_ply(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress,
               const MeshFileNotes& notes) {
    if (mesh.normals.size() != mesh.positions.size()) throw Error("mesh has a normal count unlike its vertex count");
    write_atomically(path, [&](std::ostream& out) {
        out << ply_header(mesh.vertex_count(), mesh.triangle_count(), notes);
        // In blocks of kBlock records (1.5 MiB of vertices, 0.8 MiB of faces),
        // so the mesh is never held twice in memory.
        constexpr std::size_t kBlock = 1 << 16;
        const std::size_t nv = mesh.vertex_count(), nt = mesh.triangle_count();
        const double total = double(kPlyVertexBytes * nv + kPlyFaceBytes * nt);
        std::vector<char> block(kPlyVertexBytes * kBlock);
        for (std::size_t first = 0; first < nv; first += kBlock) {
            const std::size_t n = std::min(kBlock, nv - first);
            for (std::size_t v = 0; v < n; ++v) {
                std::memcpy(&block[24 * v], &mesh.positions[first + v], 12);
                std::memcpy(&block[24 * v + 12], &mesh.normals[first + v], 12);
            }
            out.write(block.data(), std::streamsize(24 * n));
            if (progress) progress(double(24 * (first + n)) / total);
        }
        for (std::size_t first = 0; first < nt; first += kBlock) {
            const std::size_t n = std::min(kBlock, nt - first);
            for (std::size_t t = 0; t < n; ++t) {
                block[13 * t] = 3;
                std::memcpy(&block[13 * t + 1], &mesh.indices[3 * (first + t)], 12);
            }
            out.write(block.data(), std::streamsize(13 * n));
            if (progress) progress(double(24 * nv + 13 * (first + n)) / total);
        }
    });
}

}  // namespace vkiso::io
