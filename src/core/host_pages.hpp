// Fresh host memory on huge pages. On the virtual machines vkiso is tested
// on, the first touch of a fresh 4 KiB page costs a hypervisor's fault
// (about 11 us; 1 to 3 ms a MiB), more than the work that fills it on a sparse
// surface. A 2 MiB page takes one fault. Used by the fast CPU path's working
// arrays and by a CPU Vulkan device's buffers; every call is a hint, and
// without it everything works the same.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace vkiso {

inline constexpr std::size_t kHugePage = std::size_t(2) << 20;

// Advises the whole huge pages inside [data, data + bytes) as huge pages,
// or with `huge` false as 4 KiB pages: memory touched only in part, which
// huge pages would make resident in full (the CLI's heap is on huge pages:
// src/cli/heap_pages.hpp).
inline void advise_huge_pages(const void* data, std::size_t bytes, bool huge = true) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const auto at = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t begin = (at + kHugePage - 1) / kHugePage * kHugePage, end = (at + bytes) / kHugePage * kHugePage;
    if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
#else
    (void)data;
    (void)bytes;
    (void)huge;
#endif
}

// `bytes` (a multiple of kHugePage) of fresh zero memory aligned to a huge
// page, its first `huge_bytes` (a multiple of kHugePage; all by default)
// advised as huge pages and the rest left to 4 KiB pages; null where the
// system refuses (or is not Linux). Give it back with unmap_huge_pages.
inline void* map_huge_pages(std::size_t bytes, std::size_t huge_bytes = ~std::size_t(0)) {
#if defined(__linux__)
    // One huge page more than needed, then the aligned part kept.
    void* raw = mmap(nullptr, bytes + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) return nullptr;
    const auto begin = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = (begin + kHugePage - 1) / kHugePage * kHugePage;
    if (aligned > begin) munmap(raw, aligned - begin);
    if (begin + kHugePage > aligned) munmap(reinterpret_cast<void*>(aligned + bytes), begin + kHugePage - aligned);
#if defined(MADV_HUGEPAGE)
    if (huge_bytes > bytes) huge_bytes = bytes;
    if (huge_bytes > 0) (void)madvise(reinterpret_cast<void*>(aligned), huge_bytes, MADV_HUGEPAGE);
    if (huge_bytes < bytes) (void)madvise(reinterpret_cast<void*>(aligned + huge_bytes), bytes - huge_bytes, MADV_NOHUGEPAGE);
#endif
    return reinterpret_cast<void*>(aligned);
#else
    (void)bytes;
    (void)huge_bytes;
    return nullptr;
#endif
}

inline void unmap_huge_pages(void* pages, std::size_t bytes) {
#if defined(__linux__)
    if (pages) munmap(pages, bytes);
#else
    (void)pages;
    (void)bytes;
#endif
}

// Faults in a fresh block's 4 KiB pages in one call (MADV_POPULATE_WRITE,
// Linux 5.14) instead of one trap per page at the first write: on the CI's
// virtual machines that halves a small fresh mesh's page-fault cost (2.2
// against 4.5 ms for 1.7 MB). An older kernel refuses it and the writes
// fault as before.
inline void populate_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    constexpr std::uintptr_t kPage = 4096;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kPage - 1);
    if (end > begin + 16 * kPage) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
    (void)data;
    (void)bytes;
#endif
}

// v.resize(n) (value-initialized), its memory advised and faulted in before
// the first touch.
template <class T>
void resize_huge(std::vector<T>& v, std::size_t n) {
    if (n > v.capacity()) {
        v.reserve(n);
        advise_huge_pages(v.data(), v.capacity() * sizeof(T));
        // Only below two huge pages: a larger block takes its huge pages (a
        // fault per 2 MiB), which populating would forgo (mt5 on the 512^3
        // gyroid, a 560 MB mesh: 1.4x slower).
        if (n * sizeof(T) < (std::size_t(4) << 20)) populate_pages(v.data(), n * sizeof(T));
    }
    v.resize(n);
}

}  // namespace vkiso
