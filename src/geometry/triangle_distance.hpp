// The exact distance from a point to a triangle: Metro's d(p, S') for one
// triangle of S' (the paper's §3.1), in double.
#pragma once

#include <glm/vec3.hpp>

namespace vkiso::geometry {

// The point of triangle (a, b, c) closest to p, by the triangle's Voronoi
// regions (Ericson, Real-Time Collision Detection, §5.1.5). A thin triangle
// (smallest angle with sin below 1e-4) is measured by projecting onto its
// plane instead, and a flat one (two or three equal corners, collinear ones,
// or sin below 1e-8) is its segment or point: its nearest edge. The distance
// is exact to about 1e-8 of the triangle's size for every shape.
glm::dvec3 closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                     const glm::dvec3& c);

// |p - closest_point_on_triangle(p, a, b, c)|^2.
double squared_distance_to_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                    const glm::dvec3& c);

}  // namespace vkiso::geometry
