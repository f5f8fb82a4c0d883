// Measurements of a mesh (SPEC §5).
#pragma once

#include <vkiso/vkiso.hpp>

namespace vkiso::measure {

// The sum of the triangles' areas, in double.
double surface_area(const Mesh& mesh);

}  // namespace vkiso::measure

namespace vkiso::measure {

// The volume a closed mesh bounds (divergence theorem), in double: positive
// when the triangles face away from the region, as for the paper's objects.
double enclosed_volume(const Mesh& mesh);

}  // namespace vkiso::measure
