// libFuzzer target: the NIfTI reader (gzipped or not) on arbitrary bytes must
// either give a volume or throw vkiso::Error; anything else (a crash, a
// sanitizer report, another exception, a hang) is a bug.
#include "planes_check.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const std::string_view bytes(reinterpret_cast<const char*>(data), size);
        const auto f = vkiso::io::parse_nifti(bytes, "fuzz.nii");
        f.volume.validate("fuzz.nii");
        vkiso::fuzz::check_planes(f, data[size - 1], [&](const vkiso::io::PlaneSpan* span) {
            return vkiso::io::parse_nifti(bytes, "fuzz.nii", {}, span);
        });
    } catch (const vkiso::Error&) {
    }
    return 0;
}
