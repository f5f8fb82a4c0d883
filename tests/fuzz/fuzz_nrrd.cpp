// libFuzzer target: the NRRD reader on arbitrary bytes must either give a
// volume or throw vkiso::Error. Detached data files are looked up in a folder
// that does not exist, so the fuzzer reads nothing but its input.
#include "planes_check.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const std::string_view bytes(reinterpret_cast<const char*>(data), size);
        // A time series: one of its volumes, as --volume T picks it (the header alone says how many).
        const vkiso::io::PlaneSpan none{0, 0};
        const std::size_t frames = vkiso::io::parse_nrrd(bytes, "fuzz.nrrd", "/nonexistent-vkiso-fuzz", {}, &none).frames;
        const vkiso::io::FrameChoice frame =
            frames > 1 ? vkiso::io::FrameChoice(data[size / 2] % frames) : vkiso::io::FrameChoice();
        const auto f = vkiso::io::parse_nrrd(bytes, "fuzz.nrrd", "/nonexistent-vkiso-fuzz", {}, nullptr, nullptr, frame);
        f.volume.validate("fuzz.nrrd");
        vkiso::fuzz::check_planes(f, data[size - 1], [&](const vkiso::io::PlaneSpan* span) {
            return vkiso::io::parse_nrrd(bytes, "fuzz.nrrd", "/nonexistent-vkiso-fuzz", {}, span, nullptr, frame);
        });
    } catch (const vkiso::Error&) {
    }
    return 0;
}
