// A compute pass: one shader of shaders/, its pipelines (one per sample type
// where it reads samples, built on first use), and how it is recorded. The
// extractor composes passes; adding one is a shader, a Pass and one record
// call.
#pragma once

#include "vulkan.hpp"
#include "pipeline_cache.hpp"

#include <config.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace vkiso::gpu {

// The descriptor set layout and pipeline layout that passes share, with
// descriptor sets to bind their buffers: binding b of type types[b] (storage
// buffers and uniform texel buffers), a push constant block of `push_bytes`.
class PassLayout {
public:
    PassLayout(const Context& context, std::span<const VkDescriptorType> types, std::uint32_t push_bytes, std::uint32_t sets);
    VkPipelineLayout pipeline_layout() const { return pipeline_layout_.get(); }
    std::uint32_t bindings() const { return std::uint32_t(types_.size()); }
    // Points set `set`'s storage bindings at `buffers` (in binding order; a
    // null entry, an empty Buffer or a texel binding leaves its binding as
    // it was, for passes that do not read it). Only between submissions
    // that use the set.
    void bind(std::uint32_t set, std::span<const Buffer* const> buffers) const;
    // The same with ranges of any buffers (a null handle leaves its binding).
    void bind(std::uint32_t set, std::span<const VkDescriptorBufferInfo> ranges) const;
    // Points texel binding `binding` of set `set` at `view`.
    void bind_texels(std::uint32_t set, std::uint32_t binding, VkBufferView view) const;
    // Binds set `set` and pushes `push` (push_bytes of it) for the next dispatches.
    void use(VkCommandBuffer cmd, std::uint32_t set, const void* push) const;

private:
    VkDevice device_;
    std::vector<VkDescriptorType> types_;
    std::uint32_t push_bytes_;
    DescriptorSetLayout set_layout_;
    PipelineLayout pipeline_layout_;
    DescriptorPool pool_;
    std::vector<VkDescriptorSet> sets_;
};

// `groups` workgroups as a dispatch folded into y past VKISO_MAX_GROUPS_X
// (the shaders unfold it: group_index() in bindings.glsl; compact.comp
// folds the device-sized dispatches the same way).
Dispatch folded(std::uint64_t groups);

// Where a dispatch's size comes from.
struct Groups {
    std::uint32_t count = 0;           // workgroups, folded into y past VKISO_MAX_GROUPS_X
    const Buffer* indirect = nullptr;  // or a VkDispatchIndirectCommand written on the device
    VkDeviceSize offset = 0;
    static Groups direct(std::uint64_t n) { return {std::uint32_t(n), nullptr, 0}; }
    static Groups from(const Buffer& b, VkDeviceSize offset) { return {0, &b, offset}; }
};

// How a pass reads samples (bindings.glsl's specialization constants): of
// which type, VKISO_SAMPLE_*, and from the texel binding or the storage one.
struct SampleRead {
    int type = VKISO_SAMPLE_F32;
    bool texels = false;
};

class Pass {
public:
    Pass() = default;
    // `lanes`, where not 0, is the workgroup width of a shader that takes it
    // as specialization constant VKISO_SPEC_POINT_LANES (classify.comp).
    Pass(Context& context, const PipelineCache& cache, const PassLayout& layout, std::span<const std::uint32_t> spirv,
         std::uint32_t lanes = 0);
    // Binds the pipeline that reads samples as `read` says and dispatches.
    void record(VkCommandBuffer cmd, Groups groups, SampleRead read = {});
    // Builds the pipeline for `read` now.
    VkPipeline pipeline(SampleRead read = {});
    std::size_t pipelines_built() const;

private:
    Context* context_ = nullptr;
    const PipelineCache* cache_ = nullptr;
    const PassLayout* layout_ = nullptr;
    std::span<const std::uint32_t> spirv_;
    std::uint32_t lanes_ = 0;
    std::array<Pipeline, 2 * VKISO_SAMPLE_TYPES> pipelines_;  // by type, storage reads first
};

// A memory dependency between passes: `src` writes become visible to `dst`.
void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
             VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);
// One dispatch's shader writes, made visible to the next dispatch's shaders
// and to indirect dispatches that read them.
void compute_barrier(VkCommandBuffer cmd);

}  // namespace vkiso::gpu
