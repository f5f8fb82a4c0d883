// Headerless raw: the command line says what the bytes are.
#include <io/file_bytes.hpp>
#include "header_text.hpp"
#include "volume_formats.hpp"

#include <limits>

namespace vkiso::io {

RawOptions parse_raw_options(std::string_view dims, std::string_view type, std::string_view spacing,
                             bool big_endian) {
    RawOptions raw;
    if (dims.empty() && type.empty() && spacing.empty()) return raw;
    raw.spacing_given = !spacing.empty();
    // --spacing alone is not a raw file but a TIFF stack's spacing (read_volume_file).
    const bool spacing_only = dims.empty() && type.empty();
    if (!spacing_only && (dims.empty() || type.empty()))
        throw Error("a raw volume needs both --raw-dims X,Y,Z and --raw-type T");
    if (!spacing_only) {
        std::string d(dims);
        for (char& c : d)
            if (c == ',' || c == 'x') c = ' ';
        const auto w = words(d);
        if (w.size() != 3) throw Error("--raw-dims '" + std::string(dims) + "' is not X,Y,Z");
        for (int a = 0; a < 3; ++a) raw.dims[a] = parse_size(w[a], "--raw-dims", "axis");
    }
    // An unknown type is refused by parse_raw, which names the file.
    raw.type = type;
    if (!spacing.empty()) {
        const auto s = parse_doubles(spacing, 3, "--spacing", "value");
        for (int a = 0; a < 3; ++a) {
            if (!(s[a] > 0) || s[a] > double(std::numeric_limits<float>::max()))
                throw Error("--spacing '" + std::string(spacing) + "' must be 3 positive numbers");
            raw.spacing[a] = float(s[a]);
        }
    }
    raw.big_endian = big_endian;
    return raw;
}

VolumeFile parse_raw(std::string_view bytes, const std::string& name, const RawOptions& raw,
                     const ProgressFn& progress, const PlaneSpan* planes, const MappedFile* mapped) {
    const auto type = parse_stored_type(raw.type);
    if (!type)
        throw Error(name + ": unknown raw sample type '" + raw.type + "' (expected u8, i8, u16, i16, u32, i32, f32, f64)");
    const Extent extent = checked_extent(raw.dims, *type, name, {}, held_planes(planes));
    require_data_size(bytes.size(), extent.bytes, name);
    std::array<std::array<double, 3>, 3> axes{};
    for (int a = 0; a < 3; ++a) axes[a][a] = raw.spacing[a];
    const SampleLayout layout{raw.dims, *type, raw.big_endian, {}, world_frame(axes, {}, {name, "--spacing", "spacing"})};
    VolumeFile f = volume_file(place_samples(bytes, layout, planes, name, progress, mapped), layout, "raw", "", false);
    f.frame = "--spacing, origin 0";
    if (header_only(planes)) f.by_offset = VolumeFile::StoredSamples{0, 0, extent.bytes, true, *type, raw.big_endian, {}};
    return f;
}

}  // namespace vkiso::io
