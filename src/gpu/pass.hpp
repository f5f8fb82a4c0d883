// A compute pass: one shader of shaders/, its descriptor layout (read from
// the shader's SPIR-V: what it binds is what it declares and uses), its
// pipelines (one per sample type where it reads samples, built on first
// use), and how it is recorded. The extractor composes passes and keeps
// its buffers in a Bindings table by the binding ids of config.h, from
// which each pass binds what its shader names. Adding a pass is a shader,
// a Pass and one record call.
#pragma once

#include "vulkan.hpp"
#include "pipeline_cache.hpp"
#include "spirv_reflect.hpp"

#include <config.h>

#include <array>
#include <deque>
#include <cstdint>
#include <span>
#include <vector>

namespace vkiso::gpu {

// The buffers (ranges of them) and texel views the passes bind, by binding
// id (VKISO_BINDING_* in config.h). Every set() makes the entry new, so
// each pass that binds it writes it again the next time it is recorded;
// nothing else is written. Between submissions that use it only, and not
// between two records of one pass into one command buffer.
class Bindings {
public:
    struct Entry {
        VkDescriptorBufferInfo buffer{};    // a storage or uniform buffer's range
        VkBufferView view = VK_NULL_HANDLE;  // or a texel buffer's view
        std::uint64_t version = 0;          // 0: nothing set
    };
    // The whole of `buffer` (an empty Buffer clears the entry).
    void set(std::uint32_t binding, const Buffer& buffer);
    void set(std::uint32_t binding, const VkDescriptorBufferInfo& range);
    void set(std::uint32_t binding, VkBufferView view);
    const Entry& at(std::uint32_t binding) const;

private:
    Entry& entry(std::uint32_t binding);
    std::vector<Entry> entries_;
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
    // `push_bytes`: its push constants (a PointPass, or the scan's
    // ScanPass). `lanes`, where not 0, is the workgroup width of a shader
    // that takes it as specialization constant VKISO_SPEC_POINT_LANES
    // (classify.comp). `sets`: the descriptor sets it keeps, one per
    // Bindings table it is recorded with (the scan's levels).
    Pass(Context& context, const PipelineCache& cache, std::span<const std::uint32_t> spirv, std::uint32_t push_bytes,
         std::uint32_t lanes = 0, std::uint32_t sets = 1);
    Pass(Pass&&) noexcept = default;
    Pass& operator=(Pass&&) noexcept = default;
    // Points descriptor set `set` at `bindings`' entries for what the
    // shader uses (those set since it last did; throws vkiso::Error
    // where one holds nothing), binds the pipeline that reads samples as
    // `read` says and the set, pushes `push` and dispatches.
    void record(VkCommandBuffer cmd, const Bindings& bindings, const void* push, Groups groups, SampleRead read = {},
                std::uint32_t set = 0);
    // Builds the pipeline for `read` now.
    VkPipeline pipeline(SampleRead read = {});
    std::size_t pipelines_built() const;
    // What the shader binds (set 0).
    const std::vector<ShaderBinding>& bindings() const { return bindings_; }

private:
    void update(std::uint32_t set, const Bindings& bindings);

    Context* context_ = nullptr;
    const PipelineCache* cache_ = nullptr;
    std::span<const std::uint32_t> spirv_;
    std::uint32_t push_bytes_ = 0, lanes_ = 0;
    std::vector<ShaderBinding> bindings_;
    DescriptorSetLayout set_layout_;
    PipelineLayout pipeline_layout_;
    DescriptorPool pool_;
    std::vector<VkDescriptorSet> sets_;             // none where the shader binds nothing
    std::vector<std::vector<std::uint64_t>> written_;  // per set, per binding: the version of the entry written
    std::array<Pipeline, 2 * VKISO_SAMPLE_TYPES> pipelines_;  // by type, storage reads first
};

// An engine's passes, made on one context and pipeline cache, where they
// stay put (add() returns a reference that lasts as long as this), with
// push constants of `push_bytes` (a PointPass's).
class Passes {
public:
    Passes(Context& context, const PipelineCache& cache, std::uint32_t push_bytes = sizeof(PointPass))
        : context_(context), cache_(cache), push_bytes_(push_bytes) {}
    // A pass of `spirv` (Pass's `lanes`).
    Pass& add(std::span<const std::uint32_t> spirv, std::uint32_t lanes = 0) {
        return passes_.emplace_back(context_, cache_, spirv, push_bytes_, lanes);
    }
    std::size_t pipelines_built() const;

private:
    Context& context_;
    const PipelineCache& cache_;
    std::uint32_t push_bytes_;
    std::deque<Pass> passes_;
};

// A memory dependency between passes: `src` writes become visible to `dst`.
void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
             VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);
// One dispatch's shader writes, made visible to the next dispatch's shaders
// and to indirect dispatches that read them.
void compute_barrier(VkCommandBuffer cmd);

}  // namespace vkiso::gpu
