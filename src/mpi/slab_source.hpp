// Where a rank's sample planes come from: a paper object, sampled plane by
// plane; or a volume file through the one-machine readers, so every format
// and every world-frame rule is exactly vkiso extract's. Uncompressed
// samples (raw, .nii, NRRD and MetaImage) are read by offset, only the
// planes asked for; a gzip or zlib stream is decoded by each rank, which
// keeps its planes.
#pragma once

#include "slabs.hpp"

#include <io/volume/volume_readers.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>

namespace vkiso::mpi {

// FNV-1a over 64 bits: enough to tell apart copies that should be one (a
// stale file on one node), not a defence against a forged one.
class Digest {
public:
    Digest& bytes(const void* data, std::size_t size) {
        for (std::size_t i = 0; i < size; ++i) hash_ = (hash_ ^ static_cast<const unsigned char*>(data)[i]) * 0x100000001b3ull;
        return *this;
    }
    template <class T>
    Digest& value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        return bytes(&v, sizeof v);
    }
    Digest& text(const std::string& s) { return value(s.size()).bytes(s.data(), s.size()); }
    std::uint64_t get() const { return hash_; }

private:
    std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

// What every rank must read alike, as digests the ranks compare before any
// work (main.cpp): the grid and its frame as the header gives them; the
// file's size; and a sample of its bytes (the file's first and last 64 KiB,
// and the samples of the grid's first, middle and last planes, which reach
// a detached data file). An object's are its grid's.
struct InputDigest {
    std::uint64_t grid = 0, size = 0, bytes = 0;
};

class SlabSource {
public:
    virtual ~SlabSource() = default;
    virtual std::array<std::size_t, 3> dims() const = 0;
    // Planes `planes` of the grid as a volume of their own (spacing and
    // origin the grid's; VolumeView::first_plane = planes.begin places it).
    virtual Volume planes(PlaneRange planes) const = 0;
    // How the planes are had, for --json: "by offset", "sampled", ...
    virtual std::string reading() const = 0;
    virtual InputDigest digest() const = 0;
    // A file's frame as its header gives it (RAS); none for an object.
    virtual const io::WorldFrame* world() const { return nullptr; }
};

// Exactly one of `file` and `object` is given; `raw` describes a raw file
// (its type empty otherwise). Errors are vkiso extract's.
// `series` and `frame` choose a DICOM series and a time series' volume, as
// vkiso extract's --series and --volume T.
std::unique_ptr<SlabSource> open_source(const std::string& file, const std::string& object, const std::string& grid,
                                        const io::RawOptions& raw, const std::string& series = {},
                                        io::FrameChoice frame = {});

}  // namespace vkiso::mpi
