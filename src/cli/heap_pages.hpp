// The tool's heap on transparent huge pages: on lavapipe most of a cold
// start is Mesa building NIR for the pipelines, whose allocations fault in
// fresh 4 KiB pages one by one (about 13 µs each on a VM). glibc puts its
// heap on huge pages only when told at start-up (the glibc.malloc.hugetlb
// tunable, glibc 2.35 on), so the tool starts itself again with it, once.
// (docs/internals.md, "Cold start": set-up of CCL on lavapipe 0.57-0.64 -> 0.40-0.43 s.)
#pragma once

#include <cstring>
#include <optional>
#include <string>

namespace vkiso::cli {

constexpr const char* kHugePageTunable = "glibc.malloc.hugetlb";

// GLIBC_TUNABLES with the heap on huge pages added to `current` (null where
// unset), or nothing where `current` already names the tunable: a caller's
// own choice, 0 included, stands, and the tool execs itself once.
inline std::optional<std::string> tunables_with_huge_pages(const char* current) {
    if (current && std::strstr(current, kHugePageTunable)) return std::nullopt;
    return (current && *current ? std::string(current) + ":" : std::string()) + kHugePageTunable + "=1";
}

// Execs this program again, with the same arguments and
// tunables_with_huge_pages in GLIBC_TUNABLES, where that says so and this is
// glibc on Linux. Returns only where it does not exec (or the exec fails:
// the tool then runs as it is, the variable as it was).
void restart_with_huge_page_heap(char** argv);

}  // namespace vkiso::cli
