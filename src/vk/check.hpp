// Every VkResult is checked, in every build type.
#pragma once

#include <vkiso/vkiso.hpp>

#include <vulkan/vulkan.h>

#include <string>

namespace vkiso::vk {

// A Vulkan call failed: the message names the call, the result and where.
struct VulkanError : Error {
    VulkanError(const std::string& what, VkResult r) : Error(what), result(r) {}
    VkResult result;
};

const char* result_name(VkResult r);

// A zeroed Vulkan struct with its sType set.
template <class T>
T vk_struct(VkStructureType type) {
    T t{};
    t.sType = type;
    return t;
}

[[noreturn]] void throw_vulkan_error(VkResult r, const char* call, const char* file, int line);

}  // namespace vkiso::vk

#define VKISO_VK_CHECK(call)                                                                      \
    do {                                                                                          \
        const VkResult vkiso_result_ = (call);                                                    \
        if (vkiso_result_ != VK_SUCCESS)                                                          \
            ::vkiso::vk::throw_vulkan_error(vkiso_result_, #call, __FILE__, __LINE__);           \
    } while (0)
