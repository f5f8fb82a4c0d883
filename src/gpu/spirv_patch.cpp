#include "spirv_patch.hpp"

#include <vkiso/vkiso.hpp>

#include <cstring>

namespace vkiso::gpu {

namespace {
// From the SPIR-V specification (unified 1.6), sections 3.2, 3.6, 3.31, 3.49.
constexpr std::uint32_t kMagic = 0x07230203;
constexpr std::uint32_t kOpExtension = 10, kOpEntryPoint = 15, kOpExecutionMode = 16, kOpCapability = 17;
constexpr std::uint32_t kCapabilityDenormPreserve = 4464, kExecutionModeDenormPreserve = 4459;
constexpr std::uint32_t kVersion1_4 = 0x00010400;

std::uint32_t instruction(std::uint32_t words, std::uint32_t opcode) { return words << 16 | opcode; }

std::vector<std::uint32_t> string_words(const char* text) {
    std::vector<std::uint32_t> words(std::strlen(text) / 4 + 1, 0u);  // nul-terminated, zero-padded
    std::memcpy(words.data(), text, std::strlen(text));
    return words;
}
}  // namespace

std::vector<std::uint32_t> with_denorm_preserve(std::span<const std::uint32_t> spirv) {
    if (spirv.size() < 5 || spirv[0] != kMagic) throw Error("SPIR-V patch: not a SPIR-V module");
    std::vector<std::uint32_t> out(spirv.begin(), spirv.begin() + 5);
    out.push_back(instruction(2, kOpCapability));
    out.push_back(kCapabilityDenormPreserve);
    if (spirv[1] < kVersion1_4) {  // before 1.4 the execution mode needs the extension
        const auto name = string_words("SPV_KHR_float_controls");
        out.push_back(instruction(std::uint32_t(1 + name.size()), kOpExtension));
        out.insert(out.end(), name.begin(), name.end());
    }
    // Execution modes go after the last OpEntryPoint (the module's layout,
    // section 2.4), one per entry point.
    std::vector<std::uint32_t> entries;
    bool placed = false;
    for (std::size_t at = 5; at < spirv.size();) {
        const std::uint32_t words = spirv[at] >> 16, opcode = spirv[at] & 0xffff;
        if (words == 0 || at + words > spirv.size()) throw Error("SPIR-V patch: malformed instruction");
        if (opcode != kOpEntryPoint && !entries.empty() && !placed) {
            for (std::uint32_t id : entries)
                out.insert(out.end(), {instruction(4, kOpExecutionMode), id, kExecutionModeDenormPreserve, 32u});
            placed = true;
        }
        if (opcode == kOpEntryPoint) {
            if (words < 3) throw Error("SPIR-V patch: malformed OpEntryPoint");
            entries.push_back(spirv[at + 2]);
        }
        out.insert(out.end(), spirv.begin() + std::ptrdiff_t(at), spirv.begin() + std::ptrdiff_t(at + words));
        at += words;
    }
    if (!placed) throw Error("SPIR-V patch: no entry point");
    return out;
}

}  // namespace vkiso::gpu
