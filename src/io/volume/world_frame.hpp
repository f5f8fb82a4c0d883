// From a file's index-to-world mapping to a volume's frame (docs/frames.md).
//
// Every reader gives its header's matrix in RAS+ millimetres, the
// convention of NIfTI, FreeSurfer and nibabel (an LPS header, as DICOM, ITK
// and most NRRD files write, has its x and y rows negated first). The
// samples stay as stored and the matrix goes whole to the volume
// (Volume::set_index_to_world): the surface is extracted on the grid and
// mapped afterwards, so a file's frame (flipped, permuted, oblique, sheared)
// never changes the surface, only where it lies.
//
// A singular frame (an axis's step is zero or not finite, two steps are
// parallel, or the three lie in one plane) is refused, naming the header
// field, since no grid of points can be placed by it.
#pragma once

#include <vkiso/vkiso.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace vkiso::io {

// A file's frame, decided from the header alone, so that a reader of some
// planes places them as the whole grid places them.
struct WorldFrame {
    // Index to world, RAS+ (row-major, last row 0 0 0 1).
    std::array<std::array<double, 4>, 4> matrix{};
    std::string orientation;  // the world direction each index axis steps in, e.g. "RAS", "LIA" (orientation_code)
    std::string note;         // what kind of frame, e.g. "LIA, permuted axes", for `vkiso info` and `extract`
};

// Where a frame came from, for the error that refuses a singular one: the
// file, its header field and what that field lists ("vector": NRRD's space
// directions; "column": a NIfTI sform; ...), each an index axis's step.
struct FrameField {
    std::string file;
    std::string field;
    std::string part = "vector";
};

// axes[a] is the RAS world step from sample index a to a+1 (a column of the
// affine); origin the world position of sample (0, 0, 0). Throws
// vkiso::Error "FILE: FIELD: ... (singular frame)" when the steps are not
// finite or do not span three dimensions.
WorldFrame world_frame(const std::array<std::array<double, 3>, 3>& axes, const std::array<double, 3>& origin,
                       const FrameField& from);

// Negates the x and y of every step and of the origin: LPS (DICOM, ITK)
// to RAS, and back.
void flip_lps_ras(std::array<std::array<double, 3>, 3>& axes, std::array<double, 3>& origin);

// The three letters naming, for each index axis, the world direction it
// mostly steps in (R/L for +x/-x, A/P for +y/-y, S/I for +z/-z), as
// nibabel's aff2axcodes: each axis takes its largest component among the
// world axes no earlier index axis took.
std::string orientation_code(const std::array<std::array<double, 4>, 4>& matrix);

// The frame as a glm matrix (column-major), for Volume::set_index_to_world.
glm::dmat4 to_glm(const std::array<std::array<double, 4>, 4>& matrix);
std::array<std::array<double, 4>, 4> from_glm(const glm::dmat4& matrix);

// Gives `volume` the frame. `volume` holds its samples in file order; along
// z it may hold only some planes, and the frame is still the whole grid's.
void place_in_world(Volume& volume, const WorldFrame& frame);

}  // namespace vkiso::io
