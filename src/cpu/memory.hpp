// Large working buffers on transparent huge pages where the system offers
// them by madvise: the first touch of fresh memory is the fast path's largest
// cost on small kernels' page faults (4 KiB at a time), and a 2 MiB page
// takes one fault. Only a hint: without it everything works the same.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace vkiso::cpu {

inline void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kPage = 4096;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kPage - 1);
    if (end > begin + (std::uintptr_t(2) << 20)) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)data;
    (void)bytes;
#endif
}

// v.resize(n) (value-initialized), its memory advised before the first touch.
template <class T>
void resize_huge(std::vector<T>& v, std::size_t n) {
    if (n > v.capacity()) {
        v.reserve(n);
        advise_huge_pages(v.data(), v.capacity() * sizeof(T));
    }
    v.resize(n);
}

// v.assign(n, value), likewise.
template <class T>
void assign_huge(std::vector<T>& v, std::size_t n, const T& value) {
    v.clear();
    if (n > v.capacity()) {
        v.reserve(n);
        advise_huge_pages(v.data(), v.capacity() * sizeof(T));
    }
    v.assign(n, value);
}

}  // namespace vkiso::cpu
