// The exact distance from a point to a triangle: Metro's d(p, S') for one
// triangle of S' (the paper's §3.1), in double.
#pragma once

#include <glm/vec3.hpp>

namespace vkiso::measure {

// The point of triangle (a, b, c) closest to p, by the triangle's Voronoi
// regions (Ericson, Real-Time Collision Detection, §5.1.5). Degenerate
// triangles (zero area: a segment or a point) are handled as what they are.
glm::dvec3 closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                     const glm::dvec3& c);

// |p - closest_point_on_triangle(p, a, b, c)|^2.
double squared_distance_to_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                    const glm::dvec3& c);

}  // namespace vkiso::measure
