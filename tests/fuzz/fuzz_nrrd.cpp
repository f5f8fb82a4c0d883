// libFuzzer target: the NRRD reader on arbitrary bytes must either give a
// volume or throw vkiso::Error. Detached data files are looked up in a folder
// that does not exist, so the fuzzer reads nothing but its input.
#include <io/volume/volume_formats.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto f = vkiso::io::parse_nrrd({reinterpret_cast<const char*>(data), size}, "fuzz.nrrd",
                                             "/nonexistent-vkiso-fuzz");
        f.volume.validate("fuzz.nrrd");
    } catch (const vkiso::Error&) {
    }
    return 0;
}
