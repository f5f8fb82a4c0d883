#include "atomic_file.hpp"
#include "mesh_writers.hpp"

#include <glm/geometric.hpp>

#include <bit>
#include <cstring>
#include <limits>
#include <ostream>
#include <vector>

static_assert(std::endian::native == std::endian::little, "the STL writer assumes a little-endian host");

namespace vkiso::io {

void write_stl(const Mesh& mesh, const std::filesystem::path& path) {
    if (mesh.triangle_count() > std::numeric_limits<std::uint32_t>::max())
        throw Error("cannot write '" + path.string() + "': binary STL holds at most 2^32-1 triangles");
    for (std::uint32_t i : mesh.indices)
        if (i >= mesh.vertex_count()) throw Error("cannot write '" + path.string() + "': mesh index out of range");
    write_atomically(path, [&](std::ostream& out) {
        char header[80] = {};
        std::memcpy(header, "vkiso binary STL", 16);  // must not begin with "solid": readers take that for ASCII
        out.write(header, 80);
        const std::uint32_t count = std::uint32_t(mesh.triangle_count());
        out.write(reinterpret_cast<const char*>(&count), 4);
        std::vector<char> facets(50 * std::size_t(count));
        for (std::size_t t = 0; t < count; ++t) {
            const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                            c = mesh.positions[mesh.indices[3 * t + 2]];
            const glm::vec3 n = glm::cross(b - a, c - a);
            const float len = glm::length(n);
            const glm::vec3 unit = len > 0 ? n / len : glm::vec3(0.0f);
            char* f = &facets[50 * t];
            std::memcpy(f, &unit, 12);
            std::memcpy(f + 12, &a, 12);
            std::memcpy(f + 24, &b, 12);
            std::memcpy(f + 36, &c, 12);
            // the last two bytes, the attribute word, stay zero
        }
        out.write(facets.data(), std::streamsize(facets.size()));
    });
}

}  // namespace vkiso::io
