#include "pass.hpp"

#include "spirv_patch.hpp"
#include "vulkan.hpp"

#include <algorithm>

namespace vkiso::gpu {

namespace {

VkShaderModule make_module(VkDevice device, std::span<const std::uint32_t> words) {
    auto ci = vk_struct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    ci.codeSize = words.size() * 4;
    ci.pCode = words.data();
    VkShaderModule m = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateShaderModule(device, &ci, nullptr, &m));
    return m;
}

}  // namespace

PassLayout::PassLayout(const Context& context, std::span<const VkDescriptorType> types, std::uint32_t push_bytes,
                       std::uint32_t sets)
    : device_(context.device()), types_(types.begin(), types.end()), push_bytes_(push_bytes) {
    const std::uint32_t bindings = this->bindings();
    std::vector<VkDescriptorSetLayoutBinding> b(bindings);
    for (std::uint32_t i = 0; i < bindings; ++i) b[i] = {i, types_[i], 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    auto lci = vk_struct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    lci.bindingCount = bindings;
    lci.pBindings = b.data();
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateDescriptorSetLayout(device_, &lci, nullptr, &set_layout));
    set_layout_ = {device_, set_layout};

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    auto pci = vk_struct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    pci.setLayoutCount = 1;
    pci.pSetLayouts = &set_layout;
    pci.pushConstantRangeCount = 1;
    pci.pPushConstantRanges = &range;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreatePipelineLayout(device_, &pci, nullptr, &layout));
    pipeline_layout_ = {device_, layout};

    std::vector<VkDescriptorPoolSize> sizes;
    for (const VkDescriptorType t : types_) {
        const auto same = std::find_if(sizes.begin(), sizes.end(), [&](const VkDescriptorPoolSize& s) { return s.type == t; });
        if (same == sizes.end()) sizes.push_back({t, sets});
        else same->descriptorCount += sets;
    }
    auto dci = vk_struct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    dci.maxSets = sets;
    dci.poolSizeCount = std::uint32_t(sizes.size());
    dci.pPoolSizes = sizes.data();
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateDescriptorPool(device_, &dci, nullptr, &pool));
    pool_ = {device_, pool};

    std::vector<VkDescriptorSetLayout> layouts(sets, set_layout);
    sets_.resize(sets);
    auto ai = vk_struct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    ai.descriptorPool = pool;
    ai.descriptorSetCount = sets;
    ai.pSetLayouts = layouts.data();
    VKISO_VK_CHECK(vkAllocateDescriptorSets(device_, &ai, sets_.data()));
}

void PassLayout::bind(std::uint32_t set, std::span<const Buffer* const> buffers) const {
    std::vector<VkDescriptorBufferInfo> ranges(buffers.size());
    for (std::size_t b = 0; b < buffers.size(); ++b)
        if (buffers[b] && buffers[b]->handle()) ranges[b] = {buffers[b]->handle(), 0, VK_WHOLE_SIZE};
    bind(set, ranges);
}

void PassLayout::bind(std::uint32_t set, std::span<const VkDescriptorBufferInfo> ranges) const {
    std::vector<VkWriteDescriptorSet> writes;
    for (std::uint32_t b = 0; b < ranges.size() && b < bindings(); ++b) {
        // Not made yet (no pass that runs now reads it), or bound by bind_texels.
        if (!ranges[b].buffer || types_[b] != VK_DESCRIPTOR_TYPE_STORAGE_BUFFER) continue;
        auto w = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
        w.dstSet = sets_[set];
        w.dstBinding = b;
        w.descriptorCount = 1;
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w.pBufferInfo = &ranges[b];
        writes.push_back(w);
    }
    vkUpdateDescriptorSets(device_, std::uint32_t(writes.size()), writes.data(), 0, nullptr);
}

void PassLayout::bind_texels(std::uint32_t set, std::uint32_t binding, VkBufferView view) const {
    auto w = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = sets_[set];
    w.dstBinding = binding;
    w.descriptorCount = 1;
    w.descriptorType = types_.at(binding);
    w.pTexelBufferView = &view;
    vkUpdateDescriptorSets(device_, 1, &w, 0, nullptr);
}

void PassLayout::use(VkCommandBuffer cmd, std::uint32_t set, const void* push) const {
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout(), 0, 1, &sets_[set], 0, nullptr);
    vkCmdPushConstants(cmd, pipeline_layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
}

Pass::Pass(Context& context, const PipelineCache& cache, const PassLayout& layout, std::span<const std::uint32_t> spirv,
           std::uint32_t lanes)
    : context_(&context), cache_(&cache), layout_(&layout), spirv_(spirv), lanes_(lanes) {}

// Where the device can keep fp32 denormals, the shaders ask it to, so that
// denormal intermediates round as on the CPU (core/denormal.hpp says why
// topology never needs it).
VkPipeline Pass::pipeline(SampleRead read) {
    Pipeline& p = pipelines_.at(std::size_t(read.type + (read.texels ? VKISO_SAMPLE_TYPES : 0)));
    if (p) return p.get();
    const VkDevice device = context_->device();
    const std::vector<std::uint32_t> patched =
        context_->info().denorm_preserve ? with_denorm_preserve(spirv_) : std::vector<std::uint32_t>{};
    const VkShaderModule module = make_module(device, patched.empty() ? spirv_ : std::span<const std::uint32_t>(patched));
    const std::int32_t constants[3] = {read.type, read.texels ? 1 : 0, std::int32_t(lanes_)};
    const VkSpecializationMapEntry entries[3] = {{0, 0, 4}, {1, 4, 4}, {VKISO_SPEC_POINT_LANES, 8, 4}};
    const VkSpecializationInfo spec{lanes_ ? 3u : 2u, entries, lanes_ ? sizeof constants : 8, constants};
    auto ci = vk_struct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
    ci.stage = vk_struct<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = &spec;
    ci.layout = layout_->pipeline_layout();
    VkPipeline pipeline = VK_NULL_HANDLE;
    const VkResult r = vkCreateComputePipelines(device, cache_->handle(), 1, &ci, nullptr, &pipeline);
    vkDestroyShaderModule(device, module, nullptr);
    VKISO_VK_CHECK(r);
    p = {device, pipeline};
    return pipeline;
}

std::size_t Pass::pipelines_built() const {
    return std::size_t(std::count_if(pipelines_.begin(), pipelines_.end(), [](const Pipeline& p) { return bool(p); }));
}

void Pass::record(VkCommandBuffer cmd, Groups groups, SampleRead read) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline(read));
    if (groups.indirect) {
        vkCmdDispatchIndirect(cmd, groups.indirect->handle(), groups.offset);
        return;
    }
    if (groups.count == 0) return;
    const Dispatch d = folded(groups.count);
    vkCmdDispatch(cmd, d.x, d.y, d.z);
}

Dispatch folded(std::uint64_t groups) {
    const std::uint32_t x = std::uint32_t(std::min<std::uint64_t>(groups, VKISO_MAX_GROUPS_X));
    return {x, groups == 0 ? 1u : std::uint32_t((groups + x - 1) / x), 1, 0};
}

void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
             VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
    auto b = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
}

void compute_barrier(VkCommandBuffer cmd) {
    barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
            VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
}

}  // namespace vkiso::gpu
