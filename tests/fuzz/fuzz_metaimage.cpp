// libFuzzer target: the MetaImage reader on arbitrary bytes must either give a
// volume or throw vkiso::Error. Separate data files are looked up in a folder
// that does not exist, so the fuzzer reads nothing but its input.
#include "planes_check.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const std::string_view bytes(reinterpret_cast<const char*>(data), size);
        const auto f = vkiso::io::parse_metaimage(bytes, "fuzz.mha", "/nonexistent-vkiso-fuzz");
        f.volume.validate("fuzz.mha");
        vkiso::fuzz::check_planes(f, data[size - 1], [&](const vkiso::io::PlaneSpan* span) {
            return vkiso::io::parse_metaimage(bytes, "fuzz.mha", "/nonexistent-vkiso-fuzz", {}, span);
        });
    } catch (const vkiso::Error&) {
    }
    return 0;
}
