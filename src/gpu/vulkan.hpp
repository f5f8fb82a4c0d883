// The Vulkan objects the engine is made of come from the vk layer (src/vk/:
// checked calls, owning handles, buffers with their memory), which the
// renderer shares; here they are the engine's own names.
#pragma once

#include <vk/buffer.hpp>
#include <vk/check.hpp>
#include <vk/handle.hpp>

namespace vkiso::gpu {

using vk::Buffer;
using vk::BufferView;
using vk::CommandPool;
using vk::DescriptorPool;
using vk::DescriptorSetLayout;
using vk::Fence;
using vk::FirstTouch;
using vk::make_view;
using vk::Pipeline;
using vk::PipelineLayout;
using vk::QueryPool;
using vk::result_name;
using vk::texel_elements;
using vk::vk_struct;
using vk::VulkanError;

}  // namespace vkiso::gpu
