// read_volume: picks the reader from the file name, then validates; and
// place_samples, which keeps or converts the stored samples (all, or some
// planes) and puts them in the world frame.
#include <io/file_bytes.hpp>
#include "header_text.hpp"
#include "volume_formats.hpp"

#include <algorithm>
#include <bit>
#include <optional>
#include <cstring>
#include <vector>

namespace vkiso::io {

namespace {

bool ends_with(const std::string& s, std::string_view tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The one table of volume formats: a file is read by the format whose name
// ending it has (any case). Raw files have none: --raw-dims names them.
struct Format {
    std::array<std::string_view, 2> endings;
    // `frame`: a time series' volume; the 3-D formats' readers ignore it
    // (read_file refuses a frame beyond their one volume first).
    VolumeFile (*parse)(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                        const ProgressFn& progress, const PlaneSpan* planes, const MappedFile* mapped,
                        FrameChoice frame);
    bool series = false;  // may hold a time series
};
constexpr Format kFormats[] = {
    {{".nii", ".nii.gz"},
     [](std::string_view bytes, const std::string& name, const std::filesystem::path&, const ProgressFn& progress,
        const PlaneSpan* planes, const MappedFile* mapped,
        FrameChoice frame) { return parse_nifti(bytes, name, progress, planes, mapped, frame); },
     true},
    {{".nrrd", ".nhdr"}, parse_nrrd, true},
    {{".mha", ".mhd"},
     [](std::string_view bytes, const std::string& name, const std::filesystem::path& dir, const ProgressFn& progress,
        const PlaneSpan* planes, const MappedFile* mapped,
        FrameChoice) { return parse_metaimage(bytes, name, dir, progress, planes, mapped); }},
    {{".tif", ".tiff"},  // and a folder of them (read_folder); --spacing alone goes to parse_tiff (read_file)
     [](std::string_view bytes, const std::string& name, const std::filesystem::path&, const ProgressFn& progress,
        const PlaneSpan* planes, const MappedFile* mapped,
        FrameChoice) { return parse_tiff(bytes, name, nullptr, progress, planes, mapped); }},
};

const Format* format_of(const std::filesystem::path& path, const RawOptions* raw) {
    const std::string file = lower_case(path.filename().string());
    for (const Format& f : kFormats)
        if (ends_with(file, f.endings[0]) || ends_with(file, f.endings[1])) return &f;
    if (!raw || raw->type.empty())
        throw Error(path.string() + ": unknown volume format (expected " + volume_extensions() +
                    ", or raw with --raw-dims and --raw-type)");
    return nullptr;
}

bool is_tiff(const Format* format) { return format && format->endings[0] == ".tif"; }

// --spacing without --raw-dims: a TIFF stack's spacing (RawOptions::spacing_given).
const glm::vec3* spacing_override(const RawOptions* raw) {
    return raw && raw->type.empty() && raw->spacing_given ? &raw->spacing : nullptr;
}

// A folder read as one volume (a TIFF stack), or null when `path` is not a
// folder. Kept apart from the files' table so that other folder formats sit beside it.
std::optional<VolumeFile> read_folder(const std::filesystem::path& path, const RawOptions* raw,
                                      const ProgressFn& progress, const PlaneSpan* planes) {
    std::error_code ec;
    if (!std::filesystem::is_directory(path, ec)) return std::nullopt;
    if (raw && !raw->type.empty()) throw Error(path.string() + ": a folder, not a raw file (--raw-dims)");
    if (tiff_stack_in(path)) return read_tiff_folder(path, spacing_override(raw), progress, planes);
    throw Error(path.string() + ": a folder that holds no .tif or .tiff slices");
}

// A volume other than the first of a format that holds one alone.
void refuse_frame(FrameChoice frame, const std::string& name) {
    if (frame && *frame > 0) (void)pick_frame(1, frame, nullptr, name);
}

// One file by its format (not validated).
VolumeFile read_file(const std::filesystem::path& path, const RawOptions* raw, const ProgressFn& progress,
                     const PlaneSpan* planes, FrameChoice frame) {
    const Format* format = format_of(path, raw);
    const std::string name = path.string();
    if (!format || !format->series) refuse_frame(frame, name);
    if (spacing_override(raw) && !is_tiff(format))
        throw Error(name + ": --spacing without --raw-dims sets a TIFF stack's spacing; this file's header gives its own");
    // Mapped, not read into memory: the samples are copied out of it and
    // its pages handed back as they go (place_samples).
    const MappedFile file(path);
    if (raw && !raw->type.empty()) return parse_raw(file.bytes(), name, *raw, progress, planes, &file);
    if (const glm::vec3* spacing = spacing_override(raw)) return parse_tiff(file.bytes(), name, spacing, progress, planes, &file);
    return format->parse(file.bytes(), name, path.parent_path(), progress, planes, &file, frame);
}

}  // namespace

std::string volume_extensions() {
    std::string list;
    for (const Format& f : kFormats)
        for (std::string_view e : f.endings) list += (list.empty() ? "" : ", ") + std::string(e);
    return list;
}

DataFile map_data_file(const std::string& file, const std::filesystem::path& dir, const std::string& name) {
    const std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : dir / file;
    try {
        return {MappedFile(path), path.string()};
    } catch (const Error& e) {
        throw Error(name + ": its data file: " + e.what());
    }
}

PlaneSpan stored_planes(const SampleLayout& layout, const PlaneSpan* planes, const std::string& name) {
    const std::size_t nz = layout.dims[2];
    if (!planes) return {0, nz};
    if (planes->begin > planes->end || planes->end > nz)
        throw Error(name + ": planes " + std::to_string(planes->begin) + "-" + std::to_string(planes->end) +
                    " asked for, but the grid has " + std::to_string(nz) + " planes");
    return *planes;
}

Volume place_samples(std::string_view data, const SampleLayout& layout, const PlaneSpan* planes,
                     const std::string& name, const ProgressFn& progress, const MappedFile* mapped) {
    const PlaneSpan stored = stored_planes(layout, planes, name);
    const std::size_t plane_samples = layout.dims[0] * layout.dims[1], count = (stored.end - stored.begin) * plane_samples;
    const std::size_t size = stored_size(layout.type);
    // Only these bytes are touched: of a mapped file, only their pages are read.
    const auto* bytes = count ? reinterpret_cast<const unsigned char*>(data.data()) + stored.begin * plane_samples * size
                              : nullptr;  // a header-only read may pass no data at all
    Volume v;  // not Volume::of_type: a span may hold fewer than 2 planes
    v.nx = layout.dims[0], v.ny = layout.dims[1], v.nz = stored.end - stored.begin;
    const auto kept = kept_type(layout.type, layout.scale);
    v.type = kept.value_or(SampleType::f32);
    if (v.type == SampleType::f32) v.samples.resize(count);
    else v.typed.resize(count * size);
    // A mapped file's samples are read with pread (MappedFile::read), never
    // through its pages: a file that shrinks or is rewritten meanwhile is then
    // an error, not a SIGBUS, and reading it holds the volume and a piece of
    // the file, not the whole file beside the volume. In pieces of 8 MiB.
    const bool from_file = mapped && count && mapped->holds({reinterpret_cast<const char*>(bytes), count * size});
    const std::size_t piece = std::max<std::size_t>(1, (std::size_t(8) << 20) / size);
    std::vector<unsigned char> stored_piece(from_file && !kept ? std::min(piece, count) * size : 0);
    for (std::size_t begin = 0; begin < count; begin += piece) {
        const std::size_t n = std::min(piece, count - begin);
        const unsigned char* from = bytes + begin * size;
        const std::string_view part(reinterpret_cast<const char*>(from), n * size);
        if (kept) {
            unsigned char* to = static_cast<unsigned char*>(v.data()) + begin * size;
            if (from_file) mapped->read(part, to, name);
            else std::memcpy(to, from, n * size);
        } else {
            if (from_file) mapped->read(part, stored_piece.data(), name);
            convert_samples(from_file ? stored_piece.data() : from, n, layout.type, layout.big_endian, layout.scale,
                            v.samples.data() + begin, {});
        }
        if (progress) progress(double(begin + n) / double(count));
    }
    if (kept && layout.big_endian != (std::endian::native == std::endian::big)) swap_bytes(v.data(), count, size);
    if (progress) progress(1.0);
    place_in_world(v, layout.frame);
    return v;
}

std::string_view readable(std::string_view data, const MappedFile* file, std::string& copy, const std::string& name) {
    if (!file || !file->holds(data) || data.empty()) return data;
    copy = file->copy(data, name);
    return copy;
}

std::size_t pick_frame(std::size_t frames, FrameChoice frame, const PlaneSpan* planes, const std::string& name) {
    if (frame && *frame >= frames)
        throw Error(name + ": volume " + std::to_string(*frame) + " asked for, but the file holds " +
                    (frames == 1 ? std::string("one volume (it is 3-D): volume 0")
                                 : std::to_string(frames) + " volumes (a time series): 0 to " + std::to_string(frames - 1)));
    if (!frame && frames > 1 && !header_only(planes))
        throw Error(name + ": a time series of " + std::to_string(frames) + " volumes (4-D); choose one with --volume T (0 to " +
                    std::to_string(frames - 1) + "), or --volume all");
    return frame.value_or(0);
}

std::size_t inflate_data(std::string_view compressed, const std::string& name, std::size_t skip,
                         std::size_t data_bytes, std::size_t first, std::size_t last, bool whole,
                         const InflateSink& sink, const ProgressFn& progress) {
    std::size_t limit;
    if (__builtin_add_overflow(whole ? data_bytes : last, skip, &limit) || limit == SIZE_MAX)
        throw Error(name + ": the data's offset plus its size overflows");
    if (whole) ++limit;  // one byte over, to notice data beyond what the header describes
    std::size_t at = 0;  // bytes inflated
    return inflate_to(compressed, limit, name, [&](const char* p, std::size_t n) {
        // The part of [at, at + n) that lies in [skip + first, skip + last).
        const std::size_t from = std::max(at, skip + first), to = std::min(at + n, skip + last);
        if (from < to) sink(p + (from - at), to - from);
        at += n;
    }, progress);
}

VolumeFile volume_file(Volume volume, const SampleLayout& layout, std::string format, std::string frame_source,
                       bool compressed, std::size_t frames) {
    VolumeFile f;
    f.frames = frames;
    f.volume = std::move(volume);
    f.grid = layout.dims;
    f.compressed = compressed;
    f.format = std::move(format);
    f.stored = layout.type;
    f.frame = std::move(frame_source) + ", " + layout.frame.note;
    f.world = layout.frame;
    return f;
}

namespace {

// DICOM (dicom.cpp): a folder of a series, or one file of it; not raw.
bool dicom_input(const std::filesystem::path& path, const RawOptions* raw) {
    if ((raw && !raw->type.empty()) || !is_dicom_path(path)) return false;
    if (spacing_override(raw))
        throw Error(path.string() + ": --spacing without --raw-dims sets a TIFF stack's spacing; a DICOM series gives its own");
    return true;
}

}  // namespace

VolumeFile read_volume_file(const std::filesystem::path& path, const RawOptions* raw, const ProgressFn& progress,
                            std::string_view series, FrameChoice frame) {
    if (dicom_input(path, raw)) {
        refuse_frame(frame, path.string());
        VolumeFile result = read_dicom_series(path, series, progress);
        result.volume.validate(path.string());
        return result;
    }
    std::optional<VolumeFile> folder;
    if (std::error_code ec; std::filesystem::is_directory(path, ec)) refuse_frame(frame, path.string());
    folder = read_folder(path, raw, progress, nullptr);
    VolumeFile result = folder ? std::move(*folder) : read_file(path, raw, progress, nullptr, frame);
    result.volume.validate(path.string());
    return result;
}

VolumeFile read_volume_planes(const std::filesystem::path& path, const RawOptions* raw, PlaneSpan planes,
                              std::string_view series, FrameChoice frame) {
    if (dicom_input(path, raw)) {
        refuse_frame(frame, path.string());
        return read_dicom_series(path, series, {}, &planes);
    }
    if (std::error_code ec; std::filesystem::is_directory(path, ec)) refuse_frame(frame, path.string());
    std::optional<VolumeFile> folder = read_folder(path, raw, {}, &planes);
    return folder ? std::move(*folder) : read_file(path, raw, {}, &planes, frame);
}

Volume read_volume(const std::filesystem::path& path, const RawOptions* raw, FrameChoice frame) {
    return read_volume_file(path, raw, {}, {}, frame).volume;
}

}  // namespace vkiso::io
