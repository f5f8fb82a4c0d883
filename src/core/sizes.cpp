#include "sizes.hpp"

#include <vkiso/vkiso.hpp>

#include <cstdint>
#include <cstdio>
#include <sys/resource.h>
#include <unistd.h>

namespace vkiso {

namespace {

std::string gib(std::size_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f GiB", double(bytes) / double(1u << 30));
    return text;
}

}  // namespace

std::size_t checked_mul(std::size_t a, std::size_t b, std::string_view who, std::string_view what) {
    std::size_t r = 0;
    if (__builtin_mul_overflow(a, b, &r))
        throw Error(std::string(who) + ": " + std::string(what) + " is too large (" + std::to_string(a) + " x " +
                    std::to_string(b) + " overflows 64 bits)");
    return r;
}

std::size_t checked_add(std::size_t a, std::size_t b, std::string_view who, std::string_view what) {
    std::size_t r = 0;
    if (__builtin_add_overflow(a, b, &r))
        throw Error(std::string(who) + ": " + std::string(what) + " is too large (" + std::to_string(a) + " + " +
                    std::to_string(b) + " overflows 64 bits)");
    return r;
}

std::size_t checked_sample_count(const std::array<std::size_t, 3>& dims, std::string_view who) {
    const std::string w(who);
    const std::string text = std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
    for (int a = 0; a < 3; ++a)
        if (dims[a] < 2)
            throw Error(w + ": axis " + "xyz"[a] + " has " + std::to_string(dims[a]) +
                        " sample(s); every axis needs at least 2");
    std::size_t count = 0;
    if (__builtin_mul_overflow(dims[0], dims[1], &count) || __builtin_mul_overflow(count, dims[2], &count))
        throw Error(w + ": dimensions " + text + " are too large: their sample count would overflow 64 bits");
    for (int a = 0; a < 3; ++a)
        if (dims[a] > kMaxAxisSamples)
            throw Error(w + ": axis " + "xyz"[a] + " has " + std::to_string(dims[a]) + " samples, too large: at most " +
                        std::to_string(kMaxAxisSamples) + " are supported");
    return count;
}

MemoryLimit memory_limit() {
    MemoryLimit limit;
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && page > 0 && !__builtin_mul_overflow(std::size_t(pages), std::size_t(page), &limit.bytes))
        limit.what = "physical memory";
    rlimit as{};
    if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY &&
        (limit.bytes == 0 || as.rlim_cur < limit.bytes)) {
        limit.bytes = std::size_t(as.rlim_cur);
        limit.what = "address space RLIMIT_AS allows";
    }
    return limit;
}

void require_memory(std::size_t bytes, std::string_view who, std::string_view what) {
    const MemoryLimit limit = memory_limit();
    if (limit.bytes != 0 && bytes > limit.bytes)
        throw Error(std::string(who) + ": " + std::string(what) + " needs " + std::to_string(bytes) + " bytes (" +
                    gib(bytes) + "), more than the " + std::to_string(limit.bytes) + " bytes (" + gib(limit.bytes) +
                    ") of " + limit.what);
}

std::size_t extraction_bytes(const std::array<std::size_t, 3>& dims, std::string_view who, std::size_t sample_bytes) {
    const std::size_t count = checked_sample_count(dims, who);
    return checked_mul(count, sample_bytes + 2 * sizeof(std::uint32_t), who, "the extraction's memory");
}

void require_extraction_memory(const std::array<std::size_t, 3>& dims, std::string_view who, std::size_t sample_bytes) {
    require_memory(extraction_bytes(dims, who, sample_bytes), who, "extracting it");
}

}  // namespace vkiso
