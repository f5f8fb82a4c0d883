// libFuzzer target: the NIfTI reader (gzipped or not) on arbitrary bytes must
// either give a volume or throw vkiso::Error; anything else (a crash, a
// sanitizer report, another exception, a hang) is a bug.
#include <io/volume/volume_formats.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto f = vkiso::io::parse_nifti({reinterpret_cast<const char*>(data), size}, "fuzz.nii");
        f.volume.validate("fuzz.nii");
    } catch (const vkiso::Error&) {
    }
    return 0;
}
