#include "plane_stream.hpp"

#include <io/file_bytes.hpp>

#include <algorithm>
#include <bit>
#include <cstring>
#include <vector>

namespace vkiso::io {

PlaneStream::PlaneStream(const std::filesystem::path& path, const RawOptions* raw, std::string_view series,
                         FrameChoice frame)
    : path_(path), name_(path.string()), raw_given_(raw != nullptr), series_(series), frame_(frame) {
    if (raw) raw_ = *raw;
    header_ = read_volume_planes(path_, raw, {}, series_, frame_);
    (void)pick_frame(header_.frames, frame_, nullptr, name_);  // a time series needs --volume T
    plane_bytes_ = header_.grid[0] * header_.grid[1] * sample_size(header_.volume.type);
    if (header_.by_offset && !header_.compressed) {
        file_ = std::make_unique<MappedFile>(path_);
        if (file_->bytes().size() < header_.by_offset->data_begin + header_.by_offset->data_bytes)
            require_data_size(file_->bytes().size() - std::min(file_->bytes().size(), header_.by_offset->data_begin),
                              header_.by_offset->data_bytes, name_);
    }
    if (header_.compressed) {
        if (!header_.inflated)
            throw Error(name_ + ": a " + header_.format +
                        " file whose samples are compressed cannot be streamed yet (only a gzipped NIfTI file is): "
                        "store it uncompressed (raw encoding), or leave out --memory-limit to read it whole");
        inflate_ = std::make_unique<InflateReader>(path_, name_);
        // The header and any volumes before the chosen one, thrown away.
        const std::size_t skip = header_.inflated->offset;
        if (inflate_->read(nullptr, skip) < skip)
            throw Error(name_ + ": truncated: vox_offset " + std::to_string(header_.inflated->data_begin) +
                        " lies beyond the file's " + std::to_string(inflate_->position()) + " bytes");
    }
}

PlaneStream::~PlaneStream() = default;

std::string PlaneStream::reading() const {
    return inflate_ ? "a gzip stream, inflated once, forward" : "by offset, a slab of planes at a time";
}

void PlaneStream::read(std::size_t count, void* dest, std::size_t piece_bytes) {
    const std::size_t nz = header_.grid[2];
    if (count > nz - next_)
        throw Error(name_ + ": planes " + std::to_string(next_) + "-" + std::to_string(next_ + count) +
                    " asked for, but the grid has " + std::to_string(nz) + " planes");
    if (inflate_) return read_inflated(count, dest);
    if (file_) return read_by_offset(count, dest);
    const std::size_t per_piece = std::max<std::size_t>(1, piece_bytes / std::max<std::size_t>(1, plane_bytes_));
    auto* out = static_cast<unsigned char*>(dest);
    for (std::size_t done = 0; done < count;) {
        const std::size_t n = std::min(per_piece, count - done);
        const Volume v = read_volume_planes(path_, raw_given_ ? &raw_ : nullptr, {next_, next_ + n}, series_, frame_).volume;
        std::memcpy(out + done * plane_bytes_, v.data(), n * plane_bytes_);
        done += n, next_ += n;
    }
}

void PlaneStream::read_ahead(std::size_t count) const {
    if (!file_) return;
    const VolumeFile::StoredSamples& at = *header_.by_offset;
    const std::size_t plane = header_.grid[0] * header_.grid[1] * stored_size(at.type);
    count = std::min(count, header_.grid[2] - next_);
    const std::string_view bytes = file_->bytes();
    const std::size_t first = at.offset + next_ * plane;
    if (count && first < bytes.size()) file_->will_need(bytes.substr(first, count * plane));
}

void PlaneStream::read_by_offset(std::size_t count, void* dest) {
    const VolumeFile::StoredSamples& at = *header_.by_offset;
    const std::size_t plane_samples = header_.grid[0] * header_.grid[1], stored = stored_size(at.type);
    const std::size_t first = at.offset + next_ * plane_samples * stored, samples = count * plane_samples;
    const std::string_view bytes = file_->bytes();
    if (kept_type(at.type, at.scale)) {
        file_->read(bytes.substr(first, samples * stored), dest, name_);
        if (at.big_endian != (std::endian::native == std::endian::big)) swap_bytes(dest, samples, stored);
    } else {
        std::vector<unsigned char> piece(std::min<std::size_t>(samples, std::size_t(1) << 16) * stored);
        auto* out = static_cast<float*>(dest);
        for (std::size_t done = 0; done < samples;) {
            const std::size_t n = std::min(samples - done, piece.size() / stored);
            file_->read(bytes.substr(first + done * stored, n * stored), piece.data(), name_);
            convert_samples(piece.data(), n, at.type, at.big_endian, at.scale, out + done, {});
            done += n;
        }
    }
    next_ += count;
}

void PlaneStream::read_inflated(std::size_t count, void* dest) {
    const VolumeFile::StoredSamples& at = *header_.inflated;
    const std::size_t samples = count * header_.grid[0] * header_.grid[1];
    const std::size_t stored = stored_size(at.type);
    const auto kept = kept_type(at.type, at.scale);
    const auto short_or_long = [&](std::size_t inflated) {
        require_data_size(inflated - at.data_begin, at.data_bytes, name_);
        throw Error(name_ + ": compressed data is truncated");  // not reached: the sizes differ
    };
    if (kept) {
        const std::size_t bytes = samples * stored;
        if (inflate_->read(dest, bytes) < bytes) short_or_long(inflate_->position());
        if (at.big_endian != (std::endian::native == std::endian::big)) swap_bytes(dest, samples, stored);
    } else {
        // Converted to f32 a piece at a time, through a small buffer.
        std::vector<unsigned char> piece(std::min<std::size_t>(samples, std::size_t(1) << 18) * stored);
        auto* out = static_cast<float*>(dest);
        for (std::size_t done = 0; done < samples;) {
            const std::size_t n = std::min(samples - done, piece.size() / stored);
            if (inflate_->read(piece.data(), n * stored) < n * stored) short_or_long(inflate_->position());
            convert_samples(piece.data(), n, at.type, at.big_endian, at.scale, out + done, {});
            done += n;
        }
    }
    next_ += count;
    // After the file's last volume, the stream must end: one byte more is data
    // the header does not describe, refused as read_volume_file refuses it.
    if (next_ == header_.grid[2] && at.last) {
        unsigned char extra;
        if (inflate_->read(&extra, 1) == 1) short_or_long(inflate_->position());
    }
}

}  // namespace vkiso::io
