#include "smooth.hpp"

#include <core/sinc.hpp>
#include <vkiso/spirv.hpp>

#include <cstring>

#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>

namespace vkiso::gpu {

namespace {

constexpr VkPipelineStageFlags kCompute = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
constexpr VkPipelineStageFlags kTransfer = VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

}  // namespace

Smoother::Smoother(Context& context, const PipelineCache& cache)
    : context_(context),
      plan_(context, cache, spirv::smooth_plan, sizeof(SmoothPass)),
      count_(context, cache, spirv::smooth_count, sizeof(SmoothPass)),
      bounds_(context, cache, spirv::smooth_bounds, sizeof(SmoothPass)),
      fill_(context, cache, spirv::smooth_fill, sizeof(SmoothPass)),
      rows_(context, cache, spirv::smooth_rows, sizeof(SmoothPass)),
      step_(context, cache, spirv::smooth_step, sizeof(SmoothPass)),
      sinc_(context, cache, spirv::smooth_sinc, sizeof(SmoothPass)),
      store_(context, cache, spirv::smooth_store, sizeof(SmoothPass)),
      normals_(context, cache, spirv::smooth_normals, sizeof(SmoothPass)),
      scan_(context, cache, 1, false) {
    for (Pass* p : {&plan_, &count_, &bounds_, &fill_, &rows_, &step_, &sinc_, &store_, &normals_}) p->pipeline();
}

void Smoother::ensure(std::uint64_t vertices, std::uint64_t triangles) {
    vertices = std::max<std::uint64_t>(vertices, 1);
    triangles = std::max<std::uint64_t>(triangles, 1);
    if (vertices <= vertex_room_ && triangles <= triangle_room_) return;
    const VkDeviceSize range = context_.limits().maxStorageBufferRange;
    const auto make = [&](Buffer& b, VkDeviceSize bytes, VkBufferUsageFlags usage, const char* what) {
        if (bytes > range)
            throw Error("smooth: " + std::string(what) + " for " + std::to_string(vertices) + " vertices and " +
                        std::to_string(triangles) + " triangles take " + std::to_string(bytes) +
                        " bytes, beyond maxStorageBufferRange (" + std::to_string(range) + ")");
        b = Buffer(context_, bytes, usage);
    };
    if (!work_.handle()) {
        make(work_, sizeof(SmoothWork), kStorage | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, "the work block");
        make(params_, sizeof(SmoothParams), kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, "the parameters");
        make(bounds_box_, 8 * sizeof(std::uint32_t), kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, "the box");
    }
    const VkBufferUsageFlags scanned = kStorage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    make(counts_, vertices * sizeof(uvec2), scanned, "the row counts");
    make(filled_, vertices * sizeof(uvec2), kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, "the rows' fill");
    make(neighbours_, triangles * 6 * sizeof(std::uint32_t), kStorage, "the neighbour rows");
    make(around_, triangles * 3 * sizeof(std::uint32_t), kStorage, "the triangle rows");
    make(faces_, vertices * sizeof(std::uint32_t), kStorage, "the face bits");
    make(positions_, vertices * 12 * sizeof(double), kStorage, "the iterates");
    scan_.prepare(0, counts_, work_, vertices);
    vertex_room_ = vertices;
    triangle_room_ = triangles;
    Bindings& b = bindings_;
    b.set(VKISO_SMOOTH_BINDING_WORK, work_);
    b.set(VKISO_SMOOTH_BINDING_COUNTS, counts_);
    b.set(VKISO_SMOOTH_BINDING_FILL, filled_);
    b.set(VKISO_SMOOTH_BINDING_NEIGHBOURS, neighbours_);
    b.set(VKISO_SMOOTH_BINDING_AROUND, around_);
    b.set(VKISO_SMOOTH_BINDING_FACES, faces_);
    b.set(VKISO_SMOOTH_BINDING_POSITIONS, positions_);
    b.set(VKISO_SMOOTH_BINDING_PARAMS, params_);
    b.set(VKISO_SMOOTH_BINDING_BOUNDS, bounds_box_);
}

void Smoother::check_device(const Context& context) {
    if (!context.info().float64)
        throw Error("smooth: device '" + context.info().name +
                    "' has no shaderFloat64 enabled (the GPU's smoothing computes in double; an adopted device says "
                    "so in AdoptedDevice::shader_float64)");
}

void Smoother::check(VkCommandBuffer cmd, const DrawTarget& target) const {
    if (!cmd) throw Error("smooth: no command buffer");
    check_device(context_);
    for (const auto& [r, name] : {std::pair{&target.vertices, "vertices"}, std::pair{&target.indices, "indices"},
                                  std::pair{&target.status, "status"}})
        if (!r->buffer) throw Error(std::string("smooth: draw target: ") + name + " has no buffer");
}

void Smoother::record_rows(VkCommandBuffer cmd, const DrawTarget& target, const std::vector<double>& factors,
                           const GridFaces* faces) {
    ensure(target.vertices.size / 24, target.indices.size / 12);
    if (factors.size() > factor_room_) {
        const VkDeviceSize bytes = factors.size() * sizeof(double);
        factors_ = Buffer(context_, bytes, kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
        factors_upload_ = Buffer(context_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::upload);
        factor_room_ = factors.size();
        bindings_.set(VKISO_SMOOTH_BINDING_FACTORS, factors_);
    }
    bindings_.set(VKISO_SMOOTH_BINDING_VERTICES, {target.vertices.buffer, target.vertices.offset, target.vertices.size});
    bindings_.set(VKISO_SMOOTH_BINDING_INDICES, {target.indices.buffer, target.indices.offset, target.indices.size});
    bindings_.set(VKISO_SMOOTH_BINDING_STATUS, {target.status.buffer, target.status.offset, target.status.size});

    SmoothParams p{};
    if (faces) {
        p.face_lo = {float(faces->lo.x), float(faces->lo.y), float(faces->lo.z), 0.0f};
        p.face_hi = {float(faces->hi.x), float(faces->hi.y), float(faces->hi.z), 0.0f};
        p.faces = 1;
    }
    const std::uint32_t box[8] = {~0u, ~0u, ~0u, 0, 0, 0, 0, 0};  // lo keys from the top, hi from 0

    // After every earlier compute and transfer access on the queue (record()'s
    // writes of the target, this smoother's last use of its buffers).
    barrier(cmd, kCompute | kTransfer, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, kCompute | kTransfer,
            VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
    // (The staging buffer is written now, at record time: one smooth() per
    // submission until it has completed, as the header says.)
    std::memcpy(factors_upload_.data(), factors.data(), factors.size() * sizeof(double));
    const VkBufferCopy region{0, 0, factors.size() * sizeof(double)};
    vkCmdCopyBuffer(cmd, factors_upload_.handle(), factors_.handle(), 1, &region);
    vkCmdUpdateBuffer(cmd, params_.handle(), 0, sizeof p, &p);
    vkCmdUpdateBuffer(cmd, bounds_box_.handle(), 0, sizeof box, box);
    vkCmdFillBuffer(cmd, counts_.handle(), 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, filled_.handle(), 0, VK_WHOLE_SIZE, 0);
    barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT, kCompute, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);

    const SmoothPass sp{};
    const Groups vertices = Groups::from(work_, offsetof(SmoothWork, vertices));
    const Groups triangles = Groups::from(work_, offsetof(SmoothWork, triangles));
    plan_.record(cmd, bindings_, &sp, Groups::direct(1));
    compute_barrier(cmd);
    count_.record(cmd, bindings_, &sp, triangles);
    bounds_.record(cmd, bindings_, &sp, vertices);
    compute_barrier(cmd);
    scan_.record(cmd, 0, work_);  // (ends with a barrier)
    fill_.record(cmd, bindings_, &sp, triangles);
    compute_barrier(cmd);
    rows_.record(cmd, bindings_, &sp, vertices);
    compute_barrier(cmd);
}

void Smoother::record_store(VkCommandBuffer cmd, std::uint32_t from) {
    const Groups vertices = Groups::from(work_, offsetof(SmoothWork, vertices));
    const SmoothPass sp{from, 0, 0, 0};
    store_.record(cmd, bindings_, &sp, vertices);
    compute_barrier(cmd);
    normals_.record(cmd, bindings_, &sp, vertices);
}

void Smoother::record(VkCommandBuffer cmd, const DrawTarget& target, const TaubinOptions& o, const GridFaces* faces) {
    if (!(o.lambda > 0 && o.lambda < 1)) throw Error("smooth: lambda " + std::to_string(o.lambda) + " is not in (0, 1)");
    if (!(o.pass_band > 0 && o.pass_band < 1.0 / o.lambda))
        throw Error("smooth: pass band " + std::to_string(o.pass_band) + " is not in (0, 1/lambda)");
    check(cmd, target);
    if (o.iterations == 0) return;
    record_rows(cmd, target, {o.lambda, 1.0 / (o.pass_band - 1.0 / o.lambda)}, faces);  // mu: vkiso::taubin_mu
    const Groups vertices = Groups::from(work_, offsetof(SmoothWork, vertices));
    for (unsigned it = 0; it < 2 * o.iterations; ++it) {
        const SmoothPass sp{it % 2, it % 2, 0, 0};  // from iterate it % 2, by lambda on even steps and mu on odd ones
        step_.record(cmd, bindings_, &sp, vertices);
        compute_barrier(cmd);
    }
    record_store(cmd, 0);  // an even number of steps ends in iterate 0
}

void Smoother::record(VkCommandBuffer cmd, const DrawTarget& target, const SincOptions& o, const GridFaces* faces) {
    if (!(o.pass_band > 0 && o.pass_band < 2))
        throw Error("smooth_sinc: pass band " + std::to_string(o.pass_band) + " is not in (0, 2)");
    check(cmd, target);
    if (o.iterations == 0) return;
    record_rows(cmd, target, sinc_coefficients(o.iterations, o.pass_band), faces);
    const Groups vertices = Groups::from(work_, offsetof(SmoothWork, vertices));
    for (unsigned j = 1; j <= o.iterations; ++j) {
        const SmoothPass sp{0, 0, j, 0};
        sinc_.record(cmd, bindings_, &sp, vertices);
        compute_barrier(cmd);
    }
    record_store(cmd, 3);  // the sum
}

}  // namespace vkiso::gpu
