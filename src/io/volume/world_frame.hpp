// From a file's index-to-world mapping to vkiso's grid (SPEC §1), whose world
// position is origin + spacing * (i, j, k) with positive spacing.
//
// The rule, the same for every format:
// - axis-aligned (each index axis steps along its own world axis): used
//   exactly; an axis that steps backwards (negative direction, common in
//   RAS/LPS files) is flipped in memory so its spacing is positive and every
//   sample keeps its world position;
// - anything else (rotated, sheared, axes permuted): the spacing is each index
//   axis's step length, the origin the world position of sample (0, 0, 0),
//   and the rotation is dropped; the note says so.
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
    std::string note;               // how the frame was applied, for `vkiso info`
};

// axes[a] is the world step from sample index a to a+1 (a column of the
// affine); origin the world position of sample (0, 0, 0); dims the grid's
// samples per axis.
WorldFrame world_frame(const std::array<std::array<double, 3>, 3>& axes, const std::array<double, 3>& origin,
                       const std::array<std::size_t, 3>& dims);

// Gives `volume` the frame's spacing and origin and reverses its samples
// along the flipped axes. `volume` holds its samples in file order; along z
// it may hold only some planes (their mirror image in the file when z is
// flipped), and the spacing and origin are still the whole grid's.
void place_in_world(Volume& volume, const WorldFrame& frame);

}  // namespace vkiso::io
