// The renderer: BOUNDS and CAMERA (compute, shaders/render/) write the frame
// block on the device, then one render pass draws the surface with the
// extraction's own indexed indirect command and, optionally, its edges as a
// line list, and the (resolved) picture is copied to a host-visible buffer.
#include "render.hpp"

#include <core/sizes.hpp>
#include <vk/buffer.hpp>
#include <vk/check.hpp>
#include <vk/handle.hpp>
#include <vkiso/render_spirv.hpp>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <array>
#include <cstring>
#include <span>
#include <string>

namespace vkiso::render {

using vk::Buffer;
using vk::vk_struct;

namespace {

using ShaderModule = vk::DeviceHandle<VkShaderModule, vkDestroyShaderModule>;
using RenderPass = vk::DeviceHandle<VkRenderPass, vkDestroyRenderPass>;
using Framebuffer = vk::DeviceHandle<VkFramebuffer, vkDestroyFramebuffer>;
using ImageHandle = vk::DeviceHandle<VkImage, vkDestroyImage>;
using ImageView = vk::DeviceHandle<VkImageView, vkDestroyImageView>;
using Memory = vk::DeviceHandle<VkDeviceMemory, vkFreeMemory>;

// shaders/render/frame.glsl's Frame, in std430: where the wireframe's
// VkDrawIndirectCommand sits, and the block's size.
constexpr VkDeviceSize kFrameLinesOffset = 112, kFrameBytes = 144;
constexpr std::uint32_t kBoundsGroup = 128;     // bounds.comp's local_size_x
constexpr std::uint32_t kMaxBoundsGroups = 4096; // a few loop turns per invocation even for 10^8 vertices
constexpr VkFormat kColourFormat = VK_FORMAT_R8G8B8A8_UNORM;  // colour attachment and copy source on every device

// camera.comp's push constants.
struct CameraPush {
    glm::vec4 eye{0.0f}, target{0.0f};
    float azimuth = 0, elevation = 0, distance = 0, fov_y = 0;
    float aspect = 1, margin = kFrameMargin;
    std::uint32_t flags = 0, pad = 0;
    glm::vec4 up{0.0f}, front{0.0f}, pole_up{0.0f};  // Camera's, unit and front, pole_up perpendicular to up
};
static_assert(sizeof(CameraPush) == 112);
constexpr std::uint32_t kEyeGiven = 1, kTargetGiven = 2, kDistanceGiven = 4;

ShaderModule make_module(VkDevice device, std::span<const std::uint32_t> code) {
    auto ci = vk_struct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    ci.codeSize = code.size_bytes();
    ci.pCode = code.data();
    VkShaderModule m = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateShaderModule(device, &ci, nullptr, &m));
    return {device, m};
}

vk::Pipeline make_compute(VkDevice device, VkPipelineLayout layout, std::span<const std::uint32_t> code) {
    const ShaderModule module = make_module(device, code);
    auto ci = vk_struct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
    ci.stage = vk_struct<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module.get();
    ci.stage.pName = "main";
    ci.layout = layout;
    VkPipeline p = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &ci, nullptr, &p));
    return {device, p};
}

VkSampleCountFlagBits pick_samples(const VkPhysicalDeviceLimits& l, std::uint32_t wanted) {
    const VkSampleCountFlags offered = l.framebufferColorSampleCounts & l.framebufferDepthSampleCounts;
    for (std::uint32_t s = std::min<std::uint32_t>(wanted, 64); s > 1; s /= 2)
        if (std::has_single_bit(s) && (offered & s)) return VkSampleCountFlagBits(s);
    return VK_SAMPLE_COUNT_1_BIT;
}

std::string mib(std::uint64_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

std::string size_text(std::uint32_t width, std::uint32_t height) {
    return std::to_string(width) + "x" + std::to_string(height);
}

// What the device ran out of, said as the picture that needed it.
[[noreturn]] void gave_out(const gpu::Context& context, std::uint32_t width, std::uint32_t height, std::uint64_t bytes,
                           VkResult r) {
    throw gpu::OutOfDeviceMemory("render: a " + size_text(width, height) + " image needs " + mib(bytes) + "; device '" +
                                 context.info().name + "' gave out (" + vk::result_name(r) + ")");
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// `v` less its part along the unit `up`, made unit; zero when v is (nearly) along up.
glm::vec3 across(glm::vec3 v, glm::vec3 up) {
    v -= glm::dot(v, up) * up;
    const float length = glm::length(v);
    return length > 1e-6f ? v / length : glm::vec3(0.0f);
}

std::string point_text(const glm::vec3& v) {
    return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z);
}

// A picture's device memory checked against the device before any of it is
// made: each image within one allocation, all of them within the largest
// device-local heap, and its copy on the host within the host's memory.
void check_picture_memory(const gpu::Context& context, std::uint32_t width, std::uint32_t height,
                          VkSampleCountFlagBits samples, std::uint32_t depth_bytes) {
    const std::uint64_t pixels = std::uint64_t(width) * height, s = std::uint64_t(samples);
    const std::uint64_t colour = pixels * 4 * s, depth = pixels * depth_bytes * s;
    const std::uint64_t single = s > 1 ? pixels * 4 : 0, readback = pixels * 4;
    const std::uint64_t largest = std::max({colour, depth, readback});
    const gpu::DeviceInfo& info = context.info();
    const std::string what = "render: a " + size_text(width, height) + " picture with " + std::to_string(s) +
                             (s == 1 ? " sample" : " samples");
    if (info.max_memory_allocation_size && largest > info.max_memory_allocation_size)
        throw Error(what + " needs " + mib(largest) + " in one image, more than the " +
                    mib(info.max_memory_allocation_size) + " one allocation may take on '" + info.name +
                    "' (fewer samples or a smaller size)");
    const std::uint64_t total = colour + depth + single + readback;
    if (info.device_local_heap_bytes && total > info.device_local_heap_bytes)
        throw Error(what + " needs " + mib(total) + " of device memory, more than the " +
                    mib(info.device_local_heap_bytes) + " of '" + info.name + "' (fewer samples or a smaller size)");
    require_memory(std::size_t(pixels * 3), "render", "the " + size_text(width, height) + " picture on the host");
}

// An image with its own device-local memory and a view of it.
struct Attachment {
    ImageHandle image;
    Memory memory;
    ImageView view;
};

Attachment make_attachment(gpu::Context& context, VkFormat format, VkImageUsageFlags usage, VkSampleCountFlagBits samples,
                           VkImageAspectFlags aspect, std::uint32_t width, std::uint32_t height) {
    const VkDevice device = context.device();
    Attachment a;
    auto ci = vk_struct<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = format;
    ci.extent = {width, height, 1};
    ci.mipLevels = 1;
    ci.arrayLayers = 1;
    ci.samples = samples;
    ci.tiling = VK_IMAGE_TILING_OPTIMAL;
    ci.usage = usage;
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    auto out_of_memory = [](VkResult r) { return r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY; };
    // Before the requirements are known, what the format and samples take.
    const std::uint64_t estimate = std::uint64_t(width) * height * samples * 4;
    VkImage image = VK_NULL_HANDLE;
    VkResult r = vkCreateImage(device, &ci, nullptr, &image);
    if (out_of_memory(r)) gave_out(context, width, height, estimate, r);
    VKISO_VK_CHECK(r);
    a.image = {device, image};
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device, image, &req);
    auto ai = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = context.memory_type(req.memoryTypeBits, gpu::MemoryUse::working).type;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    r = vkAllocateMemory(device, &ai, nullptr, &memory);
    if (out_of_memory(r)) gave_out(context, width, height, req.size, r);
    VKISO_VK_CHECK(r);
    a.memory = {device, memory};
    r = vkBindImageMemory(device, image, memory, 0);
    if (out_of_memory(r)) gave_out(context, width, height, req.size, r);
    VKISO_VK_CHECK(r);
    auto vci = vk_struct<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
    vci.image = image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = format;
    vci.subresourceRange = {aspect, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateImageView(device, &vci, nullptr, &view));
    a.view = {device, view};
    return a;
}

void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                    VkAccessFlags dst_access) {
    auto b = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &b, 0, nullptr, 0, nullptr);
}

}  // namespace

void check_camera(const Camera& c) {
    if (!(c.fov_y_deg >= kMinFovDeg && c.fov_y_deg <= kMaxFovDeg))
        throw Error("render: the field of view " + std::to_string(c.fov_y_deg) + " must lie between " +
                    std::to_string(kMinFovDeg) + " and " + std::to_string(kMaxFovDeg) + " degrees");
    if (!std::isfinite(c.azimuth_deg) || !std::isfinite(c.elevation_deg))
        throw Error("render: the azimuth and elevation must be finite (" + std::to_string(c.azimuth_deg) + ", " +
                    std::to_string(c.elevation_deg) + ")");
    if (c.distance && !(*c.distance > 0.0f && std::isfinite(*c.distance)))
        throw Error("render: the camera distance " + std::to_string(*c.distance) + " must be positive and finite");
    if (c.eye && !finite(*c.eye)) throw Error("render: the eye " + point_text(*c.eye) + " must be finite");
    if (c.target && !finite(*c.target)) throw Error("render: the target " + point_text(*c.target) + " must be finite");
    if (c.eye && c.target && *c.eye == *c.target)
        throw Error("render: the eye and the target are the same point (" + point_text(*c.eye) +
                    "), so there is no direction to look in");
    if (!finite(c.up) || !finite(c.front) || !finite(c.pole_up) || glm::length(c.up) == 0.0f ||
        !std::isfinite(glm::length(c.up)))
        throw Error("render: the camera's up " + point_text(c.up) + ", front " + point_text(c.front) + " and pole up " +
                    point_text(c.pole_up) + " must be finite and up not zero");
    const glm::vec3 up = glm::normalize(c.up);
    if (across(c.front / std::max(glm::length(c.front), 1e-30f), up) == glm::vec3(0.0f) ||
        across(c.pole_up / std::max(glm::length(c.pole_up), 1e-30f), up) == glm::vec3(0.0f))
        throw Error("render: the camera's front " + point_text(c.front) + " and pole up " + point_text(c.pole_up) +
                    " must not be zero or parallel to its up " + point_text(c.up));
}

struct Renderer::Impl {
    VkDevice device = VK_NULL_HANDLE;
    vk::DescriptorSetLayout set_layout;
    vk::PipelineLayout compute_layout, draw_layout;
    vk::Pipeline bounds, camera;
    VkFormat depth_format = VK_FORMAT_D16_UNORM;
    // The render pass and the graphics pipelines depend on the sample count:
    // built for the first one asked and again when it changes.
    VkSampleCountFlagBits samples = VkSampleCountFlagBits(0);
    RenderPass pass;
    vk::Pipeline fill, lines;

    void build_graphics(VkSampleCountFlagBits s);
};

Renderer::Renderer(gpu::Context& context) : context_(context), impl_(std::make_unique<Impl>()) {
    std::uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(context.physical_device(), &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(context.physical_device(), &n, families.data());
    if (context.queue_family() >= n || !(families[context.queue_family()].queueFlags & VK_QUEUE_GRAPHICS_BIT))
        throw Error("render: queue family " + std::to_string(context.queue_family()) + " of '" + context.info().name +
                    "' has no graphics (make the Context with ContextOptions::graphics)");
    Impl& m = *impl_;
    m.device = context.device();

    // D32 where it can be a depth attachment, else D16 (which always can).
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(context.physical_device(), VK_FORMAT_D32_SFLOAT, &fp);
    if (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) m.depth_format = VK_FORMAT_D32_SFLOAT;

    // One set for every stage; each binding names only the stages that read
    // it, so no stage uses more than the 4 storage buffers Vulkan guarantees.
    const std::array<VkShaderStageFlags, 5> stages = {
        VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_VERTEX_BIT,  // 0 vertices
        VK_SHADER_STAGE_VERTEX_BIT,                                // 1 indices (wireframe)
        VK_SHADER_STAGE_COMPUTE_BIT,                               // 2 the extraction's draw command
        VK_SHADER_STAGE_COMPUTE_BIT,                               // 3 its status
        VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_VERTEX_BIT,  // 4 the frame block
    };
    std::array<VkDescriptorSetLayoutBinding, 5> bindings{};
    for (std::uint32_t b = 0; b < bindings.size(); ++b)
        bindings[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stages[b], nullptr};
    auto sci = vk_struct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    sci.bindingCount = std::uint32_t(bindings.size());
    sci.pBindings = bindings.data();
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateDescriptorSetLayout(m.device, &sci, nullptr, &set_layout));
    m.set_layout = {m.device, set_layout};

    auto make_layout = [&](VkShaderStageFlags stage, std::uint32_t bytes) {
        const VkPushConstantRange range{stage, 0, bytes};
        auto lci = vk_struct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
        lci.setLayoutCount = 1;
        lci.pSetLayouts = &set_layout;
        lci.pushConstantRangeCount = 1;
        lci.pPushConstantRanges = &range;
        VkPipelineLayout layout = VK_NULL_HANDLE;
        VKISO_VK_CHECK(vkCreatePipelineLayout(m.device, &lci, nullptr, &layout));
        return vk::PipelineLayout(m.device, layout);
    };
    m.compute_layout = make_layout(VK_SHADER_STAGE_COMPUTE_BIT, sizeof(CameraPush));
    m.draw_layout = make_layout(VK_SHADER_STAGE_FRAGMENT_BIT, sizeof(glm::vec4));
    m.bounds = make_compute(m.device, m.compute_layout.get(), gpu::spirv::render_bounds_comp);
    m.camera = make_compute(m.device, m.compute_layout.get(), gpu::spirv::render_camera_comp);
}

Renderer::~Renderer() = default;

void Renderer::Impl::build_graphics(VkSampleCountFlagBits s) {
    if (s == samples) return;
    fill.reset();
    lines.reset();
    pass.reset();
    samples = s;
    const bool resolve = s != VK_SAMPLE_COUNT_1_BIT;

    // Colour (multisampled, resolved into a single-sample image when
    // multisampling), depth; the picture ends ready to be copied out.
    std::vector<VkAttachmentDescription> attachments;
    VkAttachmentDescription colour{};
    colour.format = kColourFormat;
    colour.samples = s;
    colour.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    colour.storeOp = resolve ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
    colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    colour.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    colour.finalLayout = resolve ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    attachments.push_back(colour);
    VkAttachmentDescription depth = colour;
    depth.format = depth_format;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    attachments.push_back(depth);
    if (resolve) {
        VkAttachmentDescription single = colour;
        single.samples = VK_SAMPLE_COUNT_1_BIT;
        single.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        single.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        single.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        attachments.push_back(single);
    }
    const VkAttachmentReference colour_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    const VkAttachmentReference resolve_ref{2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &colour_ref;
    subpass.pResolveAttachments = resolve ? &resolve_ref : nullptr;
    subpass.pDepthStencilAttachment = &depth_ref;
    // The picture's writes (and the resolve's) before the copy that reads it.
    VkSubpassDependency out{};
    out.srcSubpass = 0;
    out.dstSubpass = VK_SUBPASS_EXTERNAL;
    out.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    out.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    out.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    out.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    auto rci = vk_struct<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
    rci.attachmentCount = std::uint32_t(attachments.size());
    rci.pAttachments = attachments.data();
    rci.subpassCount = 1;
    rci.pSubpasses = &subpass;
    rci.dependencyCount = 1;
    rci.pDependencies = &out;
    VkRenderPass rp = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateRenderPass(device, &rci, nullptr, &rp));
    pass = {device, rp};

    auto make = [&](std::span<const std::uint32_t> vert, std::span<const std::uint32_t> frag, bool is_lines) {
        const ShaderModule vm = make_module(device, vert), fm = make_module(device, frag);
        std::array<VkPipelineShaderStageCreateInfo, 2> st{};
        for (auto& x : st) x = vk_struct<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
        st[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
        st[0].module = vm.get();
        st[0].pName = "main";
        st[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
        st[1].module = fm.get();
        st[1].pName = "main";
        // The extraction's vertices as they are: 24 bytes, position then normal.
        const VkVertexInputBindingDescription binding{0, 24, VK_VERTEX_INPUT_RATE_VERTEX};
        const std::array<VkVertexInputAttributeDescription, 2> attrs = {
            VkVertexInputAttributeDescription{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
            VkVertexInputAttributeDescription{1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
        auto vi = vk_struct<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
        if (!is_lines) {  // the wireframe reads its vertices as storage
            vi.vertexBindingDescriptionCount = 1;
            vi.pVertexBindingDescriptions = &binding;
            vi.vertexAttributeDescriptionCount = std::uint32_t(attrs.size());
            vi.pVertexAttributeDescriptions = attrs.data();
        }
        auto ia = vk_struct<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
        ia.topology = is_lines ? VK_PRIMITIVE_TOPOLOGY_LINE_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
        auto vp = vk_struct<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
        vp.viewportCount = 1;
        vp.scissorCount = 1;
        auto rs = vk_struct<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
        rs.polygonMode = VK_POLYGON_MODE_FILL;
        rs.cullMode = VK_CULL_MODE_NONE;  // two-sided: cut meshes and the sombrero show both sides
        rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
        rs.lineWidth = 1.0f;  // wider lines would need the wideLines feature
        // The surface a little behind its own edges, so the wireframe on top
        // is not half hidden by depth fighting.
        rs.depthBiasEnable = is_lines ? VK_FALSE : VK_TRUE;
        rs.depthBiasConstantFactor = 1.0f;
        rs.depthBiasSlopeFactor = 1.0f;
        auto ms = vk_struct<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
        ms.rasterizationSamples = s;
        auto ds = vk_struct<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
        ds.depthTestEnable = VK_TRUE;
        ds.depthWriteEnable = VK_TRUE;
        ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
        VkPipelineColorBlendAttachmentState blend{};
        blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                               VK_COLOR_COMPONENT_A_BIT;
        auto cb = vk_struct<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
        cb.attachmentCount = 1;
        cb.pAttachments = &blend;
        const std::array<VkDynamicState, 2> dyn = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
        auto dy = vk_struct<VkPipelineDynamicStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
        dy.dynamicStateCount = std::uint32_t(dyn.size());
        dy.pDynamicStates = dyn.data();
        auto gci = vk_struct<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
        gci.stageCount = std::uint32_t(st.size());
        gci.pStages = st.data();
        gci.pVertexInputState = &vi;
        gci.pInputAssemblyState = &ia;
        gci.pViewportState = &vp;
        gci.pRasterizationState = &rs;
        gci.pMultisampleState = &ms;
        gci.pDepthStencilState = &ds;
        gci.pColorBlendState = &cb;
        gci.pDynamicState = &dy;
        gci.layout = draw_layout.get();
        gci.renderPass = pass.get();
        VkPipeline p = VK_NULL_HANDLE;
        VKISO_VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gci, nullptr, &p));
        return vk::Pipeline(device, p);
    };
    fill = make(gpu::spirv::render_fill_vert, gpu::spirv::render_fill_frag, false);
    lines = make(gpu::spirv::render_line_vert, gpu::spirv::render_line_frag, true);
}

Image Renderer::draw(const gpu::DrawTarget& target, const RenderOptions& o,
                     const std::function<void(VkCommandBuffer)>& before, std::span<const SurfacePart> parts) {
    const VkPhysicalDeviceLimits& limits = context_.limits();
    const std::uint32_t max_w = std::min(limits.maxFramebufferWidth, limits.maxImageDimension2D),
                        max_h = std::min(limits.maxFramebufferHeight, limits.maxImageDimension2D);
    if (o.width == 0 || o.height == 0 || o.width > max_w || o.height > max_h)
        throw Error("render: size " + size_text(o.width, o.height) + " is not between 1x1 and the device's " +
                    size_text(max_w, max_h));
    check_camera(o.camera);
    for (const SurfacePart& part : parts)
        if (std::uint64_t(part.first_index) + part.index_count > target.indices.size / 4)
            throw Error("render: a part's indices " + std::to_string(part.first_index) + " to " +
                        std::to_string(std::uint64_t(part.first_index) + part.index_count) + " run past the " +
                        std::to_string(target.indices.size / 4) + " the target holds");
    Impl& m = *impl_;
    const VkSampleCountFlagBits samples = pick_samples(limits, o.samples);
    check_picture_memory(context_, o.width, o.height, samples, m.depth_format == VK_FORMAT_D32_SFLOAT ? 4 : 2);
    m.build_graphics(samples);
    const bool resolve = samples != VK_SAMPLE_COUNT_1_BIT;
    const VkDevice device = m.device;

    // Per picture: attachments, the frame block, the readback, a descriptor set.
    const Attachment colour = make_attachment(
        context_, kColourFormat,
        VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (resolve ? VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT : VK_IMAGE_USAGE_TRANSFER_SRC_BIT),
        samples, VK_IMAGE_ASPECT_COLOR_BIT, o.width, o.height);
    const Attachment depth = make_attachment(context_, m.depth_format,
                                             VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT,
                                             samples, VK_IMAGE_ASPECT_DEPTH_BIT, o.width, o.height);
    Attachment single;
    if (resolve)
        single = make_attachment(context_, kColourFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                 VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT, o.width, o.height);
    const VkImage picture = resolve ? single.image.get() : colour.image.get();
    std::vector<VkImageView> views = {colour.view.get(), depth.view.get()};
    if (resolve) views.push_back(single.view.get());
    auto fci = vk_struct<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
    fci.renderPass = m.pass.get();
    fci.attachmentCount = std::uint32_t(views.size());
    fci.pAttachments = views.data();
    fci.width = o.width;
    fci.height = o.height;
    fci.layers = 1;
    VkFramebuffer fb = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateFramebuffer(device, &fci, nullptr, &fb));
    const Framebuffer framebuffer(device, fb);

    const Buffer frame(context_, kFrameBytes,
                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
    const VkDeviceSize row_bytes = VkDeviceSize(o.width) * 4;
    const Buffer readback = [&] {
        try {
            return Buffer(context_, row_bytes * o.height, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryUse::readback);
        } catch (const gpu::OutOfDeviceMemory&) {
            gave_out(context_, o.width, o.height, row_bytes * o.height, VK_ERROR_OUT_OF_DEVICE_MEMORY);
        }
    }();

    const VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 5};
    auto pci = vk_struct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    pci.maxSets = 1;
    pci.poolSizeCount = 1;
    pci.pPoolSizes = &pool_size;
    VkDescriptorPool dp = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateDescriptorPool(device, &pci, nullptr, &dp));
    const vk::DescriptorPool pool(device, dp);
    auto sai = vk_struct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    sai.descriptorPool = dp;
    sai.descriptorSetCount = 1;
    const VkDescriptorSetLayout set_layout = m.set_layout.get();
    sai.pSetLayouts = &set_layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkAllocateDescriptorSets(device, &sai, &set));
    const std::array<VkDescriptorBufferInfo, 5> infos = {
        VkDescriptorBufferInfo{target.vertices.buffer, target.vertices.offset, target.vertices.size},
        VkDescriptorBufferInfo{target.indices.buffer, target.indices.offset, target.indices.size},
        VkDescriptorBufferInfo{target.draw.buffer, target.draw.offset, target.draw.size},
        VkDescriptorBufferInfo{target.status.buffer, target.status.offset, target.status.size},
        VkDescriptorBufferInfo{frame.handle(), 0, kFrameBytes}};
    std::array<VkWriteDescriptorSet, 5> writes{};
    for (std::uint32_t b = 0; b < writes.size(); ++b) {
        writes[b] = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
        writes[b].dstSet = set;
        writes[b].dstBinding = b;
        writes[b].descriptorCount = 1;
        writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[b].pBufferInfo = &infos[b];
    }
    vkUpdateDescriptorSets(device, std::uint32_t(writes.size()), writes.data(), 0, nullptr);

    CameraPush cam;
    const Camera& c = o.camera;
    if (c.eye) cam.eye = glm::vec4(*c.eye, 1.0f), cam.flags |= kEyeGiven;
    if (c.target) cam.target = glm::vec4(*c.target, 1.0f), cam.flags |= kTargetGiven;
    if (c.distance) cam.distance = *c.distance, cam.flags |= kDistanceGiven;
    cam.azimuth = glm::radians(c.azimuth_deg);
    cam.elevation = glm::radians(c.elevation_deg);
    cam.fov_y = glm::radians(c.fov_y_deg);
    cam.aspect = float(o.width) / float(o.height);
    const glm::vec3 up = glm::normalize(c.up);
    cam.up = glm::vec4(up, 0.0f);
    cam.front = glm::vec4(across(c.front / glm::length(c.front), up), 0.0f);
    cam.pole_up = glm::vec4(across(c.pole_up / glm::length(c.pole_up), up), 0.0f);
    const std::uint64_t capacity = target.vertices.size / 24;
    const std::uint32_t bounds_push = std::uint32_t(std::min<std::uint64_t>(capacity, 0xffffffffu));
    const std::uint32_t bounds_groups =
        std::uint32_t(std::clamp<std::uint64_t>((capacity + kBoundsGroup - 1) / kBoundsGroup, 1, kMaxBoundsGroups));

    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        if (before) before(cmd);
        // The extraction's (or the host's upload's) writes, before BOUNDS and
        // CAMERA read them and the draws fetch them.
        memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT |
                           VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT,
                       VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_INDEX_READ_BIT |
                           VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT);
        // An empty box: lo all ones, hi all zeros (as ordered uints).
        vkCmdFillBuffer(cmd, frame.handle(), 0, 12, 0xffffffffu);
        vkCmdFillBuffer(cmd, frame.handle(), 12, 12, 0u);
        memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m.compute_layout.get(), 0, 1, &set, 0, nullptr);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m.bounds.get());
        vkCmdPushConstants(cmd, m.compute_layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof bounds_push, &bounds_push);
        vkCmdDispatch(cmd, bounds_groups, 1, 1);
        memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m.camera.get());
        vkCmdPushConstants(cmd, m.compute_layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof cam, &cam);
        vkCmdDispatch(cmd, 1, 1, 1);
        memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                       VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                       VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);

        std::array<VkClearValue, 3> clears{};
        clears[0].color = {{o.background.r, o.background.g, o.background.b, 1.0f}};
        clears[1].depthStencil = {1.0f, 0};
        clears[2] = clears[0];
        auto rbi = vk_struct<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
        rbi.renderPass = m.pass.get();
        rbi.framebuffer = framebuffer.get();
        rbi.renderArea = {{0, 0}, {o.width, o.height}};
        rbi.clearValueCount = resolve ? 3 : 2;
        rbi.pClearValues = clears.data();
        vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
        const VkViewport viewport{0.0f, 0.0f, float(o.width), float(o.height), 0.0f, 1.0f};
        const VkRect2D scissor{{0, 0}, {o.width, o.height}};
        vkCmdSetViewport(cmd, 0, 1, &viewport);
        vkCmdSetScissor(cmd, 0, 1, &scissor);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m.draw_layout.get(), 0, 1, &set, 0, nullptr);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m.fill.get());
        const glm::vec4 surface(o.surface, 1.0f), line_colour(o.lines, 1.0f);
        vkCmdPushConstants(cmd, m.draw_layout.get(), VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof surface, &surface);
        vkCmdBindVertexBuffers(cmd, 0, 1, &target.vertices.buffer, &target.vertices.offset);
        vkCmdBindIndexBuffer(cmd, target.indices.buffer, target.indices.offset, VK_INDEX_TYPE_UINT32);
        if (parts.empty()) {
            // The extraction's own command: indexCount 3 * triangles, 0 on overflow.
            vkCmdDrawIndexedIndirect(cmd, target.draw.buffer, target.draw.offset, 1, sizeof(VkDrawIndexedIndirectCommand));
        } else {
            for (const SurfacePart& part : parts) {
                const glm::vec4 colour(part.colour, 1.0f);
                vkCmdPushConstants(cmd, m.draw_layout.get(), VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof colour, &colour);
                if (part.index_count) vkCmdDrawIndexed(cmd, part.index_count, 1, part.first_index, 0, 0);
            }
        }
        if (o.wireframe) {
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m.lines.get());
            vkCmdPushConstants(cmd, m.draw_layout.get(), VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof line_colour, &line_colour);
            vkCmdDrawIndirect(cmd, frame.handle(), kFrameLinesOffset, 1, sizeof(VkDrawIndirectCommand));
        }
        vkCmdEndRenderPass(cmd);

        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {o.width, o.height, 1};
        vkCmdCopyImageToBuffer(cmd, picture, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &region);
        memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                       VK_ACCESS_HOST_READ_BIT);
    });
    readback.invalidate();

    Image image;
    image.width = o.width;
    image.height = o.height;
    image.rgb.resize(std::size_t(o.width) * o.height * 3);
    const auto* rgba = readback.as<const std::uint8_t>();
    for (std::size_t p = 0; p < std::size_t(o.width) * o.height; ++p)
        std::memcpy(&image.rgb[3 * p], rgba + 4 * p, 3);
    return image;
}

std::size_t covered_pixels(const Image& image, glm::vec3 background) {
    std::array<std::uint8_t, 3> bg{};
    for (int c = 0; c < 3; ++c) bg[c] = std::uint8_t(std::lround(std::clamp(background[c], 0.0f, 1.0f) * 255.0f));
    std::size_t n = 0;
    for (std::size_t p = 0; p + 2 < image.rgb.size(); p += 3)
        n += image.rgb[p] != bg[0] || image.rgb[p + 1] != bg[1] || image.rgb[p + 2] != bg[2];
    return n;
}

}  // namespace vkiso::render
