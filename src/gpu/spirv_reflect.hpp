// The descriptor bindings a compute shader uses, read back from its SPIR-V
// (niagara's way: a pass's layout is what its shader declares, never a
// list kept by hand beside it). Only what the entry point can reach counts:
// a variable some instruction of a function loads, stores, indexes or
// passes on. A descriptor the pipeline so uses must be valid when it runs
// (Vulkan's static use); the others are left out of the layout.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <vector>

namespace vkiso::gpu {

struct ShaderBinding {
    std::uint32_t set = 0, binding = 0;
    VkDescriptorType type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;  // storage, uniform or a texel buffer
};

// The bindings `spirv` uses, by set and binding. Throws vkiso::Error on
// SPIR-V it cannot read and on descriptors other than buffers (arrays of
// descriptors, images, samplers): vkiso's passes bind none.
std::vector<ShaderBinding> shader_bindings(std::span<const std::uint32_t> spirv);

}  // namespace vkiso::gpu
