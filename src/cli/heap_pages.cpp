#include "heap_pages.hpp"

#include <cstdlib>

#if defined(__linux__) && defined(__GLIBC__)
#include <unistd.h>
#endif

namespace vkiso::cli {

void restart_with_huge_page_heap(char** argv) {
#if defined(__linux__) && defined(__GLIBC__)
    const char* set = std::getenv("GLIBC_TUNABLES");
    const std::optional<std::string> value = tunables_with_huge_pages(set);
    if (!value) return;
    const std::optional<std::string> before = set ? std::optional<std::string>(set) : std::nullopt;  // (setenv may free it)
    if (setenv("GLIBC_TUNABLES", value->c_str(), 1) != 0) return;
    execv("/proc/self/exe", argv);
    if (before)
        setenv("GLIBC_TUNABLES", before->c_str(), 1);
    else
        unsetenv("GLIBC_TUNABLES");
#else
    (void)argv;
#endif
}

}  // namespace vkiso::cli
