#include "pass.hpp"

#include "spirv_patch.hpp"
#include "vulkan.hpp"

#include <algorithm>
#include <atomic>
#include <string>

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

std::uint64_t next_version() {
    static std::atomic<std::uint64_t> version{0};
    return ++version;
}

}  // namespace

Bindings::Entry& Bindings::entry(std::uint32_t binding) {
    if (binding >= entries_.size()) entries_.resize(binding + 1);
    return entries_[binding];
}

void Bindings::set(std::uint32_t binding, const Buffer& buffer) {
    if (buffer.handle()) set(binding, VkDescriptorBufferInfo{buffer.handle(), 0, VK_WHOLE_SIZE});
    else entry(binding) = {};
}

void Bindings::set(std::uint32_t binding, const VkDescriptorBufferInfo& range) {
    entry(binding) = {range, VK_NULL_HANDLE, range.buffer ? next_version() : 0};
}

void Bindings::set(std::uint32_t binding, VkBufferView view) {
    entry(binding) = {{}, view, view ? next_version() : 0};
}

const Bindings::Entry& Bindings::at(std::uint32_t binding) const {
    static const Entry none{};
    return binding < entries_.size() ? entries_[binding] : none;
}

Pass::Pass(Context& context, const PipelineCache& cache, std::span<const std::uint32_t> spirv, std::uint32_t push_bytes,
           std::uint32_t lanes, std::uint32_t sets)
    : context_(&context), cache_(&cache), spirv_(spirv), push_bytes_(push_bytes), lanes_(lanes), bindings_(shader_bindings(spirv)) {
    const VkDevice device = context.device();
    std::vector<VkDescriptorSetLayoutBinding> b;
    std::vector<VkDescriptorPoolSize> sizes;
    for (const ShaderBinding& s : bindings_) {
        if (s.set != 0) throw Error("internal: a pass's shader binds set " + std::to_string(s.set) + "; passes bind set 0 only");
        b.push_back({s.binding, s.type, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
        const auto same = std::find_if(sizes.begin(), sizes.end(), [&](const VkDescriptorPoolSize& p) { return p.type == s.type; });
        if (same == sizes.end()) sizes.push_back({s.type, sets});
        else same->descriptorCount += sets;
    }
    auto lci = vk_struct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    lci.bindingCount = std::uint32_t(b.size());
    lci.pBindings = b.data();
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateDescriptorSetLayout(device, &lci, nullptr, &set_layout));
    set_layout_ = {device, set_layout};

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    auto pci = vk_struct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    pci.setLayoutCount = 1;
    pci.pSetLayouts = &set_layout;
    pci.pushConstantRangeCount = push_bytes ? 1 : 0;
    pci.pPushConstantRanges = &range;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreatePipelineLayout(device, &pci, nullptr, &layout));
    pipeline_layout_ = {device, layout};
    if (bindings_.empty()) return;  // (no set to bind)

    auto dci = vk_struct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    dci.maxSets = sets;
    dci.poolSizeCount = std::uint32_t(sizes.size());
    dci.pPoolSizes = sizes.data();
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateDescriptorPool(device, &dci, nullptr, &pool));
    pool_ = {device, pool};
    std::vector<VkDescriptorSetLayout> layouts(sets, set_layout);
    sets_.resize(sets);
    auto ai = vk_struct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    ai.descriptorPool = pool;
    ai.descriptorSetCount = sets;
    ai.pSetLayouts = layouts.data();
    VKISO_VK_CHECK(vkAllocateDescriptorSets(device, &ai, sets_.data()));
    written_.assign(sets, std::vector<std::uint64_t>(bindings_.size(), 0));
}

void Pass::update(std::uint32_t set, const Bindings& bindings) {
    std::array<VkWriteDescriptorSet, 32> writes{};
    std::uint32_t n = 0;
    std::vector<std::uint64_t>& written = written_.at(set);
    for (std::size_t i = 0; i < bindings_.size(); ++i) {
        const ShaderBinding& s = bindings_[i];
        const Bindings::Entry& e = bindings.at(s.binding);
        if (e.version == written[i]) continue;
        const bool texels = s.type == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER || s.type == VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
        if (e.version == 0 || texels != (e.view != VK_NULL_HANDLE))
            throw Error("internal: a pass reads binding " + std::to_string(s.binding) +
                        (e.version ? ", which holds the wrong kind" : ", which holds nothing"));
        if (n == writes.size()) {
            vkUpdateDescriptorSets(context_->device(), n, writes.data(), 0, nullptr);
            n = 0;
        }
        auto& w = writes[n++] = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
        w.dstSet = sets_[set];
        w.dstBinding = s.binding;
        w.descriptorCount = 1;
        w.descriptorType = s.type;
        if (texels) w.pTexelBufferView = &e.view;
        else w.pBufferInfo = &e.buffer;
        written[i] = e.version;
    }
    if (n) vkUpdateDescriptorSets(context_->device(), n, writes.data(), 0, nullptr);
}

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
    ci.layout = pipeline_layout_.get();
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

std::size_t Passes::pipelines_built() const {
    std::size_t n = 0;
    for (const Pass& p : passes_) n += p.pipelines_built();
    return n;
}

void Pass::record(VkCommandBuffer cmd, const Bindings& bindings, const void* push, Groups groups, SampleRead read,
                  std::uint32_t set) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline(read));
    if (!sets_.empty()) {
        update(set, bindings);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout_.get(), 0, 1, &sets_.at(set), 0, nullptr);
    }
    if (push_bytes_) vkCmdPushConstants(cmd, pipeline_layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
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
