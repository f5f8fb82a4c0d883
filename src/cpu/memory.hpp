// Large working buffers on transparent huge pages where the system offers
// them by madvise: the first touch of fresh memory is the fast path's largest
// cost on small kernels' page faults (4 KiB at a time), and a 2 MiB page
// takes one fault. Only a hint: without it everything works the same.
#pragma once

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cstdlib>
#include <new>
#include <utility>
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

// An allocator for the fast path's working arrays. A block of 1 MiB or more
// comes straight from mmap, in whole 2 MiB pages, aligned and advised as
// huge pages (smaller ones would waste more memory than their faults cost): where a
// fresh 4 KiB page costs a hypervisor's fault (about 11 us on the CI's
// machines: 28 ms for 10 MiB, 0.8 ms as huge pages), most of a sparse
// extraction was page faults. Elements are default-initialised, not zeroed,
// so an array written in full is written once.
template <class T>
struct HugeAllocator {
    using value_type = T;
    static constexpr std::size_t kHuge = std::size_t(2) << 20, kMapped = std::size_t(1) << 20;

    HugeAllocator() = default;
    template <class U>
    HugeAllocator(const HugeAllocator<U>&) {}

    static std::size_t mapped_bytes(std::size_t n) { return (n * sizeof(T) + kHuge - 1) & ~(kHuge - 1); }

    T* allocate(std::size_t n) {
#if defined(__linux__)
        if (n * sizeof(T) >= kMapped) {
            // Map one huge page more than needed, keep the aligned part.
            const std::size_t bytes = mapped_bytes(n);
            void* raw = mmap(nullptr, bytes + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (raw == MAP_FAILED) throw std::bad_alloc();
            const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(raw);
            const std::uintptr_t aligned = (begin + kHuge - 1) & ~(kHuge - 1);
            if (aligned > begin) munmap(raw, aligned - begin);
            if (begin + kHuge > aligned) munmap(reinterpret_cast<void*>(aligned + bytes), begin + kHuge - aligned);
#if defined(MADV_HUGEPAGE)
            madvise(reinterpret_cast<void*>(aligned), bytes, MADV_HUGEPAGE);
#endif
            return reinterpret_cast<T*>(aligned);
        }
#endif
        return static_cast<T*>(::operator new(n * sizeof(T)));
    }
    void deallocate(T* p, std::size_t n) {
#if defined(__linux__)
        if (n * sizeof(T) >= kMapped) {
            munmap(p, mapped_bytes(n));
            return;
        }
#endif
        ::operator delete(p);
    }
    template <class U>
    void construct(U* p) {
        ::new (static_cast<void*>(p)) U;  // default-initialised: no zeroing
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const HugeAllocator<U>&) const { return true; }
};

// A working array on HugeAllocator: resize leaves new elements unwritten.
template <class T>
using HugeVector = std::vector<T, HugeAllocator<T>>;

// An allocator whose fresh blocks read as zeros without being written
// (calloc: a large block is fresh mapped pages, so only the pages a pass
// touches are faulted in), and whose resize leaves new elements as they are.
// For trivial types whose all-zero state means "empty".
template <class T>
struct ZeroAllocator {
    using value_type = T;
    ZeroAllocator() = default;
    template <class U>
    ZeroAllocator(const ZeroAllocator<U>&) {}
    T* allocate(std::size_t n) {
        void* p = std::calloc(n ? n : 1, sizeof(T));
        if (!p) throw std::bad_alloc();
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t) { std::free(p); }
    template <class U>
    void construct(U* p) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const ZeroAllocator<U>&) const { return true; }
};
template <class T>
using ZeroVector = std::vector<T, ZeroAllocator<T>>;

// v holding n elements, all zero: fresh zero pages where it must grow,
// else its own (mapped already, so clearing them is cheap).
template <class T>
void zero_fill(ZeroVector<T>& v, std::size_t n) {
    if (v.capacity() < n) {
        ZeroVector<T> fresh(n);
        v.swap(fresh);
        return;
    }
    v.resize(n);
    std::fill(v.begin(), v.end(), T{});
}

// Faults in a fresh block's 4 KiB pages in one call (MADV_POPULATE_WRITE,
// Linux 5.14) instead of one trap per page at the first write: on the CI's
// virtual machines that halves a small fresh mesh's page-fault cost (2.2
// against 4.5 ms for 1.7 MB), which a sparse surface pays cold or warm alike. Only
// a hint: an older kernel refuses it and the writes fault as before.
inline void populate_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    constexpr std::uintptr_t kPage = 4096;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kPage - 1);
    if (end > begin + 16 * kPage) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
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

}  // namespace vkiso::cpu
