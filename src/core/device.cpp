#include "device.hpp"

#include <vkiso/vkiso.hpp>

namespace vkiso {

DeviceSpec parse_device(std::string_view text) {
    DeviceSpec spec;
    spec.text = std::string(text);
    using Kind = DeviceSpec::Kind;
    if (text == "reference") spec.kind = Kind::reference;
    else if (text == "cpu") spec.kind = Kind::cpu;
    else if (text == "lavapipe") spec.kind = Kind::lavapipe;
    else if (text == "gpu") spec.kind = Kind::gpu;
    else if (text == "auto") spec.kind = Kind::automatic;
    else if (text.starts_with("gpu:")) {
        const std::string_view k = text.substr(4);
        // At most 6 digits: a whole number that fits, with no stoul to overflow.
        if (k.empty() || k.find_first_not_of("0123456789") != std::string_view::npos || k.size() > 6)
            throw Error("device '" + spec.text + "': K in gpu:K must be a whole number");
        spec.kind = Kind::gpu;
        spec.has_ordinal = true;
        for (char c : k) spec.ordinal = spec.ordinal * 10 + std::uint32_t(c - '0');
    } else {
        throw Error("unknown device '" + spec.text + "'; expected auto, cpu, reference, lavapipe, gpu or gpu:K");
    }
    return spec;
}

}  // namespace vkiso
