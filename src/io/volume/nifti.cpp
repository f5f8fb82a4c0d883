// NIfTI-1 and NIfTI-2 (https://nifti.nimh.nih.gov/nifti-1, nifti-2), single
// .nii files, gzipped or not, in either byte order.
//
// World coordinates: the sform when sform_code > 0, else the qform when
// qform_code > 0, else pixdim as nibabel reads it (x to the left, the grid
// centred at 0); the precedence nibabel uses. The world frame is therefore
// NIfTI's RAS+ mm, and every vertex lies where nibabel's affine puts it.
#include <io/file_bytes.hpp>
#include "volume_formats.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>

namespace vkiso::io {

namespace {

// Reads numbers at byte offsets of a header in its own byte order.
struct Header {
    std::string_view bytes;
    bool swap;

    template <typename T>
    T get(std::size_t offset) const {
        unsigned char b[sizeof(T)];
        std::memcpy(b, bytes.data() + offset, sizeof(T));
        if (swap) std::reverse(b, b + sizeof(T));
        T v;
        std::memcpy(&v, b, sizeof(T));
        return v;
    }
};

std::optional<StoredType> nifti_type(int code) {
    switch (code) {
    case 2: return StoredType::u8;
    case 4: return StoredType::i16;
    case 8: return StoredType::i32;
    case 16: return StoredType::f32;
    case 64: return StoredType::f64;
    case 256: return StoredType::i8;
    case 512: return StoredType::u16;
    case 768: return StoredType::u32;
    default: return std::nullopt;
    }
}

// The fields vkiso uses, from either version.
struct Fields {
    int version = 1;
    std::int64_t dim[8]{};
    int datatype = 0;
    double pixdim[8]{};
    std::int64_t vox_offset = 0;
    double slope = 0, inter = 0;
    int qform_code = 0, sform_code = 0;
    double quatern[3]{}, qoffset[3]{};
    double srow[3][4]{};
};

Fields read_fields(std::string_view bytes, const std::string& name) {
    if (bytes.size() < 4) throw Error(name + ": truncated: too short for a NIfTI header");
    std::int32_t size;
    std::memcpy(&size, bytes.data(), 4);
    const std::int32_t swapped = std::int32_t(__builtin_bswap32(std::uint32_t(size)));
    Fields f;
    bool swap = false;
    if (size == 348 || swapped == 348) {
        f.version = 1;
        swap = size != 348;
    } else if (size == 540 || swapped == 540) {
        f.version = 2;
        swap = size != 540;
    } else {
        throw Error(name + ": not a NIfTI file (sizeof_hdr is neither 348 nor 540)");
    }
    const std::size_t header = f.version == 1 ? 348 : 540;
    if (bytes.size() < header) throw Error(name + ": truncated: the NIfTI header is cut short");
    const Header h{bytes, swap};
    if (f.version == 1) {
        const std::string_view magic = bytes.substr(344, 4);
        if (magic == std::string_view("ni1\0", 4))
            throw Error(name + ": a NIfTI .hdr/.img pair header; only single-file .nii is supported");
        if (magic != std::string_view("n+1\0", 4)) throw Error(name + ": bad NIfTI-1 magic (expected \"n+1\")");
        for (int d = 0; d < 8; ++d) f.dim[d] = h.get<std::int16_t>(40 + 2 * d);
        f.datatype = h.get<std::int16_t>(70);
        for (int d = 0; d < 8; ++d) f.pixdim[d] = h.get<float>(76 + 4 * d);
        const float vox = h.get<float>(108);
        if (!(vox >= 0 && vox < 1e15f)) throw Error(name + ": bad vox_offset");
        f.vox_offset = std::int64_t(vox);
        f.slope = h.get<float>(112);
        f.inter = h.get<float>(116);
        f.qform_code = h.get<std::int16_t>(252);
        f.sform_code = h.get<std::int16_t>(254);
        for (int q = 0; q < 3; ++q) f.quatern[q] = h.get<float>(256 + 4 * q);
        for (int q = 0; q < 3; ++q) f.qoffset[q] = h.get<float>(268 + 4 * q);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) f.srow[r][c] = h.get<float>(280 + 16 * r + 4 * c);
    } else {
        const std::string_view magic = bytes.substr(4, 8);
        if (magic.substr(0, 4) == std::string_view("ni2\0", 4))
            throw Error(name + ": a NIfTI .hdr/.img pair header; only single-file .nii is supported");
        if (magic.substr(0, 4) != std::string_view("n+2\0", 4)) throw Error(name + ": bad NIfTI-2 magic (expected \"n+2\")");
        f.datatype = h.get<std::int16_t>(12);
        for (int d = 0; d < 8; ++d) f.dim[d] = h.get<std::int64_t>(16 + 8 * d);
        for (int d = 0; d < 8; ++d) f.pixdim[d] = h.get<double>(104 + 8 * d);
        f.vox_offset = h.get<std::int64_t>(168);
        f.slope = h.get<double>(176);
        f.inter = h.get<double>(184);
        f.qform_code = h.get<std::int32_t>(344);
        f.sform_code = h.get<std::int32_t>(348);
        for (int q = 0; q < 3; ++q) f.quatern[q] = h.get<double>(352 + 8 * q);
        for (int q = 0; q < 3; ++q) f.qoffset[q] = h.get<double>(376 + 8 * q);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) f.srow[r][c] = h.get<double>(400 + 32 * r + 8 * c);
    }
    if (f.vox_offset < std::int64_t(header)) throw Error(name + ": vox_offset " + std::to_string(f.vox_offset) +
                                                        " lies inside the header");
    return f;
}

// The qform's rotation from its quaternion (b, c, d), columns scaled by the
// voxel size, the third by qfac (pixdim[0], -1 or 1). The flip is qfac's
// alone: pixdim's signs are ignored, its magnitudes are the voxel size (as
// nibabel, which takes a negative pixdim[1-3] for a damaged header and uses
// its absolute value).
std::array<std::array<double, 3>, 3> qform_axes(const Fields& f) {
    const double b = f.quatern[0], c = f.quatern[1], d = f.quatern[2];
    const double a = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
    const double r[3][3] = {{a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
                            {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
                            {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}};
    const double qfac = f.pixdim[0] < 0 ? -1.0 : 1.0;
    const double scale[3] = {std::abs(f.pixdim[1]), std::abs(f.pixdim[2]), std::abs(f.pixdim[3]) * qfac};
    std::array<std::array<double, 3>, 3> axes{};
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) axes[col][row] = r[row][col] * scale[col];
    return axes;
}

// Volume `frame` of a gzipped file's samples (each volume `frame_bytes`, the
// file `frames` of them), inflated straight into a volume of their own type
// (kept_type), so its samples are never held twice; only the file planes
// `keep` are kept. The stream is inflated up to that volume's end, and for
// the last volume (a 3-D file's one) on to its end, so that data short of or
// beyond what the header describes is refused as parse_nifti refuses it in a
// plain file. The storage is reserved up front (address space, not memory)
// and grows as the stream delivers, so a header that claims more than the
// stream holds costs no memory.
Volume inflate_samples(std::string_view compressed, const std::string& name, const Fields& f, const SampleLayout& layout,
                       SampleType type, std::size_t frame_bytes, std::size_t frame, std::size_t frames, PlaneSpan keep,
                       const ProgressFn& progress) {
    const std::size_t vox = std::size_t(f.vox_offset);
    const std::size_t data_bytes = frame_bytes * frames;  // checked by the caller
    const std::size_t plane_bytes = layout.dims[0] * layout.dims[1] * sample_size(type);
    const std::size_t base = frame * frame_bytes;
    const std::size_t first = base + keep.begin * plane_bytes, last = base + keep.end * plane_bytes;  // of the data
    Volume v;
    v.nx = layout.dims[0], v.ny = layout.dims[1], v.nz = keep.end - keep.begin;
    v.type = type;
    const bool f32 = type == SampleType::f32;
    // Room for what the header describes, but never more than the stream can
    // inflate to (deflate gives at most 1032 bytes a byte): a small file
    // that claims a huge grid is refused when its data runs out, without
    // first asking for the huge grid's memory.
    const std::size_t room = std::min(last - first, compressed.size() > SIZE_MAX / 1032 ? SIZE_MAX : compressed.size() * 1032);
    if (f32) v.samples.reserve(room / sizeof(float));
    else v.typed.reserve(room);
    std::size_t stored = 0;
    const bool whole = frame + 1 == frames;
    const std::size_t inflated = inflate_data(compressed, name, vox, data_bytes, first, last, whole,
                                              [&](const char* p, std::size_t n) {
        if (f32) v.samples.resize((stored + n + sizeof(float) - 1) / sizeof(float));
        else v.typed.resize(stored + n);
        std::memcpy(reinterpret_cast<char*>(v.data()) + stored, p, n);
        stored += n;
    }, progress);
    if (inflated < vox)
        throw Error(name + ": truncated: vox_offset " + std::to_string(f.vox_offset) + " lies beyond the file's " +
                    std::to_string(inflated) + " bytes");
    if (whole || inflated < vox + last) require_data_size(inflated - vox, data_bytes, name);
    return v;
}

// The stored bytes of volume `frame` of a gzipped file, for samples that are
// converted (not kept_type): that volume's alone, however many the file holds.
std::string inflate_frame(std::string_view compressed, const std::string& name, const Fields& f,
                          std::size_t frame_bytes, std::size_t frame, std::size_t frames, const ProgressFn& progress) {
    const std::size_t vox = std::size_t(f.vox_offset);
    const std::size_t first = frame * frame_bytes, last = first + frame_bytes;
    std::string out;
    const bool whole = frame + 1 == frames;
    const std::size_t inflated = inflate_data(compressed, name, vox, frame_bytes * frames, first, last, whole,
                                              [&](const char* p, std::size_t n) { out.append(p, n); }, progress);
    if (inflated < vox)
        throw Error(name + ": truncated: vox_offset " + std::to_string(f.vox_offset) + " lies beyond the file's " +
                    std::to_string(inflated) + " bytes");
    if (whole || inflated < vox + last) require_data_size(inflated - vox, frame_bytes * frames, name);
    return out;
}

}  // namespace

VolumeFile parse_nifti(std::string_view bytes, const std::string& name, const ProgressFn& progress,
                       const PlaneSpan* planes, const MappedFile* mapped, FrameChoice frame) {
    // A gzipped file's header first, to learn how much data to expect.
    const bool gzip = is_gzip(bytes);
    // (From the head a MappedFile holds in memory: a header needs far less.)
    const std::string head = gzip ? inflate(bytes.substr(0, MappedFile::kHeadBytes), 540, name) : std::string();
    const Fields f = read_fields(gzip ? std::string_view(head) : bytes, name);
    const auto type = nifti_type(f.datatype);
    if (!type) throw Error(name + ": unsupported NIfTI datatype " + std::to_string(f.datatype) +
                           " (supported: u8, i8, u16, i16, u32, i32, f32, f64)");
    if (f.dim[0] < 3 || f.dim[0] > 7) throw Error(name + ": dim[0] is " + std::to_string(f.dim[0]) +
                                                  "; a 3-D volume needs 3, a time series 4 (or more with the extra axes of size 1)");
    // A time series (dim[4] volumes, one after another); dims 5 to 7 (a
    // vector or matrix per voxel, say) are refused.
    for (int d = 5; d <= f.dim[0]; ++d)
        if (f.dim[d] != 1)
            throw Error(name + ": dim[" + std::to_string(d) + "] is " + std::to_string(f.dim[d]) +
                        "; only dims 1-3 (space) and dim[4] (a time series) may exceed 1");
    if (f.dim[0] >= 4 && f.dim[4] < 1)
        throw Error(name + ": dim[4] is " + std::to_string(f.dim[4]) + "; a time series needs at least 1 volume");
    const std::size_t frames = f.dim[0] >= 4 ? std::size_t(f.dim[4]) : 1;
    for (int d = 1; d <= 3; ++d)
        if (f.dim[d] < 2)
            throw Error(name + ": axis " + "xyz"[d - 1] + " has " + std::to_string(f.dim[d]) +
                        " sample(s); every axis needs at least 2");
    SampleLayout layout;
    layout.dims = {std::size_t(f.dim[1]), std::size_t(f.dim[2]), std::size_t(f.dim[3])};
    layout.type = *type;
    // The standard: scl_slope 0 (or not finite) means "no scaling". A valid
    // slope with a NaN or infinite intercept is a damaged header: refused, as
    // nibabel refuses it (nifti1_io would zero the intercept; guessing could
    // shift every value without a word).
    if (std::isfinite(f.slope) && f.slope != 0) {
        if (!std::isfinite(f.inter))
        {
            char slope[32];
            std::snprintf(slope, sizeof slope, "%g", f.slope);
            throw Error(name + ": scl_inter is " + (std::isnan(f.inter) ? "NaN" : "infinite") + " while scl_slope is " +
                        slope + " (a scaled file needs a finite intercept)");
        }
        layout.scale = {f.slope, f.inter};
    }
    const Extent extent =
        checked_extent(layout.dims, *type, name, layout.scale, held_planes(planes));
    const std::size_t t = pick_frame(frames, frame, planes, name);
    std::size_t data_bytes;  // every volume's
    if (__builtin_mul_overflow(extent.bytes, frames, &data_bytes) ||
        __builtin_add_overflow(data_bytes, std::size_t(f.vox_offset), &data_bytes) || data_bytes == SIZE_MAX)
        throw Error(name + ": vox_offset plus the data size overflows");
    data_bytes -= std::size_t(f.vox_offset);
    const std::int32_t first = [&] { std::int32_t s; std::memcpy(&s, (gzip ? head.data() : bytes.data()), 4); return s; }();
    layout.big_endian = (first == 348 || first == 540) == (std::endian::native == std::endian::big);

    std::array<std::array<double, 3>, 3> axes{};
    std::array<double, 3> origin{};
    std::string source;
    FrameField field{name, "sform (srow_x, srow_y, srow_z)", "column"};
    if (f.sform_code > 0) {
        for (int col = 0; col < 3; ++col)
            for (int row = 0; row < 3; ++row) axes[col][row] = f.srow[row][col];
        origin = {f.srow[0][3], f.srow[1][3], f.srow[2][3]};
        source = "sform (code " + std::to_string(f.sform_code) + ")";
    } else if (f.qform_code > 0) {
        axes = qform_axes(f);
        origin = {f.qoffset[0], f.qoffset[1], f.qoffset[2]};
        source = "qform (code " + std::to_string(f.qform_code) + ")";
        field = {name, "qform (quatern_b/c/d, pixdim)", "column"};
    } else {
        // nibabel's fallback (its header's base affine, Analyze's
        // convention): radiological, x stepping to the left, the grid's
        // centre at the origin.
        for (int a = 0; a < 3; ++a) {
            const double step = (a == 0 ? -1.0 : 1.0) * std::abs(f.pixdim[a + 1]);
            axes[a][a] = step;
            origin[a] = -step * double(layout.dims[a] - 1) / 2.0;
        }
        source = "pixdim (no qform or sform): x to the left, centred, as nibabel";
        field = {name, "pixdim", "pixdim"};
    }
    for (int a = 0; a < 3; ++a)
        for (int w = 0; w < 3; ++w)
            if (!std::isfinite(axes[a][w])) throw Error(name + ": the NIfTI " + source + " is not finite");
    layout.frame = world_frame(axes, origin, field);

    const std::string format = f.version == 1 ? "NIfTI-1" : "NIfTI-2";
    if (gzip && header_only(planes)) {
        VolumeFile header = volume_file(place_samples({}, layout, planes, name, {}), layout, format, source, gzip, frames);
        const std::size_t vox = std::size_t(f.vox_offset);
        header.inflated = VolumeFile::StoredSamples{vox + t * extent.bytes, vox, data_bytes, t + 1 == frames,
                                               layout.type, layout.big_endian, layout.scale};
        return header;
    }
    Volume volume;
    const auto kept = kept_type(*type, layout.scale);
    std::string compressed;
    if (gzip) bytes = readable(bytes, mapped, compressed, name);
    if (gzip && kept) {
        volume = inflate_samples(bytes, name, f, layout, *kept, extent.bytes, t, frames,
                                 stored_planes(layout, planes, name), progress);
        if (layout.big_endian != (std::endian::native == std::endian::big))
            swap_bytes(volume.data(), volume.size(), sample_size(*kept));
        place_in_world(volume, layout.frame);
    } else if (gzip) {
        const std::string stored = inflate_frame(bytes, name, f, extent.bytes, t, frames, progress);
        volume = place_samples(stored, layout, planes, name, {}, nullptr);
    } else {
        if (std::uint64_t(f.vox_offset) > bytes.size())
            throw Error(name + ": truncated: vox_offset " + std::to_string(f.vox_offset) + " lies beyond the file's " +
                        std::to_string(bytes.size()) + " bytes");
        const std::string_view data = bytes.substr(std::size_t(f.vox_offset));
        require_data_size(data.size(), data_bytes, name);
        volume = place_samples(data.substr(t * extent.bytes, extent.bytes), layout, planes, name, {}, mapped);
    }
    if (progress) progress(1.0);
    VolumeFile file = volume_file(std::move(volume), layout, format, source, gzip, frames);
    if (!gzip && header_only(planes))
        file.by_offset = VolumeFile::StoredSamples{std::size_t(f.vox_offset) + t * extent.bytes, std::size_t(f.vox_offset),
                                                   data_bytes, t + 1 == frames, layout.type, layout.big_endian, layout.scale};
    return file;
}

}  // namespace vkiso::io
