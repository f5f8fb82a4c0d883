// libFuzzer target: the NIfTI reader (gzipped or not) on arbitrary bytes must
// either give a volume or throw vkiso::Error; anything else (a crash, a
// sanitizer report, another exception, a hang) is a bug.
#include "planes_check.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const std::string_view bytes(reinterpret_cast<const char*>(data), size);
        // A time series: one of its volumes, as --volume T picks it (the header alone says how many).
        const vkiso::io::PlaneSpan none{0, 0};
        const std::size_t frames = vkiso::io::parse_nifti(bytes, "fuzz.nii", {}, &none).frames;
        const vkiso::io::FrameChoice frame =
            frames > 1 ? vkiso::io::FrameChoice(data[size / 2] % frames) : vkiso::io::FrameChoice();
        const auto f = vkiso::io::parse_nifti(bytes, "fuzz.nii", {}, nullptr, nullptr, frame);
        f.volume.validate("fuzz.nii");
        vkiso::fuzz::check_planes(f, data[size - 1], [&](const vkiso::io::PlaneSpan* span) {
            return vkiso::io::parse_nifti(bytes, "fuzz.nii", {}, span, nullptr, frame);
        });
    } catch (const vkiso::Error&) {
    }
    return 0;
}
