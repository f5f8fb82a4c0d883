// The Context's private side: what the extractor checks of a device.
#pragma once

#include <vkiso/gpu.hpp>

#include <string>

namespace vkiso::gpu {

// The limits vkiso's shaders and dispatches rely on, read from the device
// rather than assumed: the first one below what vkiso needs ("limit NAME is
// X; vkiso needs at least Y"), or "". Each need is at or under Vulkan's
// guaranteed minimum but one: 14 storage buffers a stage, where Vulkan
// promises 4 and desktop drivers (and lavapipe) offer thousands or more. A device that fails is
// listed as unusable, and adopting it is an error with this message.
std::string missing_limit(const VkPhysicalDeviceLimits& limits);

}  // namespace vkiso::gpu
