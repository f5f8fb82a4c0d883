// libFuzzer target: the PLY reader on arbitrary bytes must either give a mesh
// or throw vkiso::Error; a crash, a sanitizer report, another exception
// (std::bad_alloc from a count it trusted), a hang or a big allocation (the
// script's -rss_limit_mb) is a bug.
#include <io/mesh/mesh_readers.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        vkiso::io::parse_ply({reinterpret_cast<const char*>(data), size}, "fuzz.ply");
    } catch (const vkiso::Error&) {
    }
    return 0;
}
