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
#include <memory>
#include <string>
#include <utility>

namespace vkiso::mpi {

class SlabSource {
public:
    virtual ~SlabSource() = default;
    virtual std::array<std::size_t, 3> dims() const = 0;
    // Planes `planes` of the grid as a volume of their own (spacing and
    // origin the grid's; VolumeView::first_plane = planes.begin places it).
    virtual Volume planes(PlaneRange planes) const = 0;
    // How the planes are had, for --json: "by offset", "sampled", ...
    virtual std::string reading() const = 0;
};

// Exactly one of `file` and `object` is given; `raw` describes a raw file
// (its type empty otherwise). Errors are vkiso extract's.
std::unique_ptr<SlabSource> open_source(const std::string& file, const std::string& object, const std::string& grid,
                                        const io::RawOptions& raw);

}  // namespace vkiso::mpi
