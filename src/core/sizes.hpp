// Sizes that come from outside (headers, command lines, object grids): checked
// arithmetic and one memory check, so a huge claim is refused with a clear
// error before anything is allocated, never wrapped or met by std::bad_alloc.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace vkiso {

// a * b and a + b; throw vkiso::Error "WHO: WHAT is too large (overflows 64 bits)".
std::size_t checked_mul(std::size_t a, std::size_t b, std::string_view who, std::string_view what);
std::size_t checked_add(std::size_t a, std::size_t b, std::string_view who, std::string_view what);

// nx * ny * nz after checking each axis holds 2 to kMaxAxisSamples samples
// and the product does not overflow; errors name `who`.
std::size_t checked_sample_count(const std::array<std::size_t, 3>& dims, std::string_view who);

// What this process can hope to allocate, in bytes: the machine's physical
// memory, or the address-space limit (RLIMIT_AS, `ulimit -v`) if smaller.
struct MemoryLimit {
    std::size_t bytes = 0;  // 0: unknown (no check is made)
    const char* what = "";  // "physical memory" or "RLIMIT_AS"
};
MemoryLimit memory_limit();

// Throws vkiso::Error "WHO: WHAT needs N bytes (X GiB), more than the M bytes
// (Y GiB) of LIMIT" when `bytes` exceeds memory_limit().
void require_memory(std::size_t bytes, std::string_view who, std::string_view what);

// A lower bound of the host memory an extraction of a grid of `dims` needs:
// its samples (`sample_bytes` each: 4 for float) plus the CPU reference's
// per-point working memory (first vertex id and cut mask, 8 bytes). The mesh
// comes on top; its size is not known before the extraction has counted it.
// Checked as checked_sample_count.
std::size_t extraction_bytes(const std::array<std::size_t, 3>& dims, std::string_view who,
                             std::size_t sample_bytes = 4);

// require_memory(extraction_bytes(dims, who), who, "extracting it"): call
// before sampling or extracting a grid (the CPU path does; the GPU path holds
// the samples and the mesh on the host too).
void require_extraction_memory(const std::array<std::size_t, 3>& dims, std::string_view who,
                               std::size_t sample_bytes = 4);

}  // namespace vkiso
