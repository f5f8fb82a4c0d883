#include <io/atomic_file.hpp>
#include "mesh_writers.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <ostream>
#include <vector>

static_assert(std::endian::native == std::endian::little, "the STL writer assumes a little-endian host");

namespace vkiso::io {

void write_stl(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress,
               const MeshFileNotes& notes) {
    if (mesh.triangle_count() > std::numeric_limits<std::uint32_t>::max())
        throw Error("cannot write '" + path.string() + "': binary STL holds at most 2^32-1 triangles");
    for (std::uint32_t i : mesh.indices)
        if (i >= mesh.vertex_count()) throw Error("cannot write '" + path.string() + "': mesh index out of range");
    write_atomically(path, [&](std::ostream& out) {
        char header[80] = {};
        // Must not begin with "solid": readers take that for ASCII.
        const std::string text = "vkiso binary STL" + (notes.space.empty() ? std::string() : ", space " + notes.space);
        std::memcpy(header, text.data(), std::min(text.size(), sizeof header));
        out.write(header, 80);
        const std::uint32_t count = std::uint32_t(mesh.triangle_count());
        out.write(reinterpret_cast<const char*>(&count), 4);
        // In blocks, so a large mesh is never held twice in memory.
        constexpr std::size_t kBlock = 1 << 16;
        std::vector<char> facets(50 * kBlock);
        for (std::size_t first = 0; first < count; first += kBlock) {
            const std::size_t n = std::min<std::size_t>(kBlock, count - first);
            for (std::size_t t = first; t < first + n; ++t) {
                const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                                c = mesh.positions[mesh.indices[3 * t + 2]];
                // In double: the cross product's squared length overflows a float
                // for triangles larger than about 2^31 (vkiso.hpp allows coordinates to 2^60).
                const glm::dvec3 normal = glm::cross(glm::dvec3(b - a), glm::dvec3(c - a));
                const double len = glm::length(normal);
                const glm::vec3 unit = len > 0 ? glm::vec3(normal / len) : glm::vec3(0.0f);
                char* f = &facets[50 * (t - first)];
                std::memcpy(f, &unit, 12);
                std::memcpy(f + 12, &a, 12);
                std::memcpy(f + 24, &b, 12);
                std::memcpy(f + 36, &c, 12);
                f[48] = f[49] = 0;  // the attribute word
            }
            out.write(facets.data(), std::streamsize(50 * n));
            if (progress) progress(double(first + n) / double(count));
        }
    });
}

}  // namespace vkiso::io
