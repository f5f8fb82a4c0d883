// read_volume: picks the reader from the file name, then validates; and
// samples_to_volume, which keeps or converts the stored samples.
#include <io/file_bytes.hpp>
#include "volume_formats.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <cctype>

namespace vkiso::io {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool ends_with(const std::string& s, std::string_view tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The one table of volume formats: a file is read by the format whose name
// ending it has (any case). Raw files have none: --raw-dims names them.
struct Format {
    std::array<std::string_view, 2> endings;
    VolumeFile (*parse)(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                        const ProgressFn& progress);
};
constexpr Format kFormats[] = {
    {{".nii", ".nii.gz"},
     [](std::string_view bytes, const std::string& name, const std::filesystem::path&, const ProgressFn& progress) {
         return parse_nifti(bytes, name, progress);
     }},
    {{".nrrd", ".nhdr"}, parse_nrrd},
    {{".mha", ".mhd"}, parse_metaimage},
};

}  // namespace

std::string volume_extensions() {
    std::string list;
    for (const Format& f : kFormats)
        for (std::string_view e : f.endings) list += (list.empty() ? "" : ", ") + std::string(e);
    return list;
}

Volume samples_to_volume(std::string_view data, const std::array<std::size_t, 3>& dims, StoredType type,
                         bool big_endian, Scale scale, const ProgressFn& progress) {
    if (const auto kept = kept_type(type, scale)) {
        Volume v = Volume::of_type(*kept, dims[0], dims[1], dims[2]);
        std::memcpy(v.data(), data.data(), v.size() * sample_size(*kept));
        if (big_endian != (std::endian::native == std::endian::big)) swap_bytes(v.data(), v.size(), sample_size(*kept));
        if (progress) progress(1.0);
        return v;
    }
    Volume v;
    v.nx = dims[0];
    v.ny = dims[1];
    v.nz = dims[2];
    v.samples.resize(v.size());
    convert_samples(reinterpret_cast<const unsigned char*>(data.data()), v.size(), type, big_endian, scale,
                    v.samples.data(), progress);
    return v;
}

VolumeFile read_volume_file(const std::filesystem::path& path, const RawOptions* raw, const ProgressFn& progress) {
    const std::string name = path.string(), file = lower(path.filename().string());
    const std::filesystem::path dir = path.parent_path();
    const Format* format = nullptr;
    for (const Format& f : kFormats)
        if (ends_with(file, f.endings[0]) || ends_with(file, f.endings[1])) format = &f;
    if (!raw && !format)
        throw Error(name + ": unknown volume format (expected " + volume_extensions() +
                    ", or raw with --raw-dims and --raw-type)");
    VolumeFile result = raw ? parse_raw(read_file(path), name, *raw, progress)
                            : format->parse(read_file(path), name, dir, progress);
    result.volume.validate(name);
    return result;
}

Volume read_volume(const std::filesystem::path& path, const RawOptions* raw) {
    return read_volume_file(path, raw).volume;
}

}  // namespace vkiso::io
