// read_volume: picks the reader from the file name, then validates; and
// samples_to_volume, which keeps or converts the stored samples.
#include "file_bytes.hpp"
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

}  // namespace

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
    VolumeFile result;
    if (raw) {
        result = parse_raw(read_file(path), name, *raw, progress);
    } else if (ends_with(file, ".nii") || ends_with(file, ".nii.gz")) {
        result = parse_nifti(read_file(path), name, progress);
    } else if (ends_with(file, ".nrrd") || ends_with(file, ".nhdr")) {
        result = parse_nrrd(read_file(path), name, dir, progress);
    } else if (ends_with(file, ".mha") || ends_with(file, ".mhd")) {
        result = parse_metaimage(read_file(path), name, dir, progress);
    } else {
        throw Error(name + ": unknown volume format (expected .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, or raw with "
                           "--raw-dims and --raw-type)");
    }
    result.volume.validate(name);
    return result;
}

Volume read_volume(const std::filesystem::path& path, const RawOptions* raw) {
    return read_volume_file(path, raw).volume;
}

}  // namespace vkiso::io
