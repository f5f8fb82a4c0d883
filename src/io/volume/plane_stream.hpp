// A volume file read forward, a few planes at a time, for an extraction whose
// memory is bounded (docs/streaming.md): uncompressed samples (raw, .nii,
// NRRD and MetaImage raw encoding, TIFF) are read by offset, only the planes
// asked for; a gzipped NIfTI file is inflated once, forward, as the planes
// are asked for. Samples come in their in-memory type (kept_type, else f32)
// and the machine's byte order, as read_volume_file gives them.
#pragma once

#include "volume_readers.hpp"

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace vkiso::io {

class InflateReader;
class MappedFile;

class PlaneStream {
public:
    // Reads the header (read_volume_planes with no planes: every check of
    // it). Throws vkiso::Error naming the file for a compressed stream that
    // is not a gzipped NIfTI file's (NRRD gzip encoding, MetaImage zlib),
    // which cannot be read forward yet.
    PlaneStream(const std::filesystem::path& path, const RawOptions* raw, std::string_view series, FrameChoice frame);
    ~PlaneStream();
    PlaneStream(const PlaneStream&) = delete;
    PlaneStream& operator=(const PlaneStream&) = delete;

    // The header-only read: grid, type, frame, format (no samples).
    const VolumeFile& header() const { return header_; }
    // Bytes of one plane in memory.
    std::size_t plane_bytes() const { return plane_bytes_; }
    // Planes read so far: the next read starts at this plane.
    std::size_t next_plane() const { return next_; }
    // Reads the next `count` planes into `dest` (count * plane_bytes()
    // bytes). A raw or uncompressed NIfTI file is read straight into `dest`
    // (samples that are converted, through pieces of 256 KiB); other formats
    // through read_volume_planes, in pieces of at most `piece_bytes` (at
    // least one plane): that is all it holds besides `dest`. Past the
    // grid's last plane, or a stream that ends short or runs on past the
    // data the header describes, throws vkiso::Error with read_volume_file's
    // message.
    void read(std::size_t count, void* dest, std::size_t piece_bytes = std::size_t(8) << 20);
    // Asks for the next `count` planes to be read ahead into the page cache
    // while the caller works (a raw or uncompressed NIfTI file; elsewhere
    // nothing): a hint, which costs no memory of this process.
    void read_ahead(std::size_t count) const;
    // How the planes are had, for --json: "by offset" or "a gzip stream, inflated once, forward".
    std::string reading() const;

private:
    void read_inflated(std::size_t count, void* dest);
    void read_by_offset(std::size_t count, void* dest);
    std::filesystem::path path_;
    std::string name_;
    RawOptions raw_;
    bool raw_given_ = false;
    std::string series_;
    FrameChoice frame_;
    VolumeFile header_;
    std::size_t plane_bytes_ = 0, next_ = 0;
    std::unique_ptr<InflateReader> inflate_;
    std::unique_ptr<MappedFile> file_;  // a raw or uncompressed NIfTI file, read with pread
};

}  // namespace vkiso::io
