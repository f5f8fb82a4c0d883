// libFuzzer target: the MetaImage reader on arbitrary bytes must either give a
// volume or throw vkiso::Error. Separate data files are looked up in a folder
// that does not exist, so the fuzzer reads nothing but its input.
#include <io/volume/volume_formats.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto f = vkiso::io::parse_metaimage({reinterpret_cast<const char*>(data), size}, "fuzz.mha",
                                                  "/nonexistent-vkiso-fuzz");
        f.volume.validate("fuzz.mha");
    } catch (const vkiso::Error&) {
    }
    return 0;
}
