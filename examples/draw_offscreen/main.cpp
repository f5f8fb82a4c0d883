// An application that owns its Vulkan device: it makes an instance, a device
// with one graphics-and-compute queue and an offscreen image; hands the
// device to vkiso; has vkiso record the extraction of a sphere into its own
// command buffer; draws vkiso's buffers with vkCmdDrawIndexedIndirect (the
// triangle count never comes to the host); and reads back only the picture,
// which it writes as a PNG.
//
//   draw_offscreen [OUT.png]      (default: draw_offscreen.png)
#include <vkiso/gpu.hpp>

#include <draw_frag.h>
#include <draw_vert.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr std::uint32_t kWidth = 512, kHeight = 384;
constexpr VkFormat kColour = VK_FORMAT_R8G8B8A8_UNORM, kDepth = VK_FORMAT_D16_UNORM;  // both always renderable

void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS) throw std::runtime_error(std::string(what) + " failed (VkResult " + std::to_string(r) + ")");
}

template <class T>
T vk(VkStructureType type) {
    T v{};
    v.sType = type;
    return v;
}

// The application's device: the first that has a queue family with graphics
// and compute, a real GPU before a CPU driver (lavapipe).
struct Device {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    std::uint32_t family = 0;
    VkQueue queue = VK_NULL_HANDLE;
    VkPhysicalDeviceMemoryProperties memory{};

    Device() {
        auto app = vk<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
        app.pApplicationName = "draw_offscreen";
        app.apiVersion = VK_API_VERSION_1_2;
        auto ici = vk<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
        ici.pApplicationInfo = &app;
        check(vkCreateInstance(&ici, nullptr, &instance), "vkCreateInstance");
        std::uint32_t n = 0;
        check(vkEnumeratePhysicalDevices(instance, &n, nullptr), "vkEnumeratePhysicalDevices");
        std::vector<VkPhysicalDevice> pds(n);
        check(vkEnumeratePhysicalDevices(instance, &n, pds.data()), "vkEnumeratePhysicalDevices");
        for (int want_cpu = 0; want_cpu < 2 && !physical; ++want_cpu)
            for (VkPhysicalDevice pd : pds) {
                VkPhysicalDeviceProperties p;
                vkGetPhysicalDeviceProperties(pd, &p);
                if ((p.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) != bool(want_cpu) || p.apiVersion < VK_API_VERSION_1_2) continue;
                std::uint32_t nq = 0;
                vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, nullptr);
                std::vector<VkQueueFamilyProperties> qs(nq);
                vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, qs.data());
                for (std::uint32_t q = 0; q < nq && !physical; ++q)
                    if ((qs[q].queueFlags & VK_QUEUE_GRAPHICS_BIT) && (qs[q].queueFlags & VK_QUEUE_COMPUTE_BIT))
                        physical = pd, family = q;
                if (physical) break;
            }
        if (!physical) throw std::runtime_error("no Vulkan 1.2 device with a graphics and compute queue");
        vkGetPhysicalDeviceMemoryProperties(physical, &memory);
        const float priority = 1.0f;
        auto qci = vk<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
        qci.queueFamilyIndex = family;
        qci.queueCount = 1;
        qci.pQueuePriorities = &priority;
        auto dci = vk<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
        dci.queueCreateInfoCount = 1;
        dci.pQueueCreateInfos = &qci;
        check(vkCreateDevice(physical, &dci, nullptr, &device), "vkCreateDevice");
        vkGetDeviceQueue(device, family, 0, &queue);
    }
    ~Device() {
        if (device) vkDestroyDevice(device, nullptr);
        vkDestroyInstance(instance, nullptr);
    }

    std::uint32_t memory_type(std::uint32_t allowed, VkMemoryPropertyFlags want) const {
        for (std::uint32_t t = 0; t < memory.memoryTypeCount; ++t)
            if ((allowed >> t & 1) && (memory.memoryTypes[t].propertyFlags & want) == want) return t;
        throw std::runtime_error("no memory type with the properties asked for");
    }
    VkDeviceMemory allocate(VkMemoryRequirements req, VkMemoryPropertyFlags want) const {
        auto ai = vk<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
        ai.allocationSize = req.size;
        ai.memoryTypeIndex = memory_type(req.memoryTypeBits, want);
        VkDeviceMemory m = VK_NULL_HANDLE;
        check(vkAllocateMemory(device, &ai, nullptr, &m), "vkAllocateMemory");
        return m;
    }
};

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
};

Image make_image(const Device& d, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect) {
    Image im;
    auto ci = vk<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = format;
    ci.extent = {kWidth, kHeight, 1};
    ci.mipLevels = ci.arrayLayers = 1;
    ci.samples = VK_SAMPLE_COUNT_1_BIT;
    ci.tiling = VK_IMAGE_TILING_OPTIMAL;
    ci.usage = usage;
    check(vkCreateImage(d.device, &ci, nullptr, &im.image), "vkCreateImage");
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(d.device, im.image, &req);
    im.memory = d.allocate(req, 0);
    check(vkBindImageMemory(d.device, im.image, im.memory, 0), "vkBindImageMemory");
    auto vci = vk<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
    vci.image = im.image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = format;
    vci.subresourceRange = {aspect, 0, 1, 0, 1};
    check(vkCreateImageView(d.device, &vci, nullptr, &im.view), "vkCreateImageView");
    return im;
}

void destroy(const Device& d, const Image& im) {
    vkDestroyImageView(d.device, im.view, nullptr);
    vkDestroyImage(d.device, im.image, nullptr);
    vkFreeMemory(d.device, im.memory, nullptr);
}

VkShaderModule module(VkDevice device, const std::uint32_t* code, std::size_t bytes) {
    auto ci = vk<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    ci.codeSize = bytes;
    ci.pCode = code;
    VkShaderModule m = VK_NULL_HANDLE;
    check(vkCreateShaderModule(device, &ci, nullptr, &m), "vkCreateShaderModule");
    return m;
}

VkPipeline make_pipeline(VkDevice device, VkRenderPass pass, VkPipelineLayout layout) {
    const VkShaderModule vs = module(device, draw_vert, sizeof draw_vert), fs = module(device, draw_frag, sizeof draw_frag);
    VkPipelineShaderStageCreateInfo stages[2] = {vk<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO),
                                                 vk<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO)};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vs;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = fs;
    stages[1].pName = "main";
    // vkiso's vertex layout (gpu.hpp, DrawTarget): 24 bytes, position then normal.
    const VkVertexInputBindingDescription binding{0, 24, VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attrs[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
    auto vi = vk<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &binding;
    vi.vertexAttributeDescriptionCount = 2;
    vi.pVertexAttributeDescriptions = attrs;
    auto ia = vk<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    const VkViewport viewport{0, 0, float(kWidth), float(kHeight), 0, 1};
    const VkRect2D scissor{{0, 0}, {kWidth, kHeight}};
    auto vp = vk<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
    vp.viewportCount = vp.scissorCount = 1;
    vp.pViewports = &viewport;
    vp.pScissors = &scissor;
    auto rs = vk<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.lineWidth = 1.0f;
    auto ms = vk<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    auto ds = vk<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
    ds.depthTestEnable = ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask = 0xf;
    auto cb = vk<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
    cb.attachmentCount = 1;
    cb.pAttachments = &blend;
    auto gci = vk<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
    gci.stageCount = 2;
    gci.pStages = stages;
    gci.pVertexInputState = &vi;
    gci.pInputAssemblyState = &ia;
    gci.pViewportState = &vp;
    gci.pRasterizationState = &rs;
    gci.pMultisampleState = &ms;
    gci.pDepthStencilState = &ds;
    gci.pColorBlendState = &cb;
    gci.layout = layout;
    gci.renderPass = pass;
    VkPipeline pipeline = VK_NULL_HANDLE;
    check(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gci, nullptr, &pipeline), "vkCreateGraphicsPipelines");
    vkDestroyShaderModule(device, vs, nullptr);
    vkDestroyShaderModule(device, fs, nullptr);
    return pipeline;
}

VkRenderPass make_render_pass(VkDevice device) {
    VkAttachmentDescription att[2] = {};
    att[0].format = kColour;
    att[0].samples = VK_SAMPLE_COUNT_1_BIT;
    att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;  // ready for the copy out
    att[1] = att[0];
    att[1].format = kDepth;
    att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    const VkAttachmentReference colour{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    const VkAttachmentReference depth{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &colour;
    sub.pDepthStencilAttachment = &depth;
    // The picture's writes before the copy that reads it.
    VkSubpassDependency out{};
    out.srcSubpass = 0;
    out.dstSubpass = VK_SUBPASS_EXTERNAL;
    out.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    out.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    out.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    out.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    auto ci = vk<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
    ci.attachmentCount = 2;
    ci.pAttachments = att;
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = 1;
    ci.pDependencies = &out;
    VkRenderPass pass = VK_NULL_HANDLE;
    check(vkCreateRenderPass(device, &ci, nullptr, &pass), "vkCreateRenderPass");
    return pass;
}

// 8-bit RGB, unfiltered rows (so a checker can read it with zlib alone).
void write_png(const char* path, const std::vector<std::uint8_t>& rgb) {
    FILE* f = std::fopen(path, "wb");
    if (!f) throw std::runtime_error(std::string(path) + ": cannot open for writing");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
        throw std::runtime_error(std::string(path) + ": libpng failed to write it");
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, kWidth, kHeight, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_write_info(png, info);
    for (std::uint32_t y = 0; y < kHeight; ++y) png_write_row(png, rgb.data() + std::size_t(y) * kWidth * 3);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fclose(f) != 0) throw std::runtime_error(std::string(path) + ": writing failed");
}

}  // namespace

int main(int argc, char** argv) {
    const char* out_path = argc > 1 ? argv[1] : "draw_offscreen.png";
    try {
        Device d;

        // vkiso on the application's device; the sphere, radius 12, centred
        // on the origin of a 48^3 grid, uploaded once.
        vkiso::gpu::Context context(vkiso::gpu::AdoptedDevice{d.instance, d.physical, d.device, d.family, d.queue});
        std::printf("device %s\n", context.info().name.c_str());
        vkiso::Volume volume;
        volume.nx = volume.ny = volume.nz = 48;
        volume.origin = glm::vec3(-23.5f);
        volume.samples.resize(volume.size());
        for (std::size_t k = 0; k < volume.nz; ++k)
            for (std::size_t j = 0; j < volume.ny; ++j)
                for (std::size_t i = 0; i < volume.nx; ++i) {
                    const glm::vec3 p = volume.origin + glm::vec3(i, j, k);
                    volume.samples[volume.index(i, j, k)] = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z) - 12.0f;
                }
        vkiso::gpu::Extractor extractor(context);
        const vkiso::gpu::ResidentVolume resident = extractor.upload(volume);
        // Room enough for this sphere; more would be reported in the status word.
        const vkiso::gpu::DrawBuffers buffers = extractor.allocate(
            1 << 16, 1 << 17, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
        const vkiso::gpu::DrawTarget& target = buffers.target();

        // The offscreen picture, its depth, and a host-visible buffer to read it into.
        const Image colour = make_image(d, kColour, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                        VK_IMAGE_ASPECT_COLOR_BIT);
        const Image depth = make_image(d, kDepth, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
        auto bci = vk<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
        bci.size = VkDeviceSize(kWidth) * kHeight * 4;
        bci.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        VkBuffer readback = VK_NULL_HANDLE;
        check(vkCreateBuffer(d.device, &bci, nullptr, &readback), "vkCreateBuffer");
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(d.device, readback, &req);
        const VkDeviceMemory readback_memory =
            d.allocate(req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        check(vkBindBufferMemory(d.device, readback, readback_memory, 0), "vkBindBufferMemory");

        const VkRenderPass pass = make_render_pass(d.device);
        const VkImageView views[2] = {colour.view, depth.view};
        auto fci = vk<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
        fci.renderPass = pass;
        fci.attachmentCount = 2;
        fci.pAttachments = views;
        fci.width = kWidth;
        fci.height = kHeight;
        fci.layers = 1;
        VkFramebuffer framebuffer = VK_NULL_HANDLE;
        check(vkCreateFramebuffer(d.device, &fci, nullptr, &framebuffer), "vkCreateFramebuffer");
        const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4)};
        auto lci = vk<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
        lci.pushConstantRangeCount = 1;
        lci.pPushConstantRanges = &push;
        VkPipelineLayout layout = VK_NULL_HANDLE;
        check(vkCreatePipelineLayout(d.device, &lci, nullptr, &layout), "vkCreatePipelineLayout");
        const VkPipeline pipeline = make_pipeline(d.device, pass, layout);

        // The camera on the +z axis, 60 from the sphere; Vulkan's clip space
        // has y down, so the projection flips y.
        glm::mat4 proj = glm::perspective(glm::radians(35.0f), float(kWidth) / kHeight, 1.0f, 200.0f);
        proj[1][1] = -proj[1][1];
        const glm::mat4 view_proj = proj * glm::lookAt(glm::vec3(0, 0, 60), glm::vec3(0), glm::vec3(0, 1, 0));

        VkCommandPool pool = VK_NULL_HANDLE;
        auto pci = vk<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
        pci.queueFamilyIndex = d.family;
        check(vkCreateCommandPool(d.device, &pci, nullptr, &pool), "vkCreateCommandPool");
        auto cai = vk<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
        cai.commandPool = pool;
        cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        cai.commandBufferCount = 1;
        VkCommandBuffer cmd = VK_NULL_HANDLE;
        check(vkAllocateCommandBuffers(d.device, &cai, &cmd), "vkAllocateCommandBuffers");
        auto begin = vk<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");

        // 1. vkiso records the extraction into the application's command buffer.
        extractor.record(cmd, resident, 0.0f, vkiso::Method::mc, target);
        // 2. Its writes before the draw reads them (what gpu.hpp asks for).
        auto mb = vk<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
        mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_INDEX_READ_BIT | VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                             VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, 0, 1, &mb, 0, nullptr,
                             0, nullptr);
        // 3. The draw, from vkiso's buffers and its indirect command.
        VkClearValue clears[2] = {};
        clears[0].color = {{1.0f, 1.0f, 1.0f, 1.0f}};
        clears[1].depthStencil = {1.0f, 0};
        auto rbi = vk<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
        rbi.renderPass = pass;
        rbi.framebuffer = framebuffer;
        rbi.renderArea = {{0, 0}, {kWidth, kHeight}};
        rbi.clearValueCount = 2;
        rbi.pClearValues = clears;
        vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
        vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof view_proj, &view_proj);
        vkCmdBindVertexBuffers(cmd, 0, 1, &target.vertices.buffer, &target.vertices.offset);
        vkCmdBindIndexBuffer(cmd, target.indices.buffer, target.indices.offset, VK_INDEX_TYPE_UINT32);
        vkCmdDrawIndexedIndirect(cmd, target.draw.buffer, target.draw.offset, 1, sizeof(VkDrawIndexedIndirectCommand));
        vkCmdEndRenderPass(cmd);
        // 4. Only the picture comes back.
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {kWidth, kHeight, 1};
        vkCmdCopyImageToBuffer(cmd, colour.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback, 1, &region);
        mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
        check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
        auto si = vk<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
        si.commandBufferCount = 1;
        si.pCommandBuffers = &cmd;
        check(vkQueueSubmit(d.queue, 1, &si, VK_NULL_HANDLE), "vkQueueSubmit");
        check(vkQueueWaitIdle(d.queue), "vkQueueWaitIdle");

        // The status word only says whether the mesh fitted (16 bytes).
        const vkiso::gpu::DrawStatus status = extractor.read_status(target);
        if (status.overflow) throw std::runtime_error("the mesh did not fit the buffers");
        void* mapped = nullptr;
        check(vkMapMemory(d.device, readback_memory, 0, VK_WHOLE_SIZE, 0, &mapped), "vkMapMemory");
        const auto* rgba = static_cast<const std::uint8_t*>(mapped);
        std::vector<std::uint8_t> rgb(std::size_t(kWidth) * kHeight * 3);
        std::size_t covered = 0;
        for (std::size_t p = 0; p < std::size_t(kWidth) * kHeight; ++p) {
            std::memcpy(&rgb[3 * p], rgba + 4 * p, 3);
            covered += rgba[4 * p] != 255 || rgba[4 * p + 1] != 255 || rgba[4 * p + 2] != 255;
        }
        vkUnmapMemory(d.device, readback_memory);
        write_png(out_path, rgb);
        std::printf("triangles %u\ncovered %zu of %u pixels\npng %s\n", status.triangles, covered, kWidth * kHeight, out_path);

        vkDestroyCommandPool(d.device, pool, nullptr);
        vkDestroyPipeline(d.device, pipeline, nullptr);
        vkDestroyPipelineLayout(d.device, layout, nullptr);
        vkDestroyFramebuffer(d.device, framebuffer, nullptr);
        vkDestroyRenderPass(d.device, pass, nullptr);
        vkDestroyBuffer(d.device, readback, nullptr);
        vkFreeMemory(d.device, readback_memory, nullptr);
        destroy(d, depth);
        destroy(d, colour);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "draw_offscreen: %s\n", e.what());
        return 1;
    }
}
