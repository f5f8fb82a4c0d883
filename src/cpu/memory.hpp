// The fast path's working arrays: on huge pages (core/host_pages.hpp says
// why), and left unwritten or zero as each wants, so nothing is written twice.
#pragma once

#include <core/host_pages.hpp>

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cstdlib>
#include <new>
#include <utility>
#include <vector>

namespace vkiso::cpu {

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
    static constexpr std::size_t kMapped = std::size_t(1) << 20;

    HugeAllocator() = default;
    template <class U>
    HugeAllocator(const HugeAllocator<U>&) {}

    static std::size_t mapped_bytes(std::size_t n) { return (n * sizeof(T) + kHugePage - 1) / kHugePage * kHugePage; }

    T* allocate(std::size_t n) {
#if defined(__linux__)
        if (n * sizeof(T) >= kMapped) {
            void* pages = map_huge_pages(mapped_bytes(n));
            if (!pages) throw std::bad_alloc();
            return static_cast<T*>(pages);
        }
#endif
        return static_cast<T*>(::operator new(n * sizeof(T)));
    }
    void deallocate(T* p, std::size_t n) {
#if defined(__linux__)
        if (n * sizeof(T) >= kMapped) return unmap_huge_pages(p, mapped_bytes(n));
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

}  // namespace vkiso::cpu
