#include <io/atomic_file.hpp>
#include "mesh_writers.hpp"

#include <charconv>
#include <ostream>
#include <string>

namespace vkiso::io {

namespace {

// Shortest text that reads back as the same float.
void put(std::string& s, float v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
}

void put(std::string& s, std::uint64_t v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
}

}  // namespace

void write_obj(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress,
               const MeshFileNotes& notes) {
    if (mesh.normals.size() != mesh.positions.size()) throw Error("mesh has a normal count unlike its vertex count");
    write_atomically(path, [&](std::ostream& out) {
        out << "# vkiso iso-surface: " << mesh.vertex_count() << " vertices, " << mesh.triangle_count()
            << " triangles\n";
        if (!notes.space.empty()) out << "# vkiso space " << notes.space << "\n";
        // In blocks, so a large mesh never sits in memory twice as text.
        std::string block;
        const double lines = double(2 * mesh.vertex_count() + mesh.triangle_count());
        std::size_t done = 0;  // lines made
        auto flush = [&](bool force) {
            if (!force && block.size() <= (1u << 20)) return;
            out.write(block.data(), std::streamsize(block.size()));
            block.clear();
            if (progress && lines > 0) progress(double(done) / lines);
        };
        for (const glm::vec3& p : mesh.positions) {
            block += "v ", put(block, p.x), block += ' ', put(block, p.y), block += ' ', put(block, p.z), block += '\n', ++done;
            flush(false);
        }
        for (const glm::vec3& n : mesh.normals) {
            block += "vn ", put(block, n.x), block += ' ', put(block, n.y), block += ' ', put(block, n.z), block += '\n', ++done;
            flush(false);
        }
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            block += 'f';
            for (int c = 0; c < 3; ++c) {
                const std::uint64_t i = std::uint64_t(mesh.indices[3 * t + c]) + 1;
                block += ' ', put(block, i), block += "//", put(block, i);
            }
            block += '\n', ++done;
            flush(false);
        }
        flush(true);
    });
}

}  // namespace vkiso::io
