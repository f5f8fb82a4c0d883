// libFuzzer target: the DICOM reader (dicom.cpp, through GDCM) on one file's
// arbitrary bytes must either give a volume or throw vkiso::Error. A file is
// read alone, as an enhanced multi-frame image (a single-frame file is one
// slice, refused); the folder scan and the sorting of a series run on the
// same header and pixel code (read_dicom_series).
#include "planes_check.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const std::string_view bytes(reinterpret_cast<const char*>(data), size);
        const auto f = vkiso::io::parse_dicom(bytes, "fuzz.dcm");
        f.volume.validate("fuzz.dcm");
        vkiso::fuzz::check_planes(f, data[size - 1], [&](const vkiso::io::PlaneSpan* span) {
            return vkiso::io::parse_dicom(bytes, "fuzz.dcm", {}, span);
        });
    } catch (const vkiso::Error&) {
    }
    return 0;
}
