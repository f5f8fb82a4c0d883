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
//   and the rotation is dropped; the returned note says so.
#pragma once

#include <vkiso/vkiso.hpp>

#include <array>
#include <string>

namespace vkiso::io {

// axes[a] is the world step from sample index a to a+1 (a column of the
// affine); origin the world position of sample (0, 0, 0). `volume` holds its
// samples in file order. Returns how the frame was applied, for `vkiso info`.
std::string apply_world_frame(Volume& volume, const std::array<std::array<double, 3>, 3>& axes,
                              const std::array<double, 3>& origin);

}  // namespace vkiso::io
