// From a file's index-to-world mapping to vkiso's grid (SPEC §1), whose world
// position is origin + spacing * (i, j, k) with positive spacing.
//
// The rule, the same for every format:
// - singular (an axis's step is zero or not finite, two steps are parallel,
//   or the three lie in one plane): refused, naming the header field, since
//   no grid of points can be placed by such a frame;
// - axis-aligned (each index axis steps along its own world axis): used
//   exactly; an axis that steps backwards (negative direction, common in
//   RAS/LPS files) is flipped in memory so its spacing is positive and every
//   sample keeps its world position;
// - anything else (rotated, axes permuted, sheared): the spacing is each index
//   axis's step length, the origin the world position of sample (0, 0, 0),
//   and the rotation (and shear) is dropped; the note says so, and so does
//   `vkiso extract` (issue 28 will apply the whole matrix to the mesh).
#pragma once

#include <vkiso/vkiso.hpp>

#include <array>
#include <cstddef>
#include <string>

namespace vkiso::io {

// The rule's outcome for one grid, decided from the header alone, so that a
// reader of some planes knows which of the file's planes they are.
struct WorldFrame {
    glm::vec3 spacing{1.0f}, origin{0.0f};
    std::array<bool, 3> flipped{};  // the axis's samples are reversed in memory
    // The file's own index-to-world matrix (row-major, last row 0 0 0 1), as
    // the header gives it, before any flip.
    std::array<std::array<double, 4>, 4> matrix{};
    bool exact = true;  // the matrix is applied exactly; false: its rotation or shear was dropped
    std::string note;   // how the frame was applied, for `vkiso info` and `extract`
};

// Where a frame came from, for the error that refuses a singular one: the
// file, its header field and what that field lists ("vector": NRRD's space
// directions; "column": a NIfTI sform; ...), each an index axis's step.
struct FrameField {
    std::string file;
    std::string field;
    std::string part = "vector";
};

// axes[a] is the world step from sample index a to a+1 (a column of the
// affine); origin the world position of sample (0, 0, 0); dims the grid's
// samples per axis. Throws vkiso::Error "FILE: FIELD: ... (singular frame)"
// when the steps are not finite or do not span three dimensions.
WorldFrame world_frame(const std::array<std::array<double, 3>, 3>& axes, const std::array<double, 3>& origin,
                       const std::array<std::size_t, 3>& dims, const FrameField& from);

// Gives `volume` the frame's spacing and origin and reverses its samples
// along the flipped axes. `volume` holds its samples in file order; along z
// it may hold only some planes (their mirror image in the file when z is
// flipped), and the spacing and origin are still the whole grid's.
void place_in_world(Volume& volume, const WorldFrame& frame);

}  // namespace vkiso::io
