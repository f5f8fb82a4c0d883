// libFuzzer target: the headerless raw reader. The input's first five bytes
// are what the command line would say (nx, ny, nz, a type index in
// u8 i8 u16 i16 u32 i32 f32 f64 order, big-endian if odd); the rest is the
// file. It must either give a volume or throw vkiso::Error.
#include "planes_check.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 5) return 0;
    static const char* kTypes[] = {"u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64", "u12"};
    vkiso::io::RawOptions raw;
    raw.dims = {data[0], data[1], data[2]};
    raw.type = kTypes[data[3] % 9];  // index 8 is an unknown type, refused
    raw.big_endian = data[4] & 1;
    try {
        const std::string_view bytes(reinterpret_cast<const char*>(data) + 5, size - 5);
        const auto f = vkiso::io::parse_raw(bytes, "fuzz.raw", raw);
        f.volume.validate("fuzz.raw");
        vkiso::fuzz::check_planes(f, data[size - 1], [&](const vkiso::io::PlaneSpan* span) {
            return vkiso::io::parse_raw(bytes, "fuzz.raw", raw, {}, span);
        });
    } catch (const vkiso::Error&) {
    }
    return 0;
}
