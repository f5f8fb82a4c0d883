// Edits to embedded SPIR-V that depend on the device, made when a pipeline
// is created (so one compiled copy of each shader serves every device).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace vkiso::gpu {

// The module with fp32 denormals kept (SPV_KHR_float_controls, core in
// SPIR-V 1.4): OpCapability DenormPreserve and OpExecutionMode
// DenormPreserve 32 on every entry point. Only for devices that report
// shaderDenormPreserveFloat32. Throws vkiso::Error on a malformed module.
std::vector<std::uint32_t> with_denorm_preserve(std::span<const std::uint32_t> spirv);

}  // namespace vkiso::gpu
