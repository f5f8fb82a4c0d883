// The device description: what a device string ("cpu", "reference",
// "lavapipe", "gpu", "gpu:K", "auto") means, parsed in this one place, so
// extract(), Device, bench, the study, render, vkiso-mpi, the Vulkan context
// and Python read it alike and a bad string gives one message everywhere.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace vkiso {

struct DeviceSpec {
    enum class Kind {
        reference,  // the one-thread oracle
        cpu,        // the fast CPU path
        lavapipe,   // Mesa's software Vulkan device
        gpu,        // a real GPU: the first, or the ordinal-th with gpu:K
        automatic,  // a real GPU, else lavapipe; the CPU where no Vulkan device works
    };
    Kind kind = Kind::cpu;
    bool has_ordinal = false;   // gpu:K
    std::uint32_t ordinal = 0;  // K
    std::string text;           // as given, for messages and for gpu::ContextOptions::device

    // Whether it runs on a Vulkan device (lavapipe, gpu, gpu:K, auto).
    bool vulkan() const { return kind != Kind::reference && kind != Kind::cpu; }
};

// Throws vkiso::Error "unknown device 'X'; expected ..." for anything else,
// and "device 'gpu:X': K in gpu:K must be a whole number" for a bad K.
DeviceSpec parse_device(std::string_view text);

}  // namespace vkiso
