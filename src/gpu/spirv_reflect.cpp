#include "spirv_reflect.hpp"

#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <map>
#include <set>
#include <string>

namespace vkiso::gpu {

namespace {

// The SPIR-V numbers this reads (the SPIR-V specification, section 3).
enum Op : std::uint32_t {
    kOpTypeImage = 25,
    kOpTypeSampledImage = 27,
    kOpTypeArray = 28,
    kOpTypeRuntimeArray = 29,
    kOpTypePointer = 32,
    kOpFunction = 54,
    kOpFunctionCall = 57,
    kOpVariable = 59,
    kOpImageTexelPointer = 60,
    kOpLoad = 61,
    kOpStore = 62,
    kOpCopyMemory = 63,
    kOpAccessChain = 65,
    kOpInBoundsAccessChain = 66,
    kOpPtrAccessChain = 67,
    kOpArrayLength = 68,
    kOpDecorate = 71,
    kOpAtomicLoad = 227,
    kOpAtomicStore = 228,
    kOpAtomicXor = 242,
};
constexpr std::uint32_t kDecorationBlock = 2, kDecorationBufferBlock = 3, kDecorationBinding = 33, kDecorationDescriptorSet = 34;
constexpr std::uint32_t kStorageUniformConstant = 0, kStorageUniform = 2, kStorageStorageBuffer = 12;
constexpr std::uint32_t kDimBuffer = 5;

[[noreturn]] void unreadable(const std::string& why) { throw Error("SPIR-V reflection: " + why); }

// What a module declares that names a descriptor's type, and the variables
// its functions use.
struct Module {
    struct Variable {
        std::uint32_t pointer_type = 0, storage = 0;
    };
    struct Image {
        std::uint32_t dim = 0, sampled = 0;
    };
    std::map<std::uint32_t, std::uint32_t> set_of, binding_of, block_of;  // by id; block_of: Block or BufferBlock
    std::map<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>> pointers;  // id -> (storage class, pointee)
    std::map<std::uint32_t, Image> images;
    std::map<std::uint32_t, std::uint32_t> sampled_images;  // id -> image type
    std::set<std::uint32_t> arrays;
    std::map<std::uint32_t, Variable> variables;  // the module's (not a function's)
    std::set<std::uint32_t> used;                 // ids an instruction of a function takes as a pointer
};

// The pointers instruction `w` (of opcode `op`, inside a function) takes:
// what it loads, stores, indexes, measures or passes on.
void note_pointers(std::uint32_t op, std::span<const std::uint32_t> w, std::set<std::uint32_t>& used) {
    const auto uses = [&](std::size_t i) {
        if (i < w.size()) used.insert(w[i]);
    };
    switch (op) {
    case kOpLoad:
    case kOpAccessChain:
    case kOpInBoundsAccessChain:
    case kOpPtrAccessChain:
    case kOpArrayLength:
    case kOpImageTexelPointer:
        return uses(3);
    case kOpStore:
    case kOpAtomicStore:
        return uses(1);
    case kOpCopyMemory:
        uses(1);
        return uses(2);
    case kOpFunctionCall:
        for (std::size_t i = 4; i < w.size(); ++i) uses(i);
        return;
    default:
        if (op >= kOpAtomicLoad && op <= kOpAtomicXor) uses(3);
    }
}

// One instruction's share of `m`.
void note(std::uint32_t op, std::span<const std::uint32_t> w, bool in_functions, Module& m) {
    const std::size_t words = w.size();
    if (in_functions) return note_pointers(op, w, m.used);
    if (op == kOpDecorate && words >= 4 && w[2] == kDecorationDescriptorSet) m.set_of[w[1]] = w[3];
    if (op == kOpDecorate && words >= 4 && w[2] == kDecorationBinding) m.binding_of[w[1]] = w[3];
    if (op == kOpDecorate && words >= 3 && (w[2] == kDecorationBlock || w[2] == kDecorationBufferBlock)) m.block_of[w[1]] = w[2];
    if (op == kOpTypePointer && words >= 4) m.pointers[w[1]] = {w[2], w[3]};
    if (op == kOpTypeImage && words >= 9) m.images[w[1]] = {w[3], w[7]};
    if (op == kOpTypeSampledImage && words >= 3) m.sampled_images[w[1]] = w[2];
    if ((op == kOpTypeArray || op == kOpTypeRuntimeArray) && words >= 2) m.arrays.insert(w[1]);
    if (op == kOpVariable && words >= 4) m.variables[w[2]] = {w[1], w[3]};
}

Module read_module(std::span<const std::uint32_t> spirv) {
    if (spirv.size() < 5 || spirv[0] != 0x07230203u) unreadable("not a SPIR-V module");
    Module m;
    bool in_functions = false;  // (functions come after every declaration)
    for (std::size_t at = 5; at < spirv.size();) {
        const std::uint32_t words = spirv[at] >> 16, op = spirv[at] & 0xffffu;
        if (words == 0 || at + words > spirv.size()) unreadable("an instruction runs past the end");
        in_functions = in_functions || op == kOpFunction;
        note(op, spirv.subspan(at, words), in_functions, m);
        at += words;
    }
    return m;
}

// The descriptor type of variable `v` at `where`.
VkDescriptorType descriptor_type(const Module& m, const Module::Variable& v, const std::string& where) {
    const auto pointer = m.pointers.find(v.pointer_type);
    if (pointer == m.pointers.end()) unreadable(where + " is not a pointer");
    const std::uint32_t pointee = pointer->second.second;
    if (m.arrays.count(pointee)) unreadable(where + " is an array of descriptors");
    if (v.storage == kStorageStorageBuffer) return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    if (v.storage == kStorageUniform && m.block_of.count(pointee))
        return m.block_of.at(pointee) == kDecorationBufferBlock ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER : VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    if (v.storage != kStorageUniformConstant) unreadable(where + " has a storage class this does not read");
    const auto sampled = m.sampled_images.find(pointee);
    const auto image = m.images.find(sampled != m.sampled_images.end() ? sampled->second : pointee);
    if (image == m.images.end() || image->second.dim != kDimBuffer || (image->second.sampled != 1 && image->second.sampled != 2))
        unreadable(where + " is not a texel buffer (arrays, images and samplers are not read)");
    return image->second.sampled == 1 ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
}

}  // namespace

std::vector<ShaderBinding> shader_bindings(std::span<const std::uint32_t> spirv) {
    const Module m = read_module(spirv);
    std::vector<ShaderBinding> out;
    for (const auto& [id, v] : m.variables) {
        if (!m.binding_of.count(id) || !m.used.count(id)) continue;
        ShaderBinding b{m.set_of.count(id) ? m.set_of.at(id) : 0, m.binding_of.at(id), {}};
        b.type = descriptor_type(m, v, "binding " + std::to_string(b.binding) + " of set " + std::to_string(b.set));
        out.push_back(b);
    }
    std::sort(out.begin(), out.end(), [](const ShaderBinding& a, const ShaderBinding& b) {
        return a.set != b.set ? a.set < b.set : a.binding < b.binding;
    });
    return out;
}

}  // namespace vkiso::gpu
