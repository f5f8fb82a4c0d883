// A vertex's normal (SPEC §1): the interpolated gradient, normalized. Where
// that has no direction (the gradient vanishes, or its squared length
// underflows; volume checks keep it from overflowing), the normal is the
// lattice edge the vertex lies on, as a unit vector in index space, pointing
// to its end of higher value: the field rises that way whatever the spacing,
// and every writer, viewer and smoother gets a unit normal. Written once for the
// reference and the fast CPU path; lattice.glsl repeats it, operation for
// operation (the edge's length is that of a small integer vector, exact).
#pragma once

#include <glm/vec3.hpp>

#include <cmath>

namespace vkiso {

// g: the interpolated gradient; (dx, dy, dz) = b - a in half-steps; rising:
// the value at b is above the value at a.
inline glm::vec3 vertex_normal(const glm::vec3& g, int dx, int dy, int dz, bool rising) {
    const float length = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    if (length > 0.0f) return g / length;
    const glm::vec3 e(float(rising ? dx : -dx), float(rising ? dy : -dy), float(rising ? dz : -dz));
    return e / std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
}

}  // namespace vkiso
