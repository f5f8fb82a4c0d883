// What the renderer draws: an extraction recorded in the same submission, or
// a mesh from the host laid out as an extraction's DrawTarget.
#include "render.hpp"

#include <vk/buffer.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace vkiso::render {

namespace {

constexpr VkDeviceSize kVertexBytes = 24, kTriangleBytes = 12;

// A first guess at the output's size from the grid's faces: a surface grows
// with the area of the grid, not its volume. A guess that is too small costs
// one more submission (the status word says how much was needed).
std::uint64_t guess_triangles(const gpu::ResidentVolume& v) {
    return 8 * (std::uint64_t(v.nx) * v.ny + std::uint64_t(v.ny) * v.nz + std::uint64_t(v.nx) * v.nz);
}

}  // namespace

Image render_extraction(Renderer& renderer, gpu::Extractor& extractor, const gpu::ResidentVolume& volume, float iso,
                        Method method, const RenderOptions& options) {
    const std::uint64_t range = renderer.context().limits().maxStorageBufferRange;
    std::uint64_t triangles = std::min(guess_triangles(volume), range / kTriangleBytes);
    std::uint64_t vertices = std::min(triangles / 2 + 16, range / kVertexBytes);
    const VkBufferUsageFlags draw_usage =
        VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
    for (int attempt = 0;; ++attempt) {
        gpu::DrawBuffers buffers = extractor.allocate(vertices, triangles, draw_usage);
        const gpu::DrawTarget& target = buffers.target();
        Image image = renderer.draw(target, options, [&](VkCommandBuffer cmd) {
            extractor.record(cmd, volume, iso, method, target);
        });
        const gpu::DrawStatus status = extractor.read_status(target);
        if (!status.overflow) return image;
        if (attempt > 0 || status.vertices > range / kVertexBytes || status.triangles > range / kTriangleBytes)
            throw Error("render: the mesh (" + std::to_string(status.vertices) + " vertices, " +
                        std::to_string(status.triangles) + " triangles) does not fit one storage binding of " +
                        std::to_string(range) + " bytes on '" + renderer.context().info().name + "'");
        vertices = status.vertices;
        triangles = status.triangles;
    }
}

namespace {

// The checks render_mesh makes of each mesh.
void check_mesh(const Mesh& mesh) {
    if (mesh.indices.size() % 3 != 0) throw Error("render: the mesh's index count is not a multiple of 3");
    if (mesh.normals.size() != mesh.positions.size()) throw Error("render: the mesh has not one normal per vertex");
    for (std::size_t i = 0; i < mesh.indices.size(); ++i)
        if (mesh.indices[i] >= mesh.positions.size())
            throw Error("render: index " + std::to_string(i) + " names vertex " + std::to_string(mesh.indices[i]) +
                        " of " + std::to_string(mesh.positions.size()));
    // A NaN or infinite vertex would make the box, and so the camera, NaN.
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        const glm::vec3& p = mesh.positions[v];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error("render: vertex " + std::to_string(v) + " has a non-finite position");
    }
}

// The meshes one after the other in host-visible buffers laid out as an
// extraction's DrawTarget, each mesh's indices offset by the vertices before
// it; with `coloured`, each mesh is a part in its colour.
Image draw_meshes(Renderer& renderer, std::span<const ColouredMesh> meshes, const RenderOptions& options,
                  bool coloured) {
    std::uint64_t vertex_count = 0, index_count = 0;
    for (const ColouredMesh& m : meshes) {
        check_mesh(*m.mesh);
        vertex_count += m.mesh->vertex_count();
        index_count += m.mesh->indices.size();
    }
    gpu::Context& context = renderer.context();
    const std::uint64_t range = context.limits().maxStorageBufferRange;
    const std::uint64_t vertex_bytes = vertex_count * kVertexBytes, index_bytes = index_count * 4;
    if (vertex_bytes > range || index_bytes > range)
        throw Error("render: the mesh (" + std::to_string(vertex_count) + " vertices, " +
                    std::to_string(index_count / 3) + " triangles) does not fit one storage binding of " +
                    std::to_string(range) + " bytes");
    if (index_count > 0xffffffffu / 2 || vertex_count > 0xffffffffu)
        throw Error("render: the mesh has more triangles than one draw can hold");
    // Host-visible buffers the host fills in place: what an extraction would
    // have written, in its layout.
    constexpr VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    const vk::Buffer vertices(context, std::max<std::uint64_t>(vertex_bytes, kVertexBytes),
                               storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, gpu::MemoryUse::upload);
    const vk::Buffer indices(context, std::max<std::uint64_t>(index_bytes, kTriangleBytes),
                              storage | VK_BUFFER_USAGE_INDEX_BUFFER_BIT, gpu::MemoryUse::upload);
    const vk::Buffer draw(context, sizeof(VkDrawIndexedIndirectCommand), storage | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT,
                           gpu::MemoryUse::upload);
    const vk::Buffer status(context, sizeof(gpu::DrawStatus), storage, gpu::MemoryUse::upload);
    auto* v = vertices.as<float>();
    auto* ix = indices.as<std::uint32_t>();
    std::vector<SurfacePart> parts;
    std::uint32_t first_vertex = 0, first_index = 0;
    for (const ColouredMesh& cm : meshes) {
        const Mesh& mesh = *cm.mesh;
        for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
            std::memcpy(v + 6 * (first_vertex + i), &mesh.positions[i], 12);
            std::memcpy(v + 6 * (first_vertex + i) + 3, &mesh.normals[i], 12);
        }
        for (std::size_t i = 0; i < mesh.indices.size(); ++i) ix[first_index + i] = mesh.indices[i] + first_vertex;
        parts.push_back({first_index, std::uint32_t(mesh.indices.size()), cm.colour});
        first_vertex += std::uint32_t(mesh.vertex_count());
        first_index += std::uint32_t(mesh.indices.size());
    }
    const VkDrawIndexedIndirectCommand command{std::uint32_t(index_count), 1, 0, 0, 0};
    std::memcpy(draw.data(), &command, sizeof command);
    const gpu::DrawStatus counts{0, std::uint32_t(vertex_count), std::uint32_t(index_count / 3), 0};
    std::memcpy(status.data(), &counts, sizeof counts);
    const gpu::DrawTarget target{{vertices.handle(), 0, vertices.size()},
                                 {indices.handle(), 0, indices.size()},
                                 {draw.handle(), 0, draw.size()},
                                 {status.handle(), 0, status.size()}};
    if (!coloured) parts.clear();
    return renderer.draw(target, options, {}, parts);
}

}  // namespace

Image render_mesh(Renderer& renderer, const Mesh& mesh, const RenderOptions& options) {
    const ColouredMesh one{&mesh, options.surface};
    return draw_meshes(renderer, {&one, 1}, options, false);
}

Image render_meshes(Renderer& renderer, std::span<const ColouredMesh> meshes, const RenderOptions& options) {
    for (const ColouredMesh& m : meshes)
        if (!m.mesh) throw Error("render: render_meshes was given no mesh");
    return draw_meshes(renderer, meshes, options, true);
}

glm::vec3 label_colour(std::int64_t label) {
    // The hue in turns: label * 137.5077 degrees (the golden angle).
    constexpr double golden_turns = 0.38196601125010515;  // 137.5077... / 360
    const double h = std::fmod(double(label) * golden_turns, 1.0);
    const double hue = (h < 0 ? h + 1.0 : h) * 6.0;
    const double s = 0.6, value = 0.95;
    const int sector = int(hue) % 6;
    const double f = hue - std::floor(hue);
    const double p = value * (1 - s), q = value * (1 - s * f), t = value * (1 - s * (1 - f));
    const double rgb[6][3] = {{value, t, p}, {q, value, p}, {p, value, t}, {p, q, value}, {t, p, value}, {value, p, q}};
    return {float(rgb[sector][0]), float(rgb[sector][1]), float(rgb[sector][2])};
}

}  // namespace vkiso::render
