// libFuzzer target: the TIFF reader (libtiff over the input's bytes) on
// arbitrary bytes must either give a volume or throw vkiso::Error, printing
// nothing; a span of pages read alone must be those planes of the whole.
#include "planes_check.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const std::string_view bytes(reinterpret_cast<const char*>(data), size);
        const auto f = vkiso::io::parse_tiff(bytes, "fuzz.tif");
        f.volume.validate("fuzz.tif");
        vkiso::fuzz::check_planes(f, data[size - 1], [&](const vkiso::io::PlaneSpan* span) {
            return vkiso::io::parse_tiff(bytes, "fuzz.tif", nullptr, {}, span);
        });
    } catch (const vkiso::Error&) {
    }
    return 0;
}
