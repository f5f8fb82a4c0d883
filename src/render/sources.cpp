// What the renderer draws: an extraction recorded in the same submission, or
// a mesh from the host laid out as an extraction's DrawTarget.
#include "render.hpp"

#include <vk/buffer.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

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

Image render_mesh(Renderer& renderer, const Mesh& mesh, const RenderOptions& options) {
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
    gpu::Context& context = renderer.context();
    const std::uint64_t range = context.limits().maxStorageBufferRange;
    const std::uint64_t vertex_bytes = mesh.vertex_count() * kVertexBytes, index_bytes = mesh.indices.size() * 4;
    if (vertex_bytes > range || index_bytes > range)
        throw Error("render: the mesh (" + std::to_string(mesh.vertex_count()) + " vertices, " +
                    std::to_string(mesh.triangle_count()) + " triangles) does not fit one storage binding of " +
                    std::to_string(range) + " bytes");
    if (mesh.indices.size() > 0xffffffffu / 2) throw Error("render: the mesh has more triangles than one draw can hold");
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
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
        std::memcpy(v + 6 * i, &mesh.positions[i], 12);
        std::memcpy(v + 6 * i + 3, &mesh.normals[i], 12);
    }
    if (!mesh.indices.empty()) std::memcpy(indices.data(), mesh.indices.data(), index_bytes);
    const VkDrawIndexedIndirectCommand command{std::uint32_t(mesh.indices.size()), 1, 0, 0, 0};
    std::memcpy(draw.data(), &command, sizeof command);
    const gpu::DrawStatus counts{0, std::uint32_t(mesh.vertex_count()), std::uint32_t(mesh.triangle_count()), 0};
    std::memcpy(status.data(), &counts, sizeof counts);
    const gpu::DrawTarget target{{vertices.handle(), 0, vertices.size()},
                                 {indices.handle(), 0, indices.size()},
                                 {draw.handle(), 0, draw.size()},
                                 {status.handle(), 0, status.size()}};
    return renderer.draw(target, options);
}

}  // namespace vkiso::render
